#include "rubble/io/result_writer.h"

#include "rubble/breakage_measures.h"
#include "rubble/error.h"
#include "rubble/io/hdf5_writer.h"
#include "rubble/io/install_paths.h"
#include "rubble/io/run_summary.h"
#include "text_file.h"

#include <algorithm>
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
  return open_text(path);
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

/// `fragment` (per shape; empty: none are): 1 for a piece of a broken grain.
void write_particles_csv(const ParticleSet& set, const std::string& path,
                         const std::vector<char>& fragment = {})
{
  std::ofstream f = open(path);
  // One row per vertex, so that the file loads as a plain table (pandas, numpy, a sheet).
  f << "particle,material,type,fragment,vertex,x_m,y_m\n";
  for (std::size_t i = 0; i < set.shapes.size(); ++i)
  {
    const auto& v = set.shapes[i].vertices();
    const int piece = i < fragment.size() ? fragment[i] : 0;
    for (std::size_t k = 0; k < v.size(); ++k)
      f << i << ',' << set.material[i] << ',' << set.type[i] << ',' << piece << ',' << k << ','
        << v[k].x() << ',' << v[k].y() << '\n';
  }
  close_text(f, path);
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
  close_text(f, path);
}
/// psd.csv (the size distribution at start and end, one row per particle, Fig. 18),
/// sieves.csv and the sieve table and Marsal's Bg in summary.json.
void write_size_distribution(const OutputDef& o, const RunReport& report, nlohmann::ordered_json& j,
                             StagedOutput& out, std::vector<std::string>& files)
{
  const std::vector<SievedGrain> before = sieved_grains(report.particles.shapes);
  const std::vector<SievedGrain> after = sieved_grains(report.final_shapes);
  std::ofstream c = open(out.path("psd.csv"));
  c << "state,diameter_mm,passing_percent\n";
  for (const auto& [name, grains] : {std::pair{"start", &before}, std::pair{"end", &after}})
  {
    std::vector<SievedGrain> g = *grains;
    std::sort(g.begin(), g.end(),
              [](const SievedGrain& a, const SievedGrain& b) { return a.size < b.size; });
    double total = 0.0, passing = 0.0;
    for (const SievedGrain& x : g)
      total += x.mass;
    for (const SievedGrain& x : g)
    {
      passing += x.mass;
      c << name << ',' << x.size * 1e3 << ',' << 100.0 * passing / total << '\n';
    }
  }
  close_text(c, out.path("psd.csv"));
  files.push_back("psd.csv");
  auto mean_size = [](const std::vector<SievedGrain>& g)
  {
    double m = 0.0, d = 0.0;
    for (const SievedGrain& x : g)
    {
      m += x.mass;
      d += x.mass * x.size;
    }
    return m > 0.0 ? d / m : 0.0;
  };
  j["mass_mean_diameter_mm"] = {{"start", mean_size(before) * 1e3},
                                {"end", mean_size(after) * 1e3}};
  if (o.sieve_sizes.empty())
    return;
  const SieveAnalysis a = sieve_analysis(before, after, o.sieve_sizes);
  j["marsal_bg"] = a.marsal_bg;
  nlohmann::ordered_json table = nlohmann::ordered_json::array();
  std::ofstream t = open(out.path("sieves.csv"));
  t << "sieve_mm,retained_start_percent,retained_end_percent,passing_start_percent,"
       "passing_end_percent\n";
  for (std::size_t k = 0; k <= a.sizes.size(); ++k)
  {
    const bool pan = k == a.sizes.size();
    nlohmann::ordered_json row;
    row["sieve_mm"] =
        pan ? nlohmann::ordered_json("pan") : nlohmann::ordered_json(a.sizes[k] * 1e3);
    row["retained_start_percent"] = a.retained_before[k];
    row["retained_end_percent"] = a.retained_after[k];
    t << (pan ? 0.0 : a.sizes[k] * 1e3) << ',' << a.retained_before[k] << ',' << a.retained_after[k]
      << ',';
    if (pan)
      t << ",\n";
    else
    {
      row["passing_start_percent"] = a.passing_before[k];
      row["passing_end_percent"] = a.passing_after[k];
      t << a.passing_before[k] << ',' << a.passing_after[k] << '\n';
    }
    table.push_back(row);
  }
  j["sieve_table"] = table;
  close_text(t, out.path("sieves.csv"));
  files.push_back("sieves.csv");
}

/// sub_circles.csv: q = sigma_1 - sigma_2 (vertical minus horizontal) and the particle count
/// of each sub-circle against axial strain (Fig. 15-16).
void write_sub_circles(const SceneDef& scene, const RunReport& report, nlohmann::ordered_json& j,
                       StagedOutput& out, std::vector<std::string>& files)
{
  const std::vector<double>& radii = scene.output.sub_circle_radii;
  std::ofstream c = open(out.path("sub_circles.csv"));
  c << "stage,axial_strain_percent";
  for (std::size_t k = 0; k < radii.size(); ++k)
    c << ",q_" << k + 1 << "_mpa,sigma_1_" << k + 1 << "_mpa,sigma_2_" << k + 1 << "_mpa,n_"
      << k + 1;
  c << '\n';
  for (const SubCircleSample& x : report.sub_circles)
  {
    c << report.stages[static_cast<std::size_t>(x.stage)].name << ',' << x.axial_strain * 100.0;
    for (std::size_t k = 0; k < x.stress.size(); ++k)
      c << ',' << (x.stress[k](1, 1) - x.stress[k](0, 0)) * 1e-6 << ',' << x.stress[k](1, 1) * 1e-6
        << ',' << x.stress[k](0, 0) * 1e-6 << ',' << x.n_particles[k];
    c << '\n';
  }
  nlohmann::ordered_json circles = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < radii.size(); ++k)
    circles.push_back({{"index", k + 1}, {"radius_fraction", radii[k]}});
  j["sub_circles"] = circles;
  close_text(c, out.path("sub_circles.csv"));
  files.push_back("sub_circles.csv");
}

/// trajectories.csv: every particle's centroid at each trajectory frame (Fig. 17), with its
/// fate (intact, broke, fragment).
void write_trajectories(const RunReport& report, nlohmann::ordered_json& j, StagedOutput& out,
                        std::vector<std::string>& files)
{
  std::ofstream c = open(out.path("trajectories.csv"));
  c << "stage,path,fate,axial_strain_percent,x_m,y_m\n";
  int n_paths = 0, broke = 0, fragments = 0;
  for (std::size_t first = 0; first < report.trajectory_frames.size();)
  {
    const int stage = report.trajectory_frames[first].stage;
    std::size_t last = first;
    while (last < report.trajectory_frames.size() && report.trajectory_frames[last].stage == stage)
      ++last;
    const std::vector<TrajectoryFrame> frames(report.trajectory_frames.begin() + first,
                                              report.trajectory_frames.begin() + last);
    for (const Trajectory& t : trajectories(frames))
    {
      const char* fate = t.fate == TrajectoryFate::intact  ? "intact"
                         : t.fate == TrajectoryFate::broke ? "broke"
                                                           : "fragment";
      broke += t.fate == TrajectoryFate::broke;
      fragments += t.fate == TrajectoryFate::fragment;
      for (std::size_t k = 0; k < t.position.size(); ++k)
        c << report.stages[static_cast<std::size_t>(stage)].name << ',' << n_paths << ',' << fate
          << ',' << t.axial_strain[k] * 100.0 << ',' << t.position[k].x() << ','
          << t.position[k].y() << '\n';
      ++n_paths;
    }
    first = last;
  }
  j["trajectories"] = {{"frames", report.trajectory_frames.size()},
                       {"paths", n_paths},
                       {"broke", broke},
                       {"fragments", fragments}};
  close_text(c, out.path("trajectories.csv"));
  files.push_back("trajectories.csv");
}
} // namespace

std::string run_plot_script(const std::string& script, const std::string& dir)
{
  const char* env = std::getenv("RUBBLE_PYTHON");
  const std::string python = env && *env ? env : "/usr/bin/python3";
  const std::string dir_of_scripts = plots_dir();
  if (dir_of_scripts.empty())
    return "the plot scripts (" RUBBLE_PLOTS_RELDIR "/plot_common.py) are not beside this "
           "program; set RUBBLE_PLOTS_DIR to their folder";
  const std::string path = dir_of_scripts + "/" + script;
  std::string output;
  // Not through a shell (popen): rubble knows the interpreter's process, and ends it if a
  // signal interrupts the run.
  const int status = run_child({python, path, dir}, output);
  if (status == 0)
    return {};
  if (status < 0)
    return output;
  if (output.size() > 2000)
    output = output.substr(output.size() - 2000);
  const std::string how = WIFSIGNALED(status)
                              ? "killed by signal " + std::to_string(WTERMSIG(status))
                              : "status " + std::to_string(WEXITSTATUS(status));
  return python + " " + script + " failed (" + how + "): " + output;
}

bool record_plot(const std::string& script, const StagedOutput& out, nlohmann::ordered_json& plots,
                 std::vector<std::string>& warnings)
{
  const std::string failure = run_plot_script(script, out.staging_dir());
  plots[script] = failure.empty() ? std::string("ok") : failure;
  if (failure.empty())
    return true;
  std::fprintf(stderr, "rubble: warning: %s\n", failure.c_str());
  warnings.push_back(failure);
  return false;
}

std::vector<std::string> write_results(const SceneDef& scene, const RunReport& report,
                                       const RunInfo& info, StagedOutput& out)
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
    close_text(g, out.path("grading.csv"));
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
                               {"wall_time_s", st.wall_seconds},
                               {"target_reached", st.reached},
                               {"void_ratio_end", st.void_ratio_end},
                               {"sigma_1_end_mpa", st.sigma_1_end * 1e-6},
                               {"sigma_2_end_mpa", st.sigma_2_end * 1e-6}};
      if (st.type == StageType::hydrostatic && st.area_rate_inertial_number_end > 0.0)
        o["area_rate_inertial_number_end"] = st.area_rate_inertial_number_end;
      if (st.type == StageType::biaxial_shear)
      {
        const ShearSummary sh = summarize_shear(report.samples, static_cast<int>(k));
        constexpr double kDeg = 180.0 / 3.14159265358979323846;
        o["inertial_number"] = st.inertial_number;
        o["transit_stress_ratio"] = st.transit_stress_ratio;
        o["void_ratio_start"] = sh.void_ratio_start;
        o["peak_deviatoric_stress_mpa"] = sh.peak_deviatoric * 1e-6;
        o["axial_strain_at_peak_percent"] = sh.axial_strain_at_peak * 100.0;
        o["max_friction_angle_deg"] = sh.max_friction_angle * kDeg;
        o["max_stress_ratio"] = sh.max_stress_ratio;
        o["residual_deviatoric_stress_mpa"] = sh.residual_deviatoric * 1e-6;
        o["residual_friction_angle_deg"] = sh.residual_friction_angle * kDeg;
        o["max_contraction_percent"] = sh.max_volumetric_strain * 100.0;
        o["final_volumetric_strain_percent"] = sh.final_volumetric_strain * 100.0;
        if (st.breakage_interval > 0)
        {
          o["breakage_interval_cycles"] = st.breakage_interval;
          o["breakage_interval_s"] = st.breakage_interval_seconds;
          o["breakage_rounds"] = st.breakage_rounds;
          // The kinetic-energy spike of the rounds that broke particles: the largest ratio of
          // the kinetic energy after the round (max over kKineticWatchChecks samples) to the
          // one before, against the same ratio for rounds that broke nothing (the sample's
          // own fluctuation).
          double spike = 0.0, calm = 0.0;
          for (const RoundLog& g : st.rounds)
            if (g.kinetic_energy_before > 0.0)
            {
              double& worst = g.round.broken > 0 ? spike : calm;
              worst = std::max(worst, g.kinetic_energy_after_max / g.kinetic_energy_before);
            }
          o["kinetic_energy_ratio_max_rounds_with_breakage"] = spike;
          o["kinetic_energy_ratio_max_rounds_without_breakage"] = calm;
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
      j["grains_broken"] = grains_broken(report.particles.shapes.size(), report.final_fragment);
      j["n_cracked"] = report.n_cracked;
      j["n_particles_final"] = static_cast<int>(report.final_shapes.size());
      j["breakage_percent"] = n0 > 0 ? 100.0 * report.breakage.broken / n0 : 0.0;
      j["breakage_rounds"] = report.breakage.rounds;
      j["rejected_slivers"] = report.breakage.rejected_slivers;
      j["cracks_started_tensile"] = report.breakage.started_tensile;
      j["cracks_started_shear"] = report.breakage.started_shear;
      j["crack_growth_steps"] = report.breakage.growth_steps;
      j["crack_arrest_steps"] = report.breakage.arrest_steps;
      j["crack_analyses_failing_elsewhere"] = report.breakage.failing_elsewhere;
      j["second_failure_splits"] = report.breakage.second_failure_splits;
      j["crack_chips_dropped"] = report.breakage.chips_dropped;
      j["crack_analyses_failed"] = report.breakage.failed_analyses;
      j["breakage_wall_time_s"] = report.breakage.wall_seconds;
      // What the crack-model cache did: its budget changes the time, never the results.
      const CrackCacheUse& c = report.breakage.cache;
      j["crack_cache"] = {{"budget_mb", static_cast<double>(c.budget_bytes) / (1 << 20)},
                          {"models_built", c.builds},
                          {"evictions", c.evictions}};

      std::ofstream b = open(out.path("breakage_rounds.csv"));
      b << "stage,axial_strain_percent,analysed,skipped_boundary,skipped_unloaded,skipped_small,"
           "newly_cracked,broken,rejected_slivers,started_tensile,started_shear,growth_steps,"
           "solves,enrichments_removed,wall_s,kinetic_energy_before_j,"
           "kinetic_energy_after_max_j,arrest_steps,failing_elsewhere\n";
      for (const StageReport& st : report.stages)
        for (const RoundLog& g : st.rounds)
        {
          const BreakageRound& r = g.round;
          b << st.name << ',' << g.axial_strain * 100.0 + 0.0 << ',' << r.analysed << ','
            << r.skipped_boundary << ',' << r.skipped_unloaded << ',' << r.skipped_small << ','
            << r.newly_cracked << ',' << r.broken << ',' << r.rejected_slivers << ','
            << r.started_tensile << ',' << r.started_shear << ',' << r.growth_steps << ','
            << r.solves << ',' << r.enrichments_removed << ',' << r.wall_seconds << ','
            << g.kinetic_energy_before << ',' << g.kinetic_energy_after_max << ',' << r.arrest_steps
            << ',' << r.failing_elsewhere << '\n';
        }
      close_text(b, out.path("breakage_rounds.csv"));
    }

    std::ofstream c = open(out.path("curves.csv"));
    c << "stage,cycle,time_s,axial_strain_percent,volumetric_strain_percent,sigma_1_mpa,"
         "sigma_2_mpa,deviatoric_mpa,friction_angle_deg,void_ratio,coordination,"
         "unbalanced_force_ratio,kinetic_energy_j,n_particles,n_cracked,n_broken,"
         "mean_overlap_m\n";
    for (const StageSample& x : report.samples)
      c << report.stages[static_cast<std::size_t>(x.stage)].name << ',' << x.cycle << ',' << x.time
        << ',' << x.axial_strain * 100.0 << ',' << x.volumetric_strain * 100.0 << ','
        << x.sigma_1 * 1e-6 << ',' << x.sigma_2 * 1e-6 << ',' << x.deviatoric * 1e-6 << ','
        << x.friction_angle * 180.0 / 3.14159265358979323846 << ',' << x.void_ratio << ','
        << x.coordination << ',' << x.unbalanced << ',' << x.kinetic_energy << ',' << x.n_particles
        << ',' << x.n_cracked << ',' << x.n_broken << ',' << x.mean_overlap << '\n';
    close_text(c, out.path("curves.csv"));
  }

  std::vector<std::string> files{"summary.json"};
  if (!report.final_shapes.empty())
    write_size_distribution(scene.output, report, j, out, files);
  if (!report.sub_circles.empty())
    write_sub_circles(scene, report, j, out, files);
  if (!report.trajectory_frames.empty())
    write_trajectories(report, j, out, files);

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
    close_text(c, out.path("force_network.csv"));
    j["force_networks"] = nets;
  }

  j["effects_declared"] = declared_effects(scene.effects);
  j["built"] = {
      {"dem_engine", report.dem_built ? nlohmann::json(scene.dem.engine) : nullptr},
      {"crack_solver", report.crack_solver_built ? nlohmann::json(scene.crack.solver) : nullptr}};
  if (report.dem_built)
    j["substitutions"] = report.dem_substitutions;
  j["wall_time_s"] = report.wall_seconds;
  j["peak_rss_mb"] = peak_rss_mb();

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
      write_particles_csv(final_set, out.path("particles_final.csv"), report.final_fragment);
      write_particles_vtk(final_set, out.path("particles_final.vtk"));
      files.push_back("particles_final.csv");
      files.push_back("particles_final.vtk");
    }
  }
  if (scene.particles.source == ParticleSource::generator)
    files.push_back("grading.csv");
  if (!report.stages.empty())
    files.push_back("curves.csv");
  if (report.crack_solver_built && !report.stages.empty())
    files.push_back("breakage_rounds.csv");
  if (!report.networks.empty())
  {
    files.push_back("force_network.csv");
    write_hdf5_results(report, out.path("results.h5"), "results.h5", out.path("results.xdmf"));
    files.push_back("results.h5");
    files.push_back("results.xdmf");
  }

  std::vector<std::string> warnings = report.warnings;
  j["warnings"] = warnings;
  // summary.json first without plots, so that the plot script can read it.
  {
    std::ofstream f = open(out.path("summary.json"));
    f << j.dump(2) << '\n';
    close_text(f, out.path("summary.json"));
  }
  nlohmann::ordered_json plots = nlohmann::ordered_json::object();
  if (scene.output.plots && scene.output.polygons)
  {
    if (record_plot("plot_assembly.py", out, plots, warnings))
    {
      files.push_back("assembly.png");
      if (!report.final_shapes.empty())
        files.push_back("assembly_final.png");
      if (scene.particles.source == ParticleSource::generator)
        files.push_back("grading.png");
    }
  }
  if (scene.output.plots && !report.stages.empty())
  {
    if (record_plot("plot_biaxial.py", out, plots, warnings))
    {
      bool shear = false;
      for (const StageReport& st : report.stages)
        shear |= st.type == StageType::biaxial_shear;
      if (shear)
        files.push_back("biaxial.png");
      if (!report.networks.empty())
        files.push_back("force_network.png");
    }
  }
  if (scene.output.plots && !report.final_shapes.empty())
  {
    // psd.png, sub_circles.png, trajectories.png, breakage.png: each made when its CSV exists.
    if (record_plot("plot_breakage.py", out, plots, warnings))
    {
      files.push_back("psd.png");
      if (!report.sub_circles.empty())
        files.push_back("sub_circles.png");
      if (!report.trajectory_frames.empty())
        files.push_back("trajectories.png");
      if (report.crack_solver_built)
        files.push_back("breakage.png");
    }
  }
  if (scene.output.plots && std::count_if(files.begin(), files.end(),
                                          [](const std::string& f) {
                                            return f.size() > 4 && f.substr(f.size() - 4) == ".png";
                                          }) > 1)
  {
    // plots.png: every figure on one contact sheet.
    if (record_plot("plot_index.py", out, plots, warnings))
      files.push_back("plots.png");
  }
  if (scene.output.plots)
    j["plots"] = plots;
  j["warnings"] = warnings;
  j["files"] = files;
  std::ofstream f = open(out.path("summary.json"));
  f << j.dump(2) << '\n';
  close_text(f, out.path("summary.json"));
  return warnings;
}

} // namespace rubble::io
