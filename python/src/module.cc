// The Python module `rubble` (compiled part, rubble._rubble): scenes, runs and the crack
// solver on its own. Python adds no work per DEM step: a run is one C++ call with the GIL
// released; the progress callback takes the GIL at most every kPollSeconds to look for
// Ctrl-C (KeyboardInterrupt) and to call the user's progress function.

#include "rubble/backend_registry.h"
#include "rubble/crack_solver.h"
#include "rubble/dem/register.h"
#include "rubble/error.h"
#include "rubble/fem/hoek_brown.h"
#include "rubble/fem/register.h"
#include "rubble/io/install_paths.h"
#include "rubble/io/result_writer.h"
#include "rubble/io/run_summary.h"
#include "rubble/io/scene_reader.h"
#include "rubble/io/specimen_writer.h"
#include "rubble/io/staged_output.h"
#include "rubble/simulation.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <sstream>
#include <unistd.h>

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace rubble;

namespace
{
/// s: how often a run looks for Ctrl-C and calls the progress function (a person's reaction
/// time; the DEM loop is not slowed by it: one clock read per progress call otherwise).
constexpr double kPollSeconds = 0.2;

const BackendRegistry& registry()
{
  static const BackendRegistry r = []
  {
    BackendRegistry b;
    dem::register_engines(b);
    fem::register_solvers(b);
    return b;
  }();
  return r;
}

// rubble.Error, created at import; never destroyed (the interpreter owns it at exit).
PyObject* g_error = nullptr;

void raise_error(const Error& e)
{
  py::object type = py::reinterpret_borrow<py::object>(g_error);
  py::object exc = type(e.what());
  exc.attr("problem") = e.problem();
  exc.attr("hint") = e.hint();
  exc.attr("where") = e.where();
  PyErr_SetObject(g_error, exc.ptr());
}

struct Scene
{
  SceneDef def;
  std::string path; ///< as given (summary.json "scene"); empty for a string scene
  std::vector<std::string> overrides;
};

/// A Python value as TOML text for an override (str: verbatim, as `--set` takes it).
std::string toml_value(const py::handle& v)
{
  if (py::isinstance<py::bool_>(v))
    return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v))
    return v.cast<std::string>();
  if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v))
    return py::repr(v).cast<std::string>();
  if (py::isinstance<py::sequence>(v))
  {
    std::string s = "[";
    for (const py::handle& x : v.cast<py::sequence>())
    {
      const bool is_str = py::isinstance<py::str>(x);
      s += (s.size() > 1 ? ", " : "") + (is_str ? py::repr(x).cast<std::string>() : toml_value(x));
    }
    return s + "]";
  }
  return py::str(v).cast<std::string>();
}

std::vector<std::string> to_overrides(const py::object& o)
{
  std::vector<std::string> out;
  if (o.is_none())
    return out;
  if (py::isinstance<py::str>(o))
    return {o.cast<std::string>()};
  if (py::isinstance<py::dict>(o))
  {
    for (const auto& [k, v] : o.cast<py::dict>())
      out.push_back(py::str(k).cast<std::string>() + "=" + toml_value(v));
    return out;
  }
  for (const py::handle& s : o)
    out.push_back(py::str(s).cast<std::string>());
  return out;
}

py::array_t<double> points_array(const std::vector<Vec2>& p, const Vec2& shift = Vec2::Zero())
{
  py::array_t<double> a({static_cast<py::ssize_t>(p.size()), py::ssize_t{2}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.size(); ++i)
  {
    m(i, 0) = p[i].x() + shift.x();
    m(i, 1) = p[i].y() + shift.y();
  }
  return a;
}

py::array_t<double> vec_array(const Vec2& v, const Vec2& shift = Vec2::Zero())
{
  py::array_t<double> a(2);
  auto m = a.mutable_unchecked<1>();
  m(0) = v.x() + shift.x();
  m(1) = v.y() + shift.y();
  return a;
}

std::vector<Vec2> to_points(const py::object& o, const char* what)
{
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a || a.ndim() != 2 || (a.shape(1) != 2 && a.shape(0) > 0))
    throw Error(std::string(what) + " must be an array of shape (n, 2), in m", "",
                "rubble.CrackSolver");
  std::vector<Vec2> p;
  const auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    p.emplace_back(r(i, 0), r(i, 1));
  return p;
}

template <class T, class F>
py::array_t<T> column(const std::vector<StageSample>& s, F f)
{
  py::array_t<T> a(static_cast<py::ssize_t>(s.size()));
  auto m = a.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < s.size(); ++i)
    m(i) = static_cast<T>(f(s[i]));
  return a;
}

py::dict curves_of(const RunReport& r)
{
  py::dict c;
  const auto& s = r.samples;
  c["stage"] = column<int>(s, [](const StageSample& x) { return x.stage; });
  c["cycle"] = column<std::int64_t>(s, [](const StageSample& x) { return x.cycle; });
  c["time"] = column<double>(s, [](const StageSample& x) { return x.time; });
  c["axial_strain"] = column<double>(s, [](const StageSample& x) { return x.axial_strain; });
  c["volumetric_strain"] =
      column<double>(s, [](const StageSample& x) { return x.volumetric_strain; });
  c["sigma_1"] = column<double>(s, [](const StageSample& x) { return x.sigma_1; });
  c["sigma_2"] = column<double>(s, [](const StageSample& x) { return x.sigma_2; });
  c["deviatoric"] = column<double>(s, [](const StageSample& x) { return x.deviatoric; });
  c["friction_angle"] = column<double>(s, [](const StageSample& x) { return x.friction_angle; });
  c["void_ratio"] = column<double>(s, [](const StageSample& x) { return x.void_ratio; });
  c["coordination"] = column<double>(s, [](const StageSample& x) { return x.coordination; });
  c["unbalanced"] = column<double>(s, [](const StageSample& x) { return x.unbalanced; });
  c["kinetic_energy"] = column<double>(s, [](const StageSample& x) { return x.kinetic_energy; });
  c["n_particles"] = column<int>(s, [](const StageSample& x) { return x.n_particles; });
  c["n_cracked"] = column<int>(s, [](const StageSample& x) { return x.n_cracked; });
  c["n_broken"] = column<int>(s, [](const StageSample& x) { return x.n_broken; });
  c["mean_overlap"] = column<double>(s, [](const StageSample& x) { return x.mean_overlap; });
  return c;
}

const char* outcome_name(CrackOutcome o)
{
  switch (o)
  {
  case CrackOutcome::no_crack:
    return "no_crack";
  case CrackOutcome::stopped:
    return "stopped";
  case CrackOutcome::broken:
    return "broken";
  }
  return "?";
}

const char* start_name(CrackStart s)
{
  switch (s)
  {
  case CrackStart::none:
    return "none";
  case CrackStart::tensile:
    return "tensile";
  case CrackStart::shear:
    return "shear";
  }
  return "?";
}

py::dict specimen_of(const SpecimenReport& s)
{
  py::dict d;
  std::vector<double> load(s.steps.size()), min_safety(s.steps.size());
  std::vector<std::string> outcome(s.steps.size());
  for (std::size_t k = 0; k < s.steps.size(); ++k)
  {
    load[k] = s.steps[k].load;
    min_safety[k] = s.steps[k].min_safety;
    outcome[k] = outcome_name(s.steps[k].outcome);
  }
  d["load"] = py::array_t<double>(static_cast<py::ssize_t>(load.size()), load.data());
  d["min_safety"] =
      py::array_t<double>(static_cast<py::ssize_t>(min_safety.size()), min_safety.data());
  d["outcome"] = outcome;
  d["broken"] = s.broken;
  d["failure_load"] = s.failure_load;
  d["first_crack_load"] = s.first_crack_load;
  d["failure_mode"] = s.failure_mode;
  d["crack"] = points_array(s.steps.empty() ? std::vector<Vec2>{} : s.steps.back().crack);
  if (s.shape)
    d["shape"] = points_array(s.shape->vertices());
  return d;
}

/// Calls `work(poll)` with the GIL released; `poll`, the run's progress function, takes the
/// GIL at most every kPollSeconds to look for Ctrl-C and to call the user's `progress`.
template <class Work>
auto released(const py::object& progress, Work work)
{
  using Clock = std::chrono::steady_clock;
  Clock::time_point last = Clock::now();
  auto poll = [&](const RunProgress& p)
  {
    const Clock::time_point now = Clock::now();
    if (std::chrono::duration<double>(now - last).count() < kPollSeconds)
      return;
    last = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0)
      throw py::error_already_set(); // KeyboardInterrupt: unwinds the run, nothing written
    if (!progress.is_none())
      progress(py::dict(py::arg("stage") = p.stage, py::arg("stage_number") = p.stage_number,
                        py::arg("n_stages") = p.n_stages, py::arg("fraction") = p.fraction));
  };
  py::gil_scoped_release release;
  return work(ProgressFn(poll));
}

/// Where a run writes: `out`, or without it a private temporary folder that is removed once
/// the summary has been read (when this object goes).
struct OutputPlace
{
  std::string dir;
  fs::path temporary;
  OutputPlace(const py::object& out, const std::string& scene_path, bool force)
  {
    if (out.is_none())
    {
      static std::atomic<int> counter{0};
      temporary = fs::temp_directory_path() /
                  ("rubble-py-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
      fs::remove_all(temporary);
      fs::create_directories(temporary);
      dir = (temporary / "run").string();
    }
    else
      dir = py::str(out).cast<std::string>();
    io::check_output_folder(dir, scene_path, force);
  }
  OutputPlace(const OutputPlace&) = delete;
  OutputPlace& operator=(const OutputPlace&) = delete;
  ~OutputPlace()
  {
    std::error_code ec;
    if (!temporary.empty())
      fs::remove_all(temporary, ec);
  }
};

/// Writes `report` as `rubble run` does (all or nothing) and returns rubble.run's dict.
py::dict write_report(const Scene& scene, const RunReport& report, const OutputPlace& place,
                      io::StagedOutput& staged)
{
  std::vector<std::string> warnings = report.warnings;
  std::string text;
  {
    py::gil_scoped_release release;
    const io::RunInfo info{scene.path, scene.overrides};
    const std::vector<std::string> w =
        report.specimen ? io::write_specimen_results(scene.def, report, info, staged)
                        : io::write_results(scene.def, report, info, staged);
    warnings.insert(warnings.end(), w.begin(), w.end());
    staged.commit();
    text = io::key_results(scene.def, report, place.dir);
  }
  py::dict result;
  std::ifstream f(fs::path(place.dir) / "summary.json");
  std::stringstream json_text;
  json_text << f.rdbuf();
  result["summary"] = py::module_::import("json").attr("loads")(json_text.str());
  result["curves"] = curves_of(report);
  result["specimen"] = report.specimen ? py::object(specimen_of(*report.specimen)) : py::none();
  result["warnings"] = warnings;
  result["text"] = text;
  result["out"] = place.temporary.empty() ? py::object(py::str(place.dir)) : py::none();
  return result;
}

py::dict run_scene(const Scene& scene, const py::object& out, bool force, int threads,
                   const py::object& progress)
{
  const OutputPlace place(out, scene.path, force);
  Simulation simulation(scene.def, registry(), threads);
  simulation.check();
  io::StagedOutput staged(place.dir, scene.path, force);
  const RunReport report =
      released(progress, [&](const ProgressFn& poll) { return simulation.run(poll); });
  return write_report(scene, report, place, staged);
}

const char* stage_type_name(StageType t)
{
  switch (t)
  {
  case StageType::isotropic_compaction:
    return "isotropic_compaction";
  case StageType::relax:
    return "relax";
  case StageType::hydrostatic:
    return "hydrostatic";
  case StageType::biaxial_shear:
    return "biaxial_shear";
  }
  return "?";
}

py::dict stage_report_of(const StageReport& r)
{
  py::dict d;
  d["name"] = r.name;
  d["type"] = stage_type_name(r.type);
  d["cycles"] = r.cycles;
  d["reached"] = r.reached;
  d["void_ratio_end"] = r.void_ratio_end;
  d["sigma_1_end"] = r.sigma_1_end;
  d["sigma_2_end"] = r.sigma_2_end;
  d["inertial_number"] = r.inertial_number;
  d["area_rate_inertial_number_end"] = r.area_rate_inertial_number_end;
  d["transit_stress_ratio"] = r.transit_stress_ratio;
  d["breakage_rounds"] = r.breakage_rounds;
  d["breakage_seconds"] = r.breakage_seconds;
  d["wall_seconds"] = r.wall_seconds;
  return d;
}

/// A run stage by stage, with the assembly readable between the stages.
class PySimulation
{
public:
  PySimulation(const Scene& scene, int threads)
      : scene_(scene), simulation_(scene.def, registry(), threads)
  {
    // start() checks the scene (and refuses a specimen scene) before it builds anything.
    released(py::none(), [&](const ProgressFn&) { simulation_.start(); });
  }

  int n_stages() const { return static_cast<int>(scene_.def.stages.size()); }
  int next_stage() const { return static_cast<int>(simulation_.next_stage()); }
  bool done() const { return simulation_.stages_done(); }

  py::dict step(const py::object& progress)
  {
    const StageReport& r = released(progress,
                                    [&](const ProgressFn& poll) -> const StageReport&
                                    { return simulation_.run_stage(poll); });
    return stage_report_of(r);
  }

  py::dict particles() const
  {
    states_.clear();
    if (const DemEngine* dem = simulation_.engine())
      dem->particle_states(states_);
    std::vector<const ParticleState*> free;
    for (const ParticleState& st : states_)
      if (!st.fixed)
        free.push_back(&st);
    const auto n = static_cast<py::ssize_t>(free.size());
    py::array_t<std::int64_t> id(n);
    py::array_t<double> position({n, py::ssize_t{2}}), velocity({n, py::ssize_t{2}});
    py::array_t<double> angle(n), spin(n);
    py::array_t<int> material(n);
    py::array_t<bool> boundary(n);
    py::list shapes;
    auto i_ = id.mutable_unchecked<1>();
    auto p_ = position.mutable_unchecked<2>();
    auto v_ = velocity.mutable_unchecked<2>();
    auto a_ = angle.mutable_unchecked<1>();
    auto w_ = spin.mutable_unchecked<1>();
    auto m_ = material.mutable_unchecked<1>();
    auto b_ = boundary.mutable_unchecked<1>();
    for (py::ssize_t k = 0; k < n; ++k)
    {
      const ParticleState& st = *free[static_cast<std::size_t>(k)];
      i_(k) = static_cast<std::int64_t>(st.id.index);
      p_(k, 0) = st.position.x();
      p_(k, 1) = st.position.y();
      v_(k, 0) = st.velocity.x();
      v_(k, 1) = st.velocity.y();
      a_(k) = st.angle;
      w_(k) = st.angular_velocity;
      m_(k) = st.material;
      b_(k) = st.on_boundary;
      shapes.append(points_array(simulation_.engine()->shape(st.id).vertices()));
    }
    py::dict d;
    d["id"] = id;
    d["position"] = position;
    d["angle"] = angle;
    d["velocity"] = velocity;
    d["angular_velocity"] = spin;
    d["material"] = material;
    d["on_boundary"] = boundary;
    d["shape"] = shapes;
    return d;
  }

  py::object last_sample() const
  {
    const RunReport* r = simulation_.report_so_far();
    if (!r || r->samples.empty())
      return py::none();
    const StageSample& x = r->samples.back();
    py::dict d;
    d["stage"] = x.stage;
    d["cycle"] = x.cycle;
    d["time"] = x.time;
    d["axial_strain"] = x.axial_strain;
    d["volumetric_strain"] = x.volumetric_strain;
    d["sigma_1"] = x.sigma_1;
    d["sigma_2"] = x.sigma_2;
    d["deviatoric"] = x.deviatoric;
    d["friction_angle"] = x.friction_angle;
    d["void_ratio"] = x.void_ratio;
    d["coordination"] = x.coordination;
    d["unbalanced"] = x.unbalanced;
    d["kinetic_energy"] = x.kinetic_energy;
    d["n_particles"] = x.n_particles;
    d["n_cracked"] = x.n_cracked;
    d["n_broken"] = x.n_broken;
    d["mean_overlap"] = x.mean_overlap;
    return d;
  }

  py::dict curves() const
  {
    const RunReport* r = simulation_.report_so_far();
    return curves_of(r ? *r : RunReport{});
  }

  py::dict finish(const py::object& out, bool force)
  {
    const OutputPlace place(out, scene_.path, force);
    io::StagedOutput staged(place.dir, scene_.path, force);
    const RunReport report = simulation_.finish();
    return write_report(scene_, report, place, staged);
  }

private:
  Scene scene_;
  Simulation simulation_;
  mutable std::vector<ParticleState> states_;
};

/// The crack solver on its own, for polygons given in any frame (results in that frame).
class PyCrackSolver
{
public:
  explicit PyCrackSolver(CrackDef def)
      : def_(std::move(def)), solver_(registry().make_crack_solver(def_))
  {
  }

  std::string name() const { return std::string(solver_->name()); }
  const CrackDef& def() const { return def_; }

  struct Prepared
  {
    ConvexPolygon shape; ///< body frame
    Vec2 centroid;       ///< of the given polygon, in the caller's frame
    std::vector<PointLoad> loads;
    CrackHistory history;
  };

  Prepared prepare(const py::object& polygon, const py::object& loads,
                   const py::object& history) const
  {
    const ConvexPolygon given(to_points(polygon, "the polygon"));
    Prepared p{given.centred(), given.centroid(), {}, {}};
    for (const py::handle& l : loads)
    {
      const py::sequence s = l.cast<py::sequence>();
      if (s.size() != 2 && s.size() != 3)
        throw Error("a load is (point, force) or (point, force, length), in m and N", "",
                    "rubble.CrackSolver");
      const auto xy = [&](std::size_t i)
      {
        const std::vector<double> v = s[i].cast<std::vector<double>>();
        require(v.size() == 2, "a load's point and force have two components", "",
                "rubble.CrackSolver");
        return Vec2(v[0], v[1]);
      };
      p.loads.push_back(
          PointLoad{xy(0) - p.centroid, xy(1), s.size() == 3 ? s[2].cast<double>() : 0.0});
    }
    if (!history.is_none())
      for (const Vec2& q : to_points(history, "the crack history"))
        p.history.path.push_back(q - p.centroid);
    return p;
  }

  CrackAnalysisInput input_of(const Prepared& p, const MaterialDef& material, double thickness)
  {
    CrackAnalysisInput in;
    in.id = ParticleId{next_id_++, 0};
    in.shape = &p.shape;
    in.material = &material;
    in.thickness = thickness;
    in.loads = p.loads;
    in.history = &p.history;
    return in;
  }

  py::dict analyse(const py::object& polygon, const py::object& loads, const MaterialDef& material,
                   double thickness, const py::object& history)
  {
    const Prepared p = prepare(polygon, loads, history);
    const CrackAnalysisInput in = input_of(p, material, thickness);
    CrackResult r;
    {
      py::gil_scoped_release release;
      r = solver_->analyse(in);
      solver_->forget(in.id);
    }
    py::dict d;
    d["outcome"] = outcome_name(r.outcome);
    d["start"] = start_name(r.start);
    d["start_point"] = vec_array(r.start_point, p.centroid);
    d["growth_mode"] = start_name(r.growth_mode);
    d["path"] = points_array(r.history.path, p.centroid);
    py::list pieces;
    if (r.piece_a && r.piece_b)
    {
      pieces.append(points_array(r.piece_a->vertices(), p.centroid));
      pieces.append(points_array(r.piece_b->vertices(), p.centroid));
    }
    d["pieces"] = pieces;
    d["n_solves"] = r.n_solves;
    d["n_growth_steps"] = r.n_growth_steps;
    d["n_arrest_steps"] = r.n_arrest_steps;
    d["n_enrichments_removed"] = r.n_enrichments_removed;
    d["fails_elsewhere"] = r.fails_elsewhere;
    d["chip_dropped"] = r.chip_dropped;
    return d;
  }

  py::dict fields(const py::object& polygon, const py::object& loads, const MaterialDef& material,
                  double thickness, const py::object& history, const py::object& probes)
  {
    const Prepared p = prepare(polygon, loads, history);
    const CrackAnalysisInput in = input_of(p, material, thickness);
    std::vector<Vec2> probe_points;
    if (!probes.is_none())
      for (const Vec2& q : to_points(probes, "the probes"))
        probe_points.push_back(q - p.centroid);
    CrackFields f;
    {
      py::gil_scoped_release release;
      f = solver_->fields(in, probe_points);
      solver_->forget(in.id);
    }
    const auto stress = [](const std::vector<Eigen::Vector3d>& s)
    {
      py::array_t<double> a({static_cast<py::ssize_t>(s.size()), py::ssize_t{3}});
      auto m = a.mutable_unchecked<2>();
      for (std::size_t i = 0; i < s.size(); ++i)
        for (int j = 0; j < 3; ++j)
          m(i, j) = s[i][j];
      return a;
    };
    py::dict d;
    d["nodes"] = points_array(f.nodes, p.centroid);
    d["cells"] = f.cells;
    d["cell_stress"] = stress(f.cell_stress);
    d["cell_safety"] =
        py::array_t<double>(static_cast<py::ssize_t>(f.cell_safety.size()), f.cell_safety.data());
    d["cell_mode"] =
        py::array_t<int>(static_cast<py::ssize_t>(f.cell_mode.size()), f.cell_mode.data());
    d["cell_sigma_3"] =
        py::array_t<double>(static_cast<py::ssize_t>(f.cell_sigma_3.size()), f.cell_sigma_3.data());
    std::vector<bool> cut(f.cell_cut.begin(), f.cell_cut.end());
    d["cell_cut"] = py::array(py::cast(cut));
    d["enriched_nodes"] = f.enriched_nodes;
    d["probe_stress"] = stress(f.probe_stress);
    d["reaction_force"] = vec_array(f.reaction_force);
    d["reaction_moment"] = f.reaction_moment;
    return d;
  }

private:
  CrackDef def_;
  std::unique_ptr<CrackSolver> solver_;
  std::uint32_t next_id_ = 0;
};

} // namespace

PYBIND11_MODULE(_rubble, m)
{
  m.doc() = "rubble: DEM-XFEM breakage of angular rock particles in 2D (compiled part).";
  static py::exception<Error> error_type(m, "Error", PyExc_RuntimeError);
  g_error = error_type.ptr();
  error_type.doc() = "A rubble error: str(e) says what is wrong, where (file:line:column of a "
                     "scene, or --set key=value of an override) and how to fix it; also as "
                     "e.problem, e.where, e.hint.";
  py::register_exception_translator(
      [](std::exception_ptr p)
      {
        try
        {
          if (p)
            std::rethrow_exception(p);
        }
        catch (const Error& e)
        {
          raise_error(e);
        }
      });

  m.attr("__version__") = RUBBLE_VERSION;
  m.def("deal_ii_version", &fem::deal_ii_version, "The deal.II version rubble was built with.");
  m.def("box2d_version", &dem::box2d_version, "The Box2D version rubble was built with.");
  m.def("plots_dir", &io::plots_dir,
        "The folder of the plot scripts a run uses (found relative to this module: "
        "<prefix>/share/rubble/plots), or '' if not found.");
  m.def(
      "dem_engines", [] { return registry().dem_engines(); },
      "The DEM engines built in (scene key dem.engine).");
  m.def(
      "crack_solvers", [] { return registry().crack_solvers(); },
      "The crack solvers built in (scene key crack.solver).");

  py::class_<MaterialDef>(m, "Material", "A rock material, SI units (Pa, kg/m^3).")
      .def(py::init(
               [](std::string name, double density, double youngs_modulus, double poisson_ratio,
                  double ucs, double hoek_brown_mi, double fracture_toughness)
               {
                 return MaterialDef{std::move(name),   density, youngs_modulus,
                                    poisson_ratio,     ucs,     hoek_brown_mi,
                                    fracture_toughness};
               }),
           py::arg("name") = MaterialDef{}.name, py::arg("density") = MaterialDef{}.density,
           py::arg("youngs_modulus") = MaterialDef{}.youngs_modulus,
           py::arg("poisson_ratio") = MaterialDef{}.poisson_ratio,
           py::arg("ucs") = MaterialDef{}.ucs,
           py::arg("hoek_brown_mi") = MaterialDef{}.hoek_brown_mi,
           py::arg("fracture_toughness") = MaterialDef{}.fracture_toughness,
           "Material(name='rock', density=2500, youngs_modulus=30e9, poisson_ratio=0.2, "
           "ucs=150e6, hoek_brown_mi=25, fracture_toughness=0): the defaults are the scene "
           "file's (Table 2 of the paper). ucs is the Hoek-Brown sigma_ci in Pa; "
           "fracture_toughness 0 means from sigma_t = ucs / m_i.")
      .def_readwrite("name", &MaterialDef::name)
      .def_readwrite("density", &MaterialDef::density, "kg/m^3")
      .def_readwrite("youngs_modulus", &MaterialDef::youngs_modulus, "Pa")
      .def_readwrite("poisson_ratio", &MaterialDef::poisson_ratio)
      .def_readwrite("ucs", &MaterialDef::ucs, "Pa, uniaxial compressive strength sigma_ci")
      .def_readwrite("hoek_brown_mi", &MaterialDef::hoek_brown_mi)
      .def_readwrite("fracture_toughness", &MaterialDef::fracture_toughness, "Pa m^0.5")
      .def(
          "hoek_brown_safety",
          [](const MaterialDef& d, const py::object& stress)
          {
            const auto a =
                py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(stress);
            if (!a || a.ndim() != 2 || a.shape(1) != 3)
              throw Error("stress must be an array of shape (n, 3): sxx, syy, sxy in Pa", "",
                          "rubble.Material.hoek_brown_safety");
            const fem::HoekBrown hb{d.ucs, d.hoek_brown_mi};
            const auto r = a.unchecked<2>();
            py::array_t<double> sf(a.shape(0));
            auto out = sf.mutable_unchecked<1>();
            for (py::ssize_t i = 0; i < a.shape(0); ++i)
              out(i) = fem::safety_factor(hb, fem::principal_compression(r(i, 0), r(i, 1), r(i, 2)))
                           .value;
            return sf;
          },
          py::arg("stress"),
          "hoek_brown_safety(stress) -> array: the Hoek-Brown safety factor (Eq. 14-15 of the "
          "paper: min of tensile and shear; < 1 fails) of each in-plane stress (n, 3): sxx, "
          "syy, sxy in Pa, tension positive (as CrackSolver.fields' cell_stress).")
      .def("__repr__",
           [](const MaterialDef& d)
           {
             return "Material(name='" + d.name + "', ucs=" + std::to_string(d.ucs) +
                    ", hoek_brown_mi=" + std::to_string(d.hoek_brown_mi) + ")";
           });

  py::class_<Scene>(m, "Scene",
                    "A scene, read and validated from a TOML file as `rubble check` does.")
      .def_static(
          "load",
          [](const std::string& path, const py::object& overrides)
          {
            Scene s;
            s.path = path;
            s.overrides = to_overrides(overrides);
            s.def = io::read_scene_file(path, s.overrides);
            return s;
          },
          py::arg("path"), py::arg("overrides") = py::none(),
          "Scene.load(path, overrides=None) -> Scene\n\n"
          "Reads and validates the scene file. `overrides` are the command line's --set: a "
          "dict {'dem.engine': 'box2d', 'stage[1].max_cycles': 2000} (values as Python "
          "numbers, bools, lists or TOML text) or a list of 'key=value' strings. A bad key or "
          "value raises rubble.Error whose message starts with file:line:column (or "
          "'--set key=value').")
      .def_static(
          "from_string",
          [](const std::string& text, const std::string& name, const py::object& overrides)
          {
            Scene s;
            s.overrides = to_overrides(overrides);
            s.def = io::read_scene_string(text, name, s.overrides);
            return s;
          },
          py::arg("text"), py::arg("name") = "<string>", py::arg("overrides") = py::none(),
          "Scene.from_string(text, name='<string>', overrides=None): a scene held in a string; "
          "`name` is used in error locations.")
      .def(
          "check", [](const Scene& s) { Simulation(s.def, registry()).check(); },
          "Everything a run would refuse, refused now (as `rubble check`): raises rubble.Error.")
      .def_readonly("path", &Scene::path)
      .def_readonly("overrides", &Scene::overrides)
      .def_property_readonly("title", [](const Scene& s) { return s.def.title; })
      .def_property_readonly("seed", [](const Scene& s) { return s.def.seed; })
      .def_property_readonly(
          "is_specimen", [](const Scene& s) { return s.def.specimen.has_value(); },
          "True for a specimen-test scene ([specimen]).")
      .def_property_readonly("dem_engine", [](const Scene& s) { return s.def.dem.engine; })
      .def_property_readonly("crack_solver", [](const Scene& s) { return s.def.crack.solver; })
      .def_property_readonly("has_breakage",
                             [](const Scene& s) { return s.def.effects.breakage.has_value(); })
      .def_property_readonly("materials", [](const Scene& s) { return s.def.materials; })
      .def_property_readonly(
          "stages",
          [](const Scene& s)
          {
            std::vector<std::string> n;
            for (const StageDef& st : s.def.stages)
              n.push_back(st.name);
            return n;
          },
          "The loading stages' names, in order (index k is stage[k] in overrides).")
      .def_property_readonly(
          "stage_types",
          [](const Scene& s)
          {
            std::vector<std::string> t;
            for (const StageDef& st : s.def.stages)
              t.push_back(stage_type_name(st.type));
            return t;
          },
          "The loading stages' types ('isotropic_compaction', 'relax', 'hydrostatic', "
          "'biaxial_shear'), in order.")
      .def("__repr__", [](const Scene& s)
           { return "<rubble.Scene '" + (s.path.empty() ? s.def.title : s.path) + "'>"; });

  m.def("run", &run_scene, py::arg("scene"), py::arg("out") = py::none(), py::arg("force") = false,
        py::arg("threads") = 0, py::arg("progress") = py::none(),
        "run(scene, out=None, force=False, threads=0, progress=None) -> dict\n\n"
        "Runs the scene as `rubble run SCENE --out OUT` does, writing the same files into "
        "`out` (all or nothing; without `out`, into a temporary folder that is removed). "
        "Returns a dict:\n"
        "  summary   summary.json as a dict\n"
        "  curves    the stage samples as numpy arrays: stage, cycle, time, axial_strain, "
        "volumetric_strain, sigma_1, sigma_2 (Pa), deviatoric, friction_angle (rad), "
        "void_ratio, coordination, unbalanced, kinetic_energy (J), n_particles, n_cracked, "
        "n_broken, mean_overlap (m)\n"
        "  specimen  for a specimen scene: load (N), min_safety, outcome per step, broken, "
        "failure_load, failure_mode, crack, shape; else None\n"
        "  warnings  list of str; text: the key results the CLI prints; out: the folder or "
        "None.\n"
        "The GIL is released during the run; Ctrl-C raises KeyboardInterrupt and writes "
        "nothing. `progress(d)` is called at most every 0.2 s with d = {stage, stage_number, "
        "n_stages, fraction}. `threads`: breakage-round workers (0: all cores); results do "
        "not depend on it. `force`: replace a non-empty `out`.");

  py::class_<PySimulation>(
      m, "Simulation",
      "A run stage by stage, with the assembly readable between the stages (YADE's PyRunner "
      "habit):\n\n"
      "    sim = rubble.Simulation(scene)\n"
      "    while not sim.done:\n"
      "        report = sim.step()               # runs the next stage\n"
      "        p = sim.particles()               # positions, velocities, shapes, ...\n"
      "        print(report['name'], sim.last_sample['void_ratio'])\n"
      "    result = sim.finish(out='runs/a')     # as rubble.run(scene, out='runs/a')\n\n"
      "The result is the same, bit for bit, as rubble.run's (wall times aside). Not for a "
      "specimen scene (no stages): use rubble.run.")
      .def(py::init<const Scene&, int>(), py::arg("scene"), py::arg("threads") = 0,
           "Simulation(scene, threads=0): checks the scene as Scene.check does (rubble.Error) "
           "and builds what it declares (particles, DEM engine, crack solver). `threads`: "
           "breakage-round workers (0: all cores); results do not depend on it.")
      .def_property_readonly("n_stages", &PySimulation::n_stages, "The scene's loading stages.")
      .def_property_readonly("next_stage", &PySimulation::next_stage,
                             "Index of the stage step() runs next (== n_stages when done).")
      .def_property_readonly("done", &PySimulation::done, "True when every stage has run.")
      .def("step", &PySimulation::step, py::arg("progress") = py::none(),
           "step(progress=None) -> dict\n\n"
           "Runs the next stage with the GIL released and returns its report: name, type, cycles, "
           "reached (its target, False: stopped at max_cycles), void_ratio_end, sigma_1_end, "
           "sigma_2_end (Pa), inertial_number, area_rate_inertial_number_end (a hydrostatic "
           "stage's creep at its end, in the same form; 0 for the others), "
           "transit_stress_ratio, breakage_rounds, "
           "breakage_seconds, wall_seconds (the stage's wall time, s). Ctrl-C raises "
           "KeyboardInterrupt; the simulation is then unusable (half a stage). `progress` as "
           "in rubble.run.")
      .def("particles", &PySimulation::particles,
           "particles() -> dict of the free particles now: id (engine slot), position (n, 2) "
           "m, angle rad, velocity (n, 2) m/s, angular_velocity rad/s, material (index), "
           "on_boundary (bool), shape (list of (k, 2) arrays of vertices, m, world frame).")
      .def_property_readonly("last_sample", &PySimulation::last_sample,
                             "The latest sample (a row of rubble.run's curves, same keys) as "
                             "a dict, or None before any.")
      .def("curves", &PySimulation::curves,
           "curves() -> the samples so far as numpy arrays (rubble.run's 'curves').")
      .def("finish", &PySimulation::finish, py::arg("out") = py::none(), py::arg("force") = false,
           "finish(out=None, force=False) -> dict\n\n"
           "After the last stage: writes the run's files into `out` (all or nothing; "
           "without `out`, a temporary folder that is removed) and returns what rubble.run "
           "returns. Raises rubble.Error if stages remain.");

  py::class_<PyCrackSolver>(m, "CrackSolver",
                            "A crack solver on its own: one particle, its loads -> the crack.")
      .def(py::init(
               [](const py::object& solver, const py::object& scene,
                  const py::object& target_elements)
               {
                 CrackDef def = scene.is_none() ? CrackDef{} : scene.cast<const Scene&>().def.crack;
                 if (!solver.is_none())
                   def.solver = solver.cast<std::string>();
                 if (!target_elements.is_none())
                   def.target_elements = target_elements.cast<int>();
                 return std::make_unique<PyCrackSolver>(def);
               }),
           py::arg("solver") = py::none(), py::arg("scene") = py::none(),
           py::arg("target_elements") = py::none(),
           "CrackSolver(solver=None, scene=None, target_elements=None): the solver 'xfem' "
           "(default) or 'fem_line', with the [crack] settings of `scene` (a rubble.Scene) or "
           "the defaults; `target_elements` overrides crack.target_elements.")
      .def_property_readonly("name", &PyCrackSolver::name)
      .def_property_readonly("target_elements",
                             [](const PyCrackSolver& s) { return s.def().target_elements; })
      .def(
          "analyse", &PyCrackSolver::analyse, py::arg("polygon"), py::arg("loads"),
          py::arg("material") = MaterialDef{}, py::arg("thickness") = 1.0,
          py::arg("history") = py::none(),
          "analyse(polygon, loads, material=Material(), thickness=1.0, history=None) -> dict\n\n"
          "polygon: (n, 2) array of a convex polygon's vertices in m, in any frame. loads: a "
          "list of (point, force) or (point, force, length): point in m on the boundary, "
          "force in N on the whole thickness (m), spread over `length` m of boundary (0: a "
          "point load). history: (k, 2) array, a crack the particle already has. Returns "
          "outcome ('no_crack', 'stopped', 'broken'), start ('none', 'tensile', 'shear'), "
          "start_point, growth_mode, path ((k, 2) array), pieces (two (m, 2) arrays when "
          "broken, else empty), n_solves, n_growth_steps, n_arrest_steps, "
          "n_enrichments_removed, fails_elsewhere, chip_dropped (both ends on one face: not split, "
          "the history kept); points in the polygon's frame. The GIL is "
          "released while it solves.")
      .def("fields", &PyCrackSolver::fields, py::arg("polygon"), py::arg("loads"),
           py::arg("material") = MaterialDef{}, py::arg("thickness") = 1.0,
           py::arg("history") = py::none(), py::arg("probes") = py::none(),
           "fields(polygon, loads, material=Material(), thickness=1.0, history=None, "
           "probes=None) -> dict\n\n"
           "Solves the particle with its crack as it is (no growth) and returns the cell "
           "fields: nodes (n, 2), cells (node lists), cell_stress (m, 3: sxx, syy, sxy in Pa, "
           "tension +), cell_safety (Hoek-Brown SF), cell_mode (0 none, 1 tensile, 2 shear), "
           "cell_sigma_3 (Pa, compression +), cell_cut, enriched_nodes, probe_stress at "
           "`probes` ((p, 2) array), reaction_force, reaction_moment.");
}
