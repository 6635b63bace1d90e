#include "rubble/simulation.h"

#include "rubble/error.h"
#include "rubble/state_io.h"
#include "state_fields.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

namespace rubble
{

Simulation::Simulation(SceneDef scene, const BackendRegistry& registry, int threads)
    : scene_(std::move(scene)), registry_(registry), threads_(threads)
{
}

double inertial_number(const SceneDef& scene, const StageDef& stage, double mean_diameter)
{
  const double density = scene.materials.front().density;
  return stage.axial_strain_rate * mean_diameter * std::sqrt(density / stage.confining_pressure);
}

namespace
{
/// `e` located at the first of `paths` the scene writes, unless it names a place already.
Error located(const Error& e, const SceneDef& scene, std::initializer_list<const char*> paths)
{
  const std::string& w = e.where();
  const bool has_place =
      w.rfind("--set", 0) == 0 || (!scene.source.empty() && w.rfind(scene.source + ":", 0) == 0);
  return has_place ? e : e.located_at(scene.location_of(paths));
}

void check_specimen(const SceneDef& scene)
{
  const SpecimenDef& d = *scene.specimen;
  const bool disk = d.test == SpecimenTest::brazilian;
  const std::string shape_at =
      disk ? scene.location_of(
                 {"specimen.disk_rotation_deg", "specimen.diameter_mm", "specimen.disk_sides"})
           : scene.location_of({"specimen.width_mm", "specimen.height_mm"});
  std::optional<ConvexPolygon> shape;
  try
  {
    shape = specimen_shape(d);
  }
  catch (const Error& e)
  {
    throw Error("the specimen's polygon is degenerate: " + e.problem(),
                disk ? "give specimen.diameter_mm and disk_rotation_deg ordinary values"
                     : "give specimen.width_mm and height_mm ordinary values",
                shape_at);
  }
  const double area = shape->area();
  if (!(std::isfinite(area) && area > 0.0 && std::isfinite(area * d.thickness)))
    throw Error("the specimen's area is not a positive finite number",
                "give the specimen's dimensions in mm, e.g. diameter_mm = 54", shape_at);
  for (const Vec2& p : d.probes)
    if (!shape->contains(p))
      throw Error("the probe point [" + std::to_string(p.x() * 1e3) + ", " +
                      std::to_string(p.y() * 1e3) + "] mm lies outside the specimen",
                  "give specimen.probes_mm inside the specimen (its centre is at [0, 0])",
                  scene.location_of({"specimen.probes_mm"}));
  if (!d.flaw.empty() && d.flaw.size() < 2)
    throw Error("a flaw needs at least two points", "write specimen.flaw_mm = [[x1, y1], [x2, y2]]",
                scene.location_of({"specimen.flaw_mm"}));
  for (const Vec2& p : d.flaw)
    if (!shape->contains(p))
      throw Error("a flaw point lies outside the specimen",
                  "give specimen.flaw_mm inside the specimen (its centre is at [0, 0])",
                  scene.location_of({"specimen.flaw_mm"}));
}
} // namespace

void Simulation::check() const
{
  if (scene_.specimen)
    check_specimen(scene_);
  else if (!particles_)
  {
    try
    {
      particles_ = build_particle_set(scene_);
    }
    catch (const Error& e)
    {
      throw located(e, scene_,
                    {"particles.count", "particles.region_diameter_m", "particles.solid_fraction",
                     "particles.grading[0].diameter_mm", "particles.aspect_ratio_max"});
    }
  }
  if (particles_ && !particles_->shapes.empty())
  {
    double sum = 0.0;
    for (const ConvexPolygon& p : particles_->shapes)
      sum += p.equivalent_diameter();
    const double mean = sum / static_cast<double>(particles_->shapes.size());
    for (std::size_t k = 0; k < scene_.stages.size(); ++k)
    {
      const StageDef& st = scene_.stages[k];
      if (st.type != StageType::biaxial_shear)
        continue;
      const double I = inertial_number(scene_, st, mean);
      if (!(I <= kMaxInertialNumber))
      {
        const std::string at = "stage[" + std::to_string(k) + "].";
        char text[160];
        std::snprintf(text, sizeof text,
                      "stage %zu shears at an inertial number I = %.3g, above %.3g (rate %.3g /s, "
                      "mean grain %.3g mm, confining %.3g MPa)",
                      k + 1, I, kMaxInertialNumber, st.axial_strain_rate, mean * 1e3,
                      st.confining_pressure * 1e-6);
        char hint[160];
        std::snprintf(hint, sizeof hint,
                      "lower axial_strain_rate_per_s below %.3g /s (quasi-static, I < %.0e: below "
                      "%.3g /s)",
                      st.axial_strain_rate * kMaxInertialNumber / I, kQuasiStaticInertialNumber,
                      st.axial_strain_rate * kQuasiStaticInertialNumber / I);
        throw Error(text, hint,
                    scene_.location_of({(at + "axial_strain_rate_per_s").c_str(),
                                        (at + "confining_pressure_mpa").c_str()}));
      }
    }
  }

  if (needs_dem())
  {
    const auto engines = registry_.dem_engines();
    if (std::find(engines.begin(), engines.end(), scene_.dem.engine) == engines.end())
      registry_.make_dem_engine(scene_); // throws the registry's message
  }
  if (needs_crack_solver())
  {
    const auto solvers = registry_.crack_solvers();
    if (std::find(solvers.begin(), solvers.end(), scene_.crack.solver) == solvers.end())
      registry_.make_crack_solver(scene_); // throws the registry's message
  }
}

namespace
{
/// The particles and contact network now. `coupler` (null without breakage) gives the
/// cracks; `original` holds the ids of the generated grains (the others are fragments).
NetworkSnapshot network_of(const DemEngine& dem, const Coupler* coupler,
                           const std::vector<ParticleId>& original, const StageSample& x)
{
  NetworkSnapshot n;
  n.stage = x.stage;
  n.axial_strain = x.axial_strain;
  n.time = x.time;
  std::vector<ParticleState> states;
  dem.particle_states(states);
  std::vector<ContactLoad> loads;
  dem.contact_loads(loads);
  auto find = [&](ParticleId id) -> const ParticleState*
  {
    const auto it = std::lower_bound(states.begin(), states.end(), id,
                                     [](const ParticleState& s, ParticleId v) { return s.id < v; });
    return it != states.end() && it->id == id ? &*it : nullptr;
  };
  for (const ContactLoad& l : loads)
  {
    if (!(l.particle < l.partner))
      continue; // each contact once
    const ParticleState* a = find(l.particle);
    const ParticleState* b = find(l.partner);
    if (!a || !b || a->fixed || b->fixed)
      continue;
    n.edges.push_back({a->position, b->position, l.force.norm()});
  }
  for (const ParticleState& st : states)
    if (!st.fixed)
    {
      n.shapes.push_back(dem.shape(st.id));
      n.ids.push_back(st.id);
      n.velocity.push_back(st.velocity);
      n.angle.push_back(st.angle);
      const bool generated = std::binary_search(original.begin(), original.end(), st.id);
      n.fate.push_back(generated ? ParticleFate::intact : ParticleFate::fragment);
      std::vector<Vec2> crack;
      if (coupler)
      {
        // Crack paths are kept in the body frame (coupler.h): to the world frame.
        const RigidTransform world{st.angle, st.position};
        for (const Vec2& p : coupler->history(st.id).path)
          crack.push_back(world.apply(p));
      }
      n.cracks.push_back(std::move(crack));
    }
  return n;
}

/// Marks, in every snapshot, the particles that break later: those not alive at the end
/// (`alive`, sorted; a particle leaves the engine only by breaking).
void mark_later_breakage(std::vector<NetworkSnapshot>& networks,
                         const std::vector<ParticleId>& alive)
{
  for (NetworkSnapshot& n : networks)
    for (std::size_t i = 0; i < n.ids.size(); ++i)
      if (!std::binary_search(alive.begin(), alive.end(), n.ids[i]))
        n.fate[i] = n.fate[i] == ParticleFate::intact ? ParticleFate::breaks
                                                      : ParticleFate::fragment_breaks;
}
/// The stresses in the sub-circles now: concentric with the sample's boundary, radii as
/// fractions of its equivalent radius, the solid fraction the boundary's. `areas_by_id`
/// caches the particles' areas (they change only by breakage, which makes new ids).
SubCircleSample sub_circles_of(const DemEngine& dem, int stage, double axial_strain,
                               const std::vector<double>& fractions, double thickness,
                               std::map<ParticleId, double>& areas_by_id)
{
  SubCircleSample s;
  s.stage = stage;
  s.axial_strain = axial_strain;
  const BoundaryState b = dem.boundary_state();
  std::vector<ParticleState> states;
  dem.particle_states(states);
  std::vector<ContactLoad> loads;
  dem.contact_loads(loads);
  std::vector<Mat2> moments;
  contact_moments(states, loads, moments);
  std::vector<Vec2> centroids;
  std::vector<double> areas;
  std::vector<Mat2> free_moments;
  for (std::size_t k = 0; k < states.size(); ++k)
    if (!states[k].fixed)
    {
      centroids.push_back(states[k].position);
      auto [it, fresh] = areas_by_id.try_emplace(states[k].id, 0.0);
      if (fresh)
        it->second = dem.shape(states[k].id).area();
      areas.push_back(it->second);
      free_moments.push_back(moments[k]);
    }
  const double radius = std::sqrt(b.area / M_PI);
  const double solid_fraction = b.area > 0.0 ? b.solid_area / b.area : 0.0;
  for (double f : fractions)
  {
    int n = 0;
    s.stress.push_back(sub_circle_stress(centroids, areas, free_moments, b.centre, f * radius,
                                         solid_fraction, thickness, &n));
    s.n_particles.push_back(n);
  }
  return s;
}

TrajectoryFrame trajectory_frame_of(const DemEngine& dem, int stage, double axial_strain)
{
  TrajectoryFrame f;
  f.stage = stage;
  f.axial_strain = axial_strain;
  std::vector<ParticleState> states;
  dem.particle_states(states);
  for (const ParticleState& st : states)
    if (!st.fixed)
    {
      f.ids.push_back(st.id);
      f.positions.push_back(st.position);
    }
  return f;
}
} // namespace

/// The state of a run between its stages (Simulation::start() to finish()).
struct Simulation::Running
{
  std::chrono::steady_clock::time_point start;
  RunReport report;
  std::unique_ptr<CrackSolver> crack;
  std::unique_ptr<DemEngine> dem;
  std::unique_ptr<StageRunner> runner;
  std::unique_ptr<Coupler> coupler;
  std::vector<ParticleId> original; ///< the generated grains' ids, sorted
  std::size_t next = 0;             ///< the next stage to run
  bool broken = false;              ///< a stage was interrupted: the state is not usable
  bool finished = false;            ///< finish() has moved the report out
  /// What the stage's outputs have taken so far (reset at the start of each stage).
  struct Track
  {
    std::size_t network = 0; ///< index of the next force-network strain (sorted)
    double next_frame = 0.0; ///< axial strain of the next trajectory frame
    double last_strain = -1.0;
    std::map<ParticleId, double> areas_by_id; ///< m^2, sub_circles_of's cache
  } track;
  bool resume_stage = false; ///< start_from(): the next run_stage() resumes stage `next`
  bool in_stage = false;     ///< inside run_stage(): write_state() may be called
};

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;

namespace
{
std::vector<ParticleId> free_ids(const DemEngine& dem)
{
  std::vector<ParticleState> states;
  dem.particle_states(states);
  std::vector<ParticleId> ids;
  for (const ParticleState& st : states)
    if (!st.fixed)
      ids.push_back(st.id);
  std::sort(ids.begin(), ids.end());
  return ids;
}
} // namespace

RunReport Simulation::run(const ProgressFn& progress)
{
  if (scene_.specimen)
  {
    check();
    const auto start = std::chrono::steady_clock::now();
    RunReport report;
    std::unique_ptr<CrackSolver> solver = registry_.make_crack_solver(scene_);
    report.crack_solver_built = true;
    report.specimen = run_specimen(scene_, *solver,
                                   [&](const std::string& stage, double f)
                                   {
                                     if (progress)
                                       progress(RunProgress{stage, 1, 1, f, nullptr, 0.0});
                                   });
    report.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  }
  start(progress);
  while (!stages_done())
    run_stage(progress);
  return finish();
}

void Simulation::start(const ProgressFn& progress)
{
  begin(nullptr, progress);
}

void Simulation::start_from(StateReader& in, const ProgressFn& progress)
{
  begin(&in, progress);
}

namespace
{
/// The layout of the Simulation's own part of a checkpoint.
constexpr std::string_view kSimulationStateTag = "simulation state 4";

/// The run-report parts a checkpoint carries, for both directions (io = put or get; `n`
/// reads or writes a count and, when reading, resizes).
template <class Io, class Count, class R>
void report_so_far_fields(Io&& io, Count&& n, R& report)
{
  n(report.samples);
  for (auto& x : report.samples)
    state_fields::sample_fields(io, x);
  n(report.stages);
  for (auto& st : report.stages)
    state_fields::report_with_rounds(io, st);
  n(report.sub_circles);
  for (auto& c : report.sub_circles)
  {
    io(c.stage);
    io(c.axial_strain);
    io(c.stress);
    io(c.n_particles);
  }
  n(report.trajectory_frames);
  for (auto& f : report.trajectory_frames)
  {
    io(f.stage);
    io(f.axial_strain);
    io(f.ids);
    io(f.positions);
  }
  n(report.networks);
  for (auto& w : report.networks)
  {
    io(w.stage);
    io(w.axial_strain);
    io(w.time);
    n(w.edges);
    for (auto& e : w.edges)
    {
      io(e.a);
      io(e.b);
      io(e.normal_force);
    }
    io(w.ids);
    io(w.velocity);
    io(w.angle);
    io(w.fate);
    n(w.cracks);
    for (auto& c : w.cracks)
      io(c);
  }
  io(report.warnings);
  io(report.solid_area);
}
} // namespace

void Simulation::write_state(StateWriter& out) const
{
  require(running_ && running_->in_stage && !running_->finished,
          "write_state() outside a check of a loading stage",
          "call it from the check hook (Simulation::set_check_hook)", scene_.source);
  const Running& r = *running_;
  out.tag(kSimulationStateTag);
  out.put(static_cast<std::uint64_t>(scene_.seed));
  out.put(static_cast<std::uint64_t>(scene_.stages.size()));
  out.put(static_cast<std::uint64_t>(r.report.particles.shapes.size()));
  out.put(static_cast<std::uint64_t>(r.next));
  // The run's wall time so far, so that a resumed run's (summary.json wall_time_s) counts
  // the time before the checkpoint as its stages' do.
  out.put(std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count());
  out.put(r.original);
  out.put(static_cast<std::uint64_t>(r.track.network));
  out.put(r.track.next_frame);
  out.put(r.track.last_strain);
  out.put(static_cast<std::uint64_t>(r.track.areas_by_id.size()));
  for (const auto& [id, a] : r.track.areas_by_id)
  {
    out.put(id);
    out.put(a);
  }
  auto put = [&](const auto& v) { out.put(v); };
  auto count = [&](const auto& v) { out.put(static_cast<std::uint64_t>(v.size())); };
  report_so_far_fields(put, count, r.report);
  // The shapes of the snapshots: their vertices.
  for (const NetworkSnapshot& w : r.report.networks)
  {
    out.put(static_cast<std::uint64_t>(w.shapes.size()));
    for (const ConvexPolygon& p : w.shapes)
      out.put(p.vertices());
  }
  r.dem->save_state(out);
  if (r.coupler)
    r.coupler->save_state(out);
  r.runner->save_state(out);
}

void Simulation::begin(StateReader* in, const ProgressFn& progress)
{
  if (scene_.specimen)
    throw Error("a specimen scene has no loading stages to run one by one",
                "run it whole (Simulation::run, rubble.run)", scene_.source);
  if (running_)
    throw Error("this simulation has already started", "make a new Simulation to run again",
                scene_.source);
  check();
  running_ = std::make_unique<Running>();
  Running& r = *running_;
  r.start = std::chrono::steady_clock::now();
  RunReport& report = r.report;
  const int n_stages = static_cast<int>(scene_.stages.size());
  if (progress)
    progress(RunProgress{"generating particles", 0, n_stages, 0.0, nullptr, 0.0});
  report.particles = *particles_; // generated by check()
  for (const ConvexPolygon& p : report.particles.shapes)
    report.solid_area += p.area();
  if (progress)
    progress(RunProgress{"generating particles", 0, n_stages, 1.0, nullptr, 0.0});

  if (in)
  {
    auto refuse = [&](const char* what)
    {
      throw Error(std::string("the checkpoint was written for another scene: its ") + what +
                      " differs",
                  "resume with the scene the checkpoint was written with", scene_.source);
    };
    in->expect(kSimulationStateTag);
    std::uint64_t v = 0;
    in->get(v);
    if (v != static_cast<std::uint64_t>(scene_.seed))
      refuse("seed");
    in->get(v);
    if (v != scene_.stages.size())
      refuse("number of stages");
    in->get(v);
    if (v != report.particles.shapes.size())
      refuse("number of particles");
    in->get(v);
    if (v >= scene_.stages.size())
      refuse("stage in progress");
    r.next = static_cast<std::size_t>(v);
    double elapsed = 0.0; // s, before the checkpoint
    in->get(elapsed);
    require(std::isfinite(elapsed) && elapsed >= 0.0,
            "the checkpoint holds an impossible wall time", "start the run again from its scene",
            "checkpoint");
    r.start -= std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(elapsed));
    in->get(r.original);
    in->get(v);
    r.track.network = static_cast<std::size_t>(v);
    in->get(r.track.next_frame);
    in->get(r.track.last_strain);
    in->get(v);
    for (std::uint64_t k = 0; k < v; ++k)
    {
      ParticleId id;
      double a = 0.0;
      in->get(id);
      in->get(a);
      r.track.areas_by_id.emplace(id, a);
    }
    auto get = [&](auto& x) { in->get(x); };
    auto count = [&](auto& x)
    {
      std::uint64_t n = 0;
      in->get(n);
      // Reason: every element takes at least a byte; more than the file holds is damage.
      constexpr std::uint64_t kMaxElements = std::uint64_t{1} << 40;
      require(n < kMaxElements, "the checkpoint holds an impossible count",
              "start the run again from its scene", "checkpoint");
      x.resize(static_cast<std::size_t>(n));
    };
    const double solid_area = report.solid_area;
    report_so_far_fields(get, count, report);
    report.solid_area = solid_area;
    std::vector<Vec2> vertices;
    for (NetworkSnapshot& w : report.networks)
    {
      in->get(v);
      w.shapes.clear();
      for (std::uint64_t k = 0; k < v; ++k)
      {
        in->get(vertices);
        w.shapes.emplace_back(vertices);
      }
    }
  }

  // Only what the scene declares is built.
  if (needs_crack_solver())
  {
    r.crack = registry_.make_crack_solver(scene_);
    report.crack_solver_built = true;
  }
  if (!needs_dem())
    return;
  r.dem = registry_.make_dem_engine(scene_);
  r.dem->set_threads(threads_);
  report.dem_built = true;
  if (in)
    r.dem->restore_state(*in);
  else
  {
    const ParticleSet& set = report.particles;
    for (std::size_t i = 0; i < set.shapes.size(); ++i)
      r.dem->add_particle(ParticleDef{set.shapes[i], set.material[i], {0.0, 0.0}, 0.0, false});
    r.dem->set_boundary(scene_.boundary.type);
  }
  r.runner = std::make_unique<StageRunner>(*r.dem, scene_);
  if (r.crack)
  {
    r.coupler = std::make_unique<Coupler>(*r.dem, *r.crack, scene_, threads_);
    r.runner->set_coupler(r.coupler.get());
    if (in)
      r.coupler->restore_state(*in);
  }
  if (in)
  {
    r.runner->restore_state(*in);
    r.resume_stage = true;
  }
  else
    r.original = free_ids(*r.dem);
}

Simulation::Running& Simulation::running(const char* what)
{
  if (!running_)
    throw Error(std::string("Simulation::") + what + " before start()",
                "call start() first (run() does it all)", scene_.source);
  if (running_->finished)
    throw Error(std::string("Simulation::") + what + " after finish()",
                "make a new Simulation to run again", scene_.source);
  if (running_->broken)
    throw Error("this simulation's last stage was interrupted, so its state is not usable",
                "make a new Simulation to run again", scene_.source);
  return *running_;
}

bool Simulation::stages_done() const
{
  return !running_ || running_->next >= scene_.stages.size();
}

std::size_t Simulation::next_stage() const
{
  return running_ ? running_->next : 0;
}

const DemEngine* Simulation::engine() const
{
  return running_ ? running_->dem.get() : nullptr;
}

const RunReport* Simulation::report_so_far() const
{
  return running_ ? &running_->report : nullptr;
}

const StageReport& Simulation::run_stage(const ProgressFn& progress)
{
  Running& r = running("run_stage()");
  if (r.next >= scene_.stages.size())
    throw Error("all " + std::to_string(scene_.stages.size()) + " stages have run",
                "call finish() for the report", scene_.source);
  const std::size_t k = r.next;
  RunReport& report = r.report;
  DemEngine& dem = *r.dem;
  const int n_stages = static_cast<int>(scene_.stages.size());
  // Force networks of a shear stage, when its axial strain first reaches each of the
  // requested strains.
  std::vector<double> wanted = scene_.output.force_network_strains;
  std::sort(wanted.begin(), wanted.end());
  const OutputDef& o = scene_.output;
  if (!r.resume_stage)
    r.track = Running::Track{};
  Running::Track& t = r.track;
  auto on_sample = [&](const StageSample& x)
  {
    if (scene_.stages[k].type != StageType::biaxial_shear)
      return;
    const int stage = static_cast<int>(k);
    t.last_strain = x.axial_strain;
    if (!o.sub_circle_radii.empty())
      report.sub_circles.push_back(sub_circles_of(dem, stage, x.axial_strain, o.sub_circle_radii,
                                                  scene_.dem.thickness, t.areas_by_id));
    if (o.trajectory_strain_step > 0.0 && x.axial_strain >= t.next_frame)
    {
      report.trajectory_frames.push_back(trajectory_frame_of(dem, stage, x.axial_strain));
      while (t.next_frame <= x.axial_strain)
        t.next_frame += o.trajectory_strain_step;
    }
    if (t.network < wanted.size() && x.axial_strain >= wanted[t.network])
    {
      while (t.network < wanted.size() && x.axial_strain >= wanted[t.network])
        ++t.network;
      report.networks.push_back(network_of(dem, r.coupler.get(), r.original, x));
    }
  };
  // The cycle the stage began at: now, or for a stage resumed from a checkpoint its first
  // sample's (the runner's first sample is taken before its first step).
  std::int64_t first_cycle = dem.diagnostics().cycles;
  if (r.resume_stage)
  {
    const auto own =
        std::find_if(report.samples.begin(), report.samples.end(),
                     [&](const StageSample& x) { return x.stage == static_cast<int>(k); });
    if (own != report.samples.end())
      first_cycle = own->cycle;
  }
  std::function<void()> at_check;
  if (check_hook_)
    at_check = [&]
    {
      check_hook_(RunProgress{scene_.stages[k].name, static_cast<int>(k) + 1, n_stages, 0.0,
                              &report.samples.back(), dem.time_step(), first_cycle});
    };
  auto stage_progress = [&](const std::string& name, double f)
  {
    if (progress)
      progress(RunProgress{name, static_cast<int>(k) + 1, n_stages, f,
                           report.samples.empty() ? nullptr : &report.samples.back(),
                           dem.time_step(), first_cycle});
  };
  r.broken = true; // until the stage has run to its end
  r.in_stage = true;
  report.stages.push_back(
      r.resume_stage ? r.runner->resume(report.samples, stage_progress, on_sample, at_check)
                     : r.runner->run(static_cast<int>(k), report.samples, stage_progress, on_sample,
                                     at_check));
  r.in_stage = false;
  r.resume_stage = false;
  r.broken = false;
  ++r.next;
  const StageReport& done = report.stages.back();
  const StageDef& def = scene_.stages[k];
  char text[320];
  if (!done.reached)
  {
    std::snprintf(text, sizeof text,
                  "stage %zu (%s) stopped at its cycle cap, max_cycles = %lld, without "
                  "reaching its target",
                  k + 1, done.name.c_str(), static_cast<long long>(def.max_cycles));
    report.warnings.push_back(text);
  }
  if (def.type == StageType::biaxial_shear && done.inertial_number > kQuasiStaticInertialNumber)
  {
    std::snprintf(text, sizeof text,
                  "stage %zu (%s) sheared at an inertial number I = %.3g, above the "
                  "quasi-static limit %.0e: its response depends on the rate",
                  k + 1, done.name.c_str(), done.inertial_number, kQuasiStaticInertialNumber);
    report.warnings.push_back(text);
  }
  if (def.type == StageType::biaxial_shear && done.transit_stress_ratio > kMaxTransitStressRatio)
  {
    std::snprintf(text, sizeof text,
                  "stage %zu (%s) sheared too fast for its sample's wave transit (transit "
                  "stress ratio %.3g, above %.2g): its lateral servo lags and sigma_2 leaves "
                  "the confining pressure; shear at axial_strain_rate_per_s = %.3g or less",
                  k + 1, done.name.c_str(), done.transit_stress_ratio, kMaxTransitStressRatio,
                  def.axial_strain_rate * kMaxTransitStressRatio / done.transit_stress_ratio);
    report.warnings.push_back(text);
  }
  if (def.type == StageType::biaxial_shear && k > 0 &&
      report.stages[k - 1].type == StageType::hydrostatic && done.inertial_number > 0.0 &&
      report.stages[k - 1].area_rate_inertial_number_end > kMaxCreepShare * done.inertial_number)
  {
    const StageReport& before = report.stages[k - 1];
    char creep[480];
    std::snprintf(creep, sizeof creep,
                  "stage %zu (%s) started while its sample still compacted at %.2g of the "
                  "shear's rate (stage %zu, %s, ended on a creep I = %.3g, the shear's I = "
                  "%.3g): its early volumetric strain is partly creep and its state not "
                  "settled; end stage %zu at area_rate_inertial_number = %.3g or less",
                  k + 1, done.name.c_str(),
                  before.area_rate_inertial_number_end / done.inertial_number, k,
                  before.name.c_str(), before.area_rate_inertial_number_end, done.inertial_number,
                  k, kSettledCreepShare * done.inertial_number);
    report.warnings.push_back(creep);
  }
  // The trajectories end with the stage.
  if (o.trajectory_strain_step > 0.0 && !report.trajectory_frames.empty() &&
      report.trajectory_frames.back().stage == static_cast<int>(k) &&
      report.trajectory_frames.back().axial_strain < t.last_strain)
    report.trajectory_frames.push_back(
        trajectory_frame_of(dem, static_cast<int>(k), t.last_strain));
  return done;
}

RunReport Simulation::finish()
{
  Running& r = running("finish()");
  if (r.next < scene_.stages.size())
    throw Error("finish() with " + std::to_string(scene_.stages.size() - r.next) +
                    " stages still to run",
                "call run_stage() until stages_done()", scene_.source);
  RunReport report = std::move(r.report);
  if (r.dem)
  {
    DemEngine& dem = *r.dem;
    std::vector<ParticleState> states;
    dem.particle_states(states);
    for (const ParticleState& st : states)
      if (!st.fixed)
      {
        report.final_shapes.push_back(dem.shape(st.id));
        report.final_material.push_back(st.material);
        report.final_fragment.push_back(
            std::binary_search(r.original.begin(), r.original.end(), st.id) ? 0 : 1);
      }
    mark_later_breakage(report.networks, free_ids(dem));
    if (r.coupler)
    {
      report.breakage = r.coupler->totals();
      report.n_cracked = r.coupler->n_cracked();
      if (report.breakage.failed_analyses > 0)
        report.warnings.push_back(
            std::to_string(report.breakage.failed_analyses) +
            " crack analyses could not be completed and their particles were left as they "
            "were for that round (summary.json crack_analyses_failed); the first: " +
            report.breakage.first_failure);
    }
    report.dem_substitutions = dem.substitutions(); // after the boundary is built
    report.dem_cycles = dem.diagnostics().cycles;
    report.time_step = dem.time_step();
  }
  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
  r.finished = true; // the report has been moved out
  return report;
}

} // namespace rubble
