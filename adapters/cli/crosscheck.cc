/// `rubble-crosscheck`: the gravity cross-checks of the DEM engines (examples/crosscheck/).
///
///   rubble-crosscheck resting SCENE --out DIR [--set key=value]...
///   rubble-crosscheck column  SCENE --out DIR [--width M] [--set key=value]...
///   rubble-crosscheck heap    SCENE --out DIR [--width M] [--set key=value]...
///
/// The scene gives the engine (dem.engine, so `--set dem.engine=box2d` switches it), its
/// parameters, the effects (gravity, friction, damping) and the particles; the scenario gives
/// the geometry and the measure, because `rubble run`'s stages need a boundary around the
/// assembly and these tests stand on a floor instead:
/// - resting: explicit particles; the first is fixed (the support), the others rest on it.
///   Measures the vertical force the fixed particle exerts against the weight it carries;
/// - column: the generated particles in rows between two walls `--width` apart (default
///   0.3 m), dropped on a floor. Measures the packing fraction and height (pile_measures.h);
/// - heap: the same column with no walls on a wide floor: it collapses into a heap. Measures
///   the angle of repose of its flanks.
/// Each settles until static: at least --min-time (0.5 s) of simulated time, then until the
/// unbalanced force ratio is below --unbalanced (1e-2) and the kinetic energy per grain below
/// 1e-6 of m g d, or --max-time (10 s).
/// Writes DIR/crosscheck.json (measures, cycles, time step, wall time, substitutions) and
/// DIR/particles_final.csv (particle, vertex, x_m, y_m; fixed particles have fixed = 1).

#include "rubble/backend_registry.h"
#include "rubble/dem/register.h"
#include "rubble/error.h"
#include "rubble/io/scene_reader.h"
#include "rubble/particle_set.h"
#include "rubble/pile_measures.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

using namespace rubble;

namespace
{
struct Options
{
  std::string scenario, scene, out;
  std::vector<std::string> overrides;
  double width = 0.3, min_time = 0.5, max_time = 10.0, unbalanced = 1e-2;
};

Options parse(int argc, char** argv)
{
  Options o;
  std::vector<std::string> a(argv + 1, argv + argc);
  require(a.size() >= 2, "usage: rubble-crosscheck resting|column|heap SCENE --out DIR",
          "see the file comment of adapters/cli/crosscheck.cc", "rubble-crosscheck");
  o.scenario = a[0];
  o.scene = a[1];
  for (std::size_t i = 2; i < a.size(); ++i)
  {
    auto value = [&]() -> std::string
    {
      require(i + 1 < a.size(), a[i] + " needs a value", "", "rubble-crosscheck");
      return a[++i];
    };
    if (a[i] == "--out")
      o.out = value();
    else if (a[i] == "--set")
      o.overrides.push_back(value());
    else if (a[i] == "--width")
      o.width = std::stod(value());
    else if (a[i] == "--min-time")
      o.min_time = std::stod(value());
    else if (a[i] == "--max-time")
      o.max_time = std::stod(value());
    else if (a[i] == "--unbalanced")
      o.unbalanced = std::stod(value());
    else
      throw Error("unknown option " + a[i], "use --out, --set, --width, --min-time, --max-time",
                  "rubble-crosscheck");
  }
  require(o.scenario == "resting" || o.scenario == "column" || o.scenario == "heap",
          "unknown scenario '" + o.scenario + "'", "use resting, column or heap",
          "rubble-crosscheck");
  require(!o.out.empty(), "no --out DIR given", "add --out DIR", "rubble-crosscheck");
  return o;
}

ConvexPolygon box(double x0, double y0, double x1, double y1)
{
  return ConvexPolygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

int run(const Options& o)
{
  const SceneDef scene = io::read_scene_file(o.scene, o.overrides);
  require(scene.effects.gravity.has_value(), "the cross-checks stand on gravity",
          "declare [effects.gravity]", o.scene);
  BackendRegistry registry;
  dem::register_engines(registry);
  const ParticleSet set = build_particle_set(scene);
  std::unique_ptr<DemEngine> e = registry.make_dem_engine(scene);

  std::vector<ParticleId> free;
  double floor_y = 0.0;
  if (o.scenario == "resting")
  {
    require(set.shapes.size() >= 2, "the resting scenario needs two explicit particles",
            "give [[particles.polygon]] twice: the fixed support first", o.scene);
    e->add_particle({set.shapes[0], set.material[0], {0, 0}, 0, true});
    for (std::size_t i = 1; i < set.shapes.size(); ++i)
      free.push_back(e->add_particle({set.shapes[i], set.material[i], {0, 0}, 0, false}));
  }
  else
  {
    const double w = o.width, floor_half = o.scenario == "heap" ? 20.0 * w : w;
    e->add_particle({box(-floor_half, -0.2, floor_half, 0.0), 0, {0, 0}, 0, true});
    const std::vector<ConvexPolygon> placed = arrange_in_column(set.shapes, w, floor_y);
    double top = 0.0;
    for (const ConvexPolygon& p : placed)
      top = std::max(top, p.bounding_box().upper.y());
    if (o.scenario == "column")
    {
      e->add_particle({box(-0.5 * w - 0.1, 0.0, -0.5 * w, top + 0.5), 0, {0, 0}, 0, true});
      e->add_particle({box(0.5 * w, 0.0, 0.5 * w + 0.1, top + 0.5), 0, {0, 0}, 0, true});
    }
    for (std::size_t i = 0; i < placed.size(); ++i)
      free.push_back(e->add_particle({placed[i], set.material[i], {0, 0}, 0, false}));
  }

  // Settle.
  const double g = scene.effects.gravity->acceleration.norm();
  double m_mean = 0.0, d_mean = 0.0;
  for (const ParticleId id : free)
  {
    const ConvexPolygon s = e->shape(id);
    const MaterialDef& mat = scene.materials[0];
    m_mean += mat.density * s.area() * scene.dem.thickness;
    d_mean += s.equivalent_diameter();
  }
  m_mean /= free.size();
  d_mean /= free.size();
  const int chunk = std::max(1, static_cast<int>(0.01 / e->time_step()));
  const auto start = std::chrono::steady_clock::now();
  double t = 0.0;
  DemDiagnostics d;
  while (true)
  {
    e->step(chunk);
    t += chunk * e->time_step();
    d = e->diagnostics();
    const bool still = d.unbalanced_force_ratio < o.unbalanced &&
                       d.kinetic_energy < 1e-6 * free.size() * m_mean * g * d_mean;
    if ((t >= o.min_time && still) || t >= o.max_time)
      break;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::vector<ParticleState> states;
  e->particle_states(states);
  std::vector<ConvexPolygon> shapes;
  for (const ParticleState& s : states)
    if (!s.fixed)
      shapes.push_back(e->shape(s.id));

  nlohmann::ordered_json j;
  j["scenario"] = o.scenario;
  j["scene"] = o.scene;
  j["engine"] = scene.dem.engine;
  j["particles"] = free.size();
  j["simulated_time_s"] = t;
  j["static"] = t < o.max_time;
  j["cycles"] = d.cycles;
  j["time_step_s"] = e->time_step();
  j["wall_time_s"] = wall;
  j["wall_time_per_simulated_s"] = wall / t;
  j["unbalanced_force_ratio"] = d.unbalanced_force_ratio;
  j["kinetic_energy_j"] = d.kinetic_energy;
  j["coordination_number"] = d.coordination_number;
  j["mean_diameter_m"] = d_mean;
  if (o.scenario == "resting")
  {
    std::vector<ContactLoad> loads;
    e->contact_loads(loads);
    double weight = 0.0, support = 0.0;
    for (const ParticleId id : free)
      weight += scene.materials[0].density * e->shape(id).area() * scene.dem.thickness * g;
    for (const ContactLoad& l : loads)
      if (l.particle == free.front() &&
          !(std::find(free.begin(), free.end(), l.partner) != free.end()))
        support += l.force.y();
    // The first free particle carries all free ones above it.
    j["weight_n"] = weight;
    j["support_force_n"] = support;
    j["support_over_weight"] = support / weight;
  }
  else if (o.scenario == "column")
  {
    const ColumnMeasures m = measure_column(shapes, floor_y, o.width);
    j["width_m"] = o.width;
    j["packing_fraction"] = m.packing_fraction;
    j["height_m"] = m.height;
    j["top_m"] = m.top;
  }
  else
  {
    const HeapMeasures h = measure_heap(shapes, floor_y, d_mean);
    const double deg = 180.0 / 3.14159265358979323846;
    j["width_m"] = o.width;
    j["heap_height_m"] = h.height;
    j["angle_left_deg"] = h.angle_left * deg;
    j["angle_right_deg"] = h.angle_right * deg;
    j["angle_of_repose_deg"] = h.angle_of_repose * deg;
  }
  j["substitutions"] = e->substitutions();

  std::filesystem::create_directories(o.out);
  std::ofstream(std::filesystem::path(o.out) / "crosscheck.json") << j.dump(2) << '\n';
  std::ofstream csv(std::filesystem::path(o.out) / "particles_final.csv");
  csv << "particle,fixed,vertex,x_m,y_m\n";
  for (std::size_t k = 0; k < states.size(); ++k)
  {
    const ConvexPolygon s = e->shape(states[k].id);
    for (std::size_t v = 0; v < s.n_vertices(); ++v)
      csv << k << ',' << (states[k].fixed ? 1 : 0) << ',' << v << ',' << s.vertex(v).x() << ','
          << s.vertex(v).y() << '\n';
  }
  std::cout << j.dump(2) << '\n';
  return 0;
}
} // namespace

int main(int argc, char** argv)
{
  try
  {
    return run(parse(argc, argv));
  }
  catch (const Error& err)
  {
    std::cerr << (err.where().empty() ? "" : err.where() + ": ") << "error: " << err.problem()
              << '\n';
    if (!err.hint().empty())
      std::cerr << "fix: " << err.hint() << '\n';
    return 2;
  }
}
