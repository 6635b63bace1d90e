#include "rubble/io/specimen_writer.h"

#include "rubble/error.h"
#include "rubble/io/hdf5_writer.h"
#include "text_file.h"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>

namespace rubble::io
{
namespace
{
constexpr double kDeg = 180.0 / 3.14159265358979323846;

const char* test_name(SpecimenTest t)
{
  switch (t)
  {
  case SpecimenTest::brazilian:
    return "brazilian";
  case SpecimenTest::triaxial:
    return "triaxial";
  case SpecimenTest::uniaxial:
    return "uniaxial";
  case SpecimenTest::simple_shear:
    return "simple_shear";
  }
  return "?";
}

const char* outcome_name(CrackOutcome o)
{
  return o == CrackOutcome::broken ? "broken" : o == CrackOutcome::stopped ? "stopped" : "no_crack";
}

nlohmann::ordered_json points_mm(const std::vector<Vec2>& path)
{
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const Vec2& p : path)
    a.push_back({p.x() * 1e3, p.y() * 1e3});
  return a;
}

nlohmann::ordered_json stress_mpa(const Eigen::Vector3d& s)
{
  return {{"sxx_mpa", s.x() * 1e-6}, {"syy_mpa", s.y() * 1e-6}, {"sxy_mpa", s.z() * 1e-6}};
}

/// How the loads are applied, in words (summary.json and README).
std::string load_application(const SpecimenDef& d)
{
  switch (d.test)
  {
  case SpecimenTest::brazilian:
    return d.contact_arc > 0.0
               ? "each diametral force spread uniformly over the jaw's arc of contact (" +
                     std::to_string(d.contact_arc * kDeg) + " deg)"
               : "point loads at the ends of the loaded diameter";
  case SpecimenTest::triaxial:
    return "confining pressure on the sides and ends (uniform), the axial force P on top and "
           "bottom spread over their full width";
  case SpecimenTest::uniaxial:
    return "the axial force P on top and bottom spread over their full width";
  case SpecimenTest::simple_shear:
    return "shear force P (+x on top, -x on the bottom) and the normal stress, spread over the "
           "full width of both faces; sides free";
  }
  return "";
}
} // namespace

std::vector<std::string> write_specimen_results(const SceneDef& scene, const RunReport& run,
                                                const RunInfo& info, StagedOutput& out)
{
  require(run.specimen.has_value(), "no specimen run to write", "", "write_specimen_results");
  const SpecimenReport& r = *run.specimen;
  const SpecimenDef& d = *scene.specimen;
  nlohmann::ordered_json j;
  j["rubble_version"] = RUBBLE_VERSION;
  j["scene"] = info.scene_path;
  j["overrides"] = info.overrides;
  j["title"] = scene.title;

  nlohmann::ordered_json sp;
  sp["test"] = test_name(d.test);
  sp["material"] = d.material;
  const int mi = scene.material_index(d.material);
  const MaterialDef& m = scene.materials[static_cast<std::size_t>(mi)];
  sp["youngs_modulus_gpa"] = m.youngs_modulus * 1e-9;
  sp["poisson_ratio"] = m.poisson_ratio;
  sp["ucs_mpa"] = m.ucs * 1e-6;
  sp["hoek_brown_mi"] = m.hoek_brown_mi;
  sp["thickness_mm"] = d.thickness * 1e3;
  if (d.test == SpecimenTest::brazilian)
  {
    sp["diameter_mm"] = d.diameter * 1e3;
    sp["disk_sides"] = d.disk_sides;
    sp["disk_rotation_deg"] = d.disk_rotation * kDeg;
    sp["contact_arc_deg"] = d.contact_arc * kDeg;
    sp["contact_length_mm"] = d.contact_arc * 0.5 * d.diameter * 1e3;
  }
  else
  {
    sp["width_mm"] = d.width * 1e3;
    sp["height_mm"] = d.height * 1e3;
  }
  if (d.test == SpecimenTest::triaxial)
    sp["confining_pressure_mpa"] = d.confining_pressure * 1e-6;
  if (d.test == SpecimenTest::simple_shear)
    sp["normal_stress_mpa"] = d.normal_stress * 1e-6;
  sp["load_application"] = load_application(d);
  sp["load_step_kn"] = d.load_step * 1e-3;
  sp["max_load_kn"] = d.max_load * 1e-3;
  sp["flaw_mm"] = points_mm(d.flaw);
  sp["probes_mm"] = points_mm(d.probes);
  j["specimen"] = sp;
  j["crack_solver"] = {{"solver", scene.crack.solver},
                       {"target_elements", scene.crack.target_elements},
                       {"n_cells", r.steps.empty() ? 0 : r.steps.front().fields.cells.size()},
                       {"n_nodes", r.steps.empty() ? 0 : r.steps.front().fields.nodes.size()}};

  j["broken"] = r.broken;
  j["failure_load_kn"] = r.broken ? nlohmann::json(r.failure_load * 1e-3) : nlohmann::json(nullptr);
  j["first_crack_load_kn"] = r.first_crack_load > 0.0 ? nlohmann::json(r.first_crack_load * 1e-3)
                                                      : nlohmann::json(nullptr);
  j["failure_mode"] = r.failure_mode;
  j["first_crack_origin_mm"] =
      r.first_crack_load > 0.0
          ? nlohmann::json::array({r.first_crack_origin.x() * 1e3, r.first_crack_origin.y() * 1e3})
          : nlohmann::json(nullptr);
  if (d.test == SpecimenTest::brazilian)
  {
    j["bts_mpa"] = r.broken ? nlohmann::json(r.bts * 1e-6) : nlohmann::json(nullptr);
    j["bts_formula"] = "2 P / (pi D t), P at the step that broke the disk";
    if (r.first_crack_load > 0.0)
      j["first_crack_stress_mpa"] =
          2.0 * r.first_crack_load / (3.14159265358979323846 * d.diameter * d.thickness) * 1e-6;
  }
  else
  {
    const double area = d.width * d.thickness;
    j["failure_stress_mpa"] =
        r.broken ? nlohmann::json(r.failure_load / area * 1e-6) : nlohmann::json(nullptr);
    j["failure_stress_note"] = "P / (width t) at the step that broke the specimen";
  }
  const std::vector<Vec2> final_crack =
      r.steps.empty() ? std::vector<Vec2>{} : r.steps.back().crack;
  j["crack_path_mm"] = points_mm(final_crack);
  j["crack_angle_from_load_axis_deg"] =
      final_crack.size() >= 2 ? nlohmann::json(r.crack_angle * kDeg) : nlohmann::json(nullptr);
  if (!r.wing_angles.empty())
    j["wing_angles_from_load_axis_deg"] = {r.wing_angles[0] * kDeg, r.wing_angles[1] * kDeg};

  nlohmann::ordered_json steps = nlohmann::ordered_json::array();
  for (const SpecimenStep& st : r.steps)
  {
    nlohmann::ordered_json s;
    s["load_kn"] = st.load * 1e-3;
    s["outcome"] = outcome_name(st.outcome);
    s["n_solves"] = st.n_solves;
    s["min_safety_factor_uncracked"] = st.min_safety;
    s["crack_points"] = st.crack.size();
    nlohmann::ordered_json probes = nlohmann::ordered_json::array();
    for (std::size_t p = 0; p < d.probes.size(); ++p)
      probes.push_back({{"point_mm", {d.probes[p].x() * 1e3, d.probes[p].y() * 1e3}},
                        {"uncracked", stress_mpa(st.probe_uncracked[p])},
                        {"cracked", st.probe_cracked.empty() ? nlohmann::ordered_json(nullptr)
                                                             : stress_mpa(st.probe_cracked[p])}});
    s["probes"] = probes;
    s["reaction_force_n"] = {st.fields.reaction_force.x(), st.fields.reaction_force.y()};
    steps.push_back(s);
  }
  j["steps"] = steps;
  nlohmann::ordered_json paths = nlohmann::ordered_json::array();
  for (const SpecimenStep& st : r.steps)
    paths.push_back(points_mm(st.crack));
  j["crack_path_per_step_mm"] = paths;
  j["specimen_wall_time_s"] = r.wall_seconds;
  j["wall_time_s"] = run.wall_seconds;

  std::vector<std::string> warnings = run.warnings;
  j["warnings"] = warnings;
  std::vector<std::string> files{"summary.json", "results.h5", "results.xdmf"};
  write_hdf5_specimen(r, out.path("results.h5"), "results.h5", out.path("results.xdmf"));
  {
    std::ofstream f = open_text(out.path("summary.json"));
    f << j.dump(2) << '\n';
    close_text(f, out.path("summary.json"));
  }
  if (scene.output.plots)
  {
    nlohmann::ordered_json plots = nlohmann::ordered_json::object();
    if (record_plot("plot_specimen.py", out, plots, warnings))
      files.push_back("specimen.png");
    j["plots"] = plots;
  }
  j["warnings"] = warnings;
  j["files"] = files;
  std::ofstream f = open_text(out.path("summary.json"));
  f << j.dump(2) << '\n';
  close_text(f, out.path("summary.json"));
  return warnings;
}

} // namespace rubble::io
