#include "rubble/io/result_writer.h"

#include "rubble/error.h"
#include "rubble/io/hdf5_writer.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

namespace rubble::io
{
namespace
{
std::ofstream open(const std::string& path)
{
  std::ofstream f(path);
  if (!f)
    throw Error("cannot write '" + path + "'", "check that --out is writable", "--out");
  f << std::setprecision(17);
  return f;
}

std::vector<std::string> declared_effects(const EffectsDef& e)
{
  std::vector<std::string> names;
  if (e.gravity)
    names.push_back("gravity");
  if (e.friction)
    names.push_back("friction");
  if (e.local_damping)
    names.push_back("local_damping");
  if (e.viscous_damping)
    names.push_back("viscous_damping");
  if (e.breakage)
    names.push_back("breakage");
  return names;
}

std::string shell_quote(const std::string& s)
{
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void write_particles_csv(const ParticleSet& set, const std::string& path)
{
  std::ofstream f = open(path);
  // One row per vertex, so that the file loads as a plain table (pandas, numpy, a sheet).
  f << "particle,material,type,vertex,x_m,y_m\n";
  for (std::size_t i = 0; i < set.shapes.size(); ++i)
  {
    const auto& v = set.shapes[i].vertices();
    for (std::size_t k = 0; k < v.size(); ++k)
      f << i << ',' << set.material[i] << ',' << set.type[i] << ',' << k << ',' << v[k].x() << ','
        << v[k].y() << '\n';
  }
}

void write_particles_vtk(const ParticleSet& set, const std::string& path)
{
  // Legacy VTK polydata: opens in ParaView as is.
  std::size_t n_points = 0;
  for (const ConvexPolygon& p : set.shapes)
    n_points += p.n_vertices();
  std::ofstream f = open(path);
  f << "# vtk DataFile Version 3.0\nrubble particles\nASCII\nDATASET POLYDATA\n";
  f << "POINTS " << n_points << " double\n";
  for (const ConvexPolygon& p : set.shapes)
    for (const Vec2& v : p.vertices())
      f << v.x() << ' ' << v.y() << " 0\n";
  f << "POLYGONS " << set.shapes.size() << ' ' << n_points + set.shapes.size() << '\n';
  std::size_t first = 0;
  for (const ConvexPolygon& p : set.shapes)
  {
    f << p.n_vertices();
    for (std::size_t k = 0; k < p.n_vertices(); ++k)
      f << ' ' << first + k;
    f << '\n';
    first += p.n_vertices();
  }
  f << "CELL_DATA " << set.shapes.size() << "\n";
  f << "SCALARS equivalent_diameter_mm double 1\nLOOKUP_TABLE default\n";
  for (const ConvexPolygon& p : set.shapes)
    f << p.equivalent_diameter() * 1e3 << '\n';
  f << "SCALARS material int 1\nLOOKUP_TABLE default\n";
  for (int m : set.material)
    f << m << '\n';
}
} // namespace

std::string run_plot_script(const std::string& script, const std::string& dir)
{
  const char* env = std::getenv("RUBBLE_PYTHON");
  const std::string python = env && *env ? env : "/usr/bin/python3";
  const std::string path = std::string(RUBBLE_PLOTS_DIR) + "/" + script;
  const std::string command =
      shell_quote(python) + " " + shell_quote(path) + " " + shell_quote(dir) + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe)
    return "cannot start " + python;
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe))
    output += buffer;
  const int status = ::pclose(pipe);
  if (status == 0)
    return {};
  if (output.size() > 2000)
    output = output.substr(output.size() - 2000);
  return python + " " + script + " failed (status " + std::to_string(WEXITSTATUS(status)) +
         "): " + output;
}

void write_results(const SceneDef& scene, const RunReport& report, const RunInfo& info,
                   StagedOutput& out)
{
  const ParticleSet& set = report.particles;
  nlohmann::ordered_json j;
  j["rubble_version"] = RUBBLE_VERSION;
  j["scene"] = info.scene_path;
  j["overrides"] = info.overrides;
  j["title"] = scene.title;
  j["seed"] = scene.seed;

  double d_min = 1e300, d_max = 0.0, d_sum = 0.0;
  std::size_t v_min = 1000, v_max = 0;
  for (const ConvexPolygon& p : set.shapes)
  {
    const double d = p.equivalent_diameter();
    d_min = std::min(d_min, d);
    d_max = std::max(d_max, d);
    d_sum += d;
    v_min = std::min(v_min, p.n_vertices());
    v_max = std::max(v_max, p.n_vertices());
  }
  const double n = static_cast<double>(set.shapes.size());
  nlohmann::ordered_json particles;
  particles["count"] = set.shapes.size();
  particles["solid_area_m2"] = report.solid_area;
  if (set.region_diameter > 0.0)
  {
    const double region = 0.25 * 3.14159265358979323846 * set.region_diameter * set.region_diameter;
    particles["region_diameter_m"] = set.region_diameter;
    particles["region_centre_m"] = {scene.particles.placement.centre.x(),
                                    scene.particles.placement.centre.y()};
    particles["solid_fraction"] = report.solid_area / region;
    particles["void_ratio_in_region"] = (region - report.solid_area) / report.solid_area;
    particles["placement_attempts"] = set.placement_attempts;
  }
  particles["equivalent_diameter_mm"] = {
      {"min", d_min * 1e3}, {"mean", n > 0 ? d_sum / n * 1e3 : 0.0}, {"max", d_max * 1e3}};
  particles["vertices"] = {{"min", v_min}, {"max", v_max}};
  j["particles"] = particles;

  if (scene.particles.source == ParticleSource::generator)
  {
    nlohmann::ordered_json grading = nlohmann::ordered_json::array();
    std::ofstream g = open(out.path("grading.csv"));
    g << "diameter_mm,target_passing_percent,achieved_passing_percent\n";
    for (const GradingPoint& pt : scene.particles.grading)
    {
      const double achieved = mass_passing(set.shapes, pt.diameter);
      grading.push_back({{"diameter_mm", pt.diameter * 1e3},
                         {"target_passing_percent", pt.passing * 100.0},
                         {"achieved_passing_percent", achieved * 100.0}});
      g << pt.diameter * 1e3 << ',' << pt.passing * 100.0 << ',' << achieved * 100.0 << '\n';
    }
    j["grading"] = grading;
  }

  if (!report.stages.empty())
  {
    nlohmann::ordered_json stages = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < report.stages.size(); ++k)
    {
      const StageReport& st = report.stages[k];
      nlohmann::ordered_json o{{"name", st.name},
                               {"cycles", st.cycles},
                               {"target_reached", st.reached},
                               {"void_ratio_end", st.void_ratio_end},
                               {"sigma_1_end_mpa", st.sigma_1_end * 1e-6},
                               {"sigma_2_end_mpa", st.sigma_2_end * 1e-6}};
      if (st.type == StageType::biaxial_shear)
      {
        const ShearSummary sh = summarize_shear(report.samples, static_cast<int>(k));
        constexpr double kDeg = 180.0 / 3.14159265358979323846;
        o["inertial_number"] = st.inertial_number;
        o["void_ratio_start"] = sh.void_ratio_start;
        o["peak_deviatoric_stress_mpa"] = sh.peak_deviatoric * 1e-6;
        o["axial_strain_at_peak_percent"] = sh.axial_strain_at_peak * 100.0;
        o["max_friction_angle_deg"] = sh.max_friction_angle * kDeg;
        o["residual_deviatoric_stress_mpa"] = sh.residual_deviatoric * 1e-6;
        o["residual_friction_angle_deg"] = sh.residual_friction_angle * kDeg;
        o["max_contraction_percent"] = sh.max_volumetric_strain * 100.0;
        o["final_volumetric_strain_percent"] = sh.final_volumetric_strain * 100.0;
        if (st.breakage_interval > 0)
        {
          o["breakage_interval_cycles"] = st.breakage_interval;
          o["breakage_rounds"] = st.breakage_rounds;
          o["breakage_wall_time_s"] = st.breakage_seconds;
        }
      }
      stages.push_back(o);
    }
    j["stages"] = stages;
    j["dem_cycles"] = report.dem_cycles;
    j["time_step_s"] = report.time_step;
    if (report.crack_solver_built)
    {
      // Breakage (issue: the paper's BE results): events counted against the particles
      // generated, cracked particles alive at the end.
      const int n0 = static_cast<int>(report.particles.shapes.size());
      j["n_broken"] = report.breakage.broken;
      j["n_cracked"] = report.n_cracked;
      j["n_particles_final"] = static_cast<int>(report.final_shapes.size());
      j["breakage_percent"] = n0 > 0 ? 100.0 * report.breakage.broken / n0 : 0.0;
      j["breakage_rounds"] = report.breakage.rounds;
      j["rejected_slivers"] = report.breakage.rejected_slivers;
      j["breakage_wall_time_s"] = report.breakage.wall_seconds;
    }

    std::ofstream c = open(out.path("curves.csv"));
    c << "stage,cycle,time_s,axial_strain_percent,volumetric_strain_percent,sigma_1_mpa,"
         "sigma_2_mpa,deviatoric_mpa,friction_angle_deg,void_ratio,coordination,"
         "unbalanced_force_ratio,kinetic_energy_j,n_particles,n_cracked,n_broken\n";
    for (const StageSample& x : report.samples)
      c << report.stages[static_cast<std::size_t>(x.stage)].name << ',' << x.cycle << ',' << x.time
        << ',' << x.axial_strain * 100.0 << ',' << x.volumetric_strain * 100.0 << ','
        << x.sigma_1 * 1e-6 << ',' << x.sigma_2 * 1e-6 << ',' << x.deviatoric * 1e-6 << ','
        << x.friction_angle * 180.0 / 3.14159265358979323846 << ',' << x.void_ratio << ','
        << x.coordination << ',' << x.unbalanced << ',' << x.kinetic_energy << ',' << x.n_particles
        << ',' << x.n_cracked << ',' << x.n_broken << '\n';
  }

  if (!report.networks.empty())
  {
    // The paper's force classes (Fig. 21): weak <= 7 kN, moderate 7-50 kN, strong > 50 kN.
    constexpr double kWeak = 7e3, kStrong = 50e3;
    std::ofstream c = open(out.path("force_network.csv"));
    c << "stage,axial_strain_percent,x_a_m,y_a_m,x_b_m,y_b_m,normal_force_kn\n";
    nlohmann::ordered_json nets = nlohmann::ordered_json::array();
    for (const NetworkSnapshot& net : report.networks)
    {
      int weak = 0, moderate = 0, strong = 0;
      for (const NetworkEdge& e : net.edges)
      {
        c << report.stages[static_cast<std::size_t>(net.stage)].name << ','
          << net.axial_strain * 100.0 << ',' << e.a.x() << ',' << e.a.y() << ',' << e.b.x() << ','
          << e.b.y() << ',' << e.normal_force * 1e-3 << '\n';
        (e.normal_force <= kWeak ? weak : e.normal_force <= kStrong ? moderate : strong)++;
      }
      nets.push_back({{"axial_strain_percent", net.axial_strain * 100.0},
                      {"contacts", net.edges.size()},
                      {"weak_le_7kn", weak},
                      {"moderate_7_50kn", moderate},
                      {"strong_gt_50kn", strong}});
    }
    j["force_networks"] = nets;
  }

  j["effects_declared"] = declared_effects(scene.effects);
  j["built"] = {
      {"dem_engine", report.dem_built ? nlohmann::json(scene.dem.engine) : nullptr},
      {"crack_solver", report.crack_solver_built ? nlohmann::json(scene.crack.solver) : nullptr}};
  if (report.dem_built)
    j["substitutions"] = report.dem_substitutions;
  j["wall_time_s"] = report.wall_seconds;

  std::vector<std::string> files{"summary.json"};
  if (scene.output.polygons)
  {
    write_particles_csv(set, out.path("particles.csv"));
    write_particles_vtk(set, out.path("particles.vtk"));
    files.push_back("particles.csv");
    files.push_back("particles.vtk");
    if (!report.final_shapes.empty())
    {
      ParticleSet final_set;
      final_set.shapes = report.final_shapes;
      final_set.material = report.final_material;
      final_set.type.assign(report.final_shapes.size(), -1);
      write_particles_csv(final_set, out.path("particles_final.csv"));
      write_particles_vtk(final_set, out.path("particles_final.vtk"));
      files.push_back("particles_final.csv");
      files.push_back("particles_final.vtk");
    }
  }
  if (scene.particles.source == ParticleSource::generator)
    files.push_back("grading.csv");
  if (!report.stages.empty())
    files.push_back("curves.csv");
  if (!report.networks.empty())
  {
    files.push_back("force_network.csv");
    write_hdf5_results(report, out.path("results.h5"), "results.h5", out.path("results.xdmf"));
    files.push_back("results.h5");
    files.push_back("results.xdmf");
  }

  // summary.json first without plots, so that the plot script can read it.
  {
    std::ofstream f = open(out.path("summary.json"));
    f << j.dump(2) << '\n';
  }
  if (scene.output.plots && scene.output.polygons)
  {
    const std::string failure = run_plot_script("plot_assembly.py", out.staging_dir());
    if (failure.empty())
    {
      files.push_back("assembly.png");
      if (scene.particles.source == ParticleSource::generator)
        files.push_back("grading.png");
      j["plots"] = "ok";
    }
    else
    {
      std::fprintf(stderr, "rubble: warning: no plots: %s\n", failure.c_str());
      j["plots"] = failure;
    }
  }
  if (scene.output.plots && !report.stages.empty())
  {
    const std::string failure = run_plot_script("plot_biaxial.py", out.staging_dir());
    if (failure.empty())
    {
      bool shear = false;
      for (const StageReport& st : report.stages)
        shear |= st.type == StageType::biaxial_shear;
      if (shear)
        files.push_back("biaxial.png");
      if (!report.networks.empty())
        files.push_back("force_network.png");
    }
    else
      std::fprintf(stderr, "rubble: warning: no biaxial plot: %s\n", failure.c_str());
  }
  j["files"] = files;
  std::ofstream f = open(out.path("summary.json"));
  f << j.dump(2) << '\n';
}

} // namespace rubble::io
