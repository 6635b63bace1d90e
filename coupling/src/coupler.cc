#include "rubble/coupler.h"

#include "rubble/error.h"
#include "rubble/state_io.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

namespace rubble
{
namespace
{
constexpr const char* kWhere = "coupler";

/// The body frame of a particle: centroid at the origin, rotated back by its angle.
RigidTransform to_body(const ParticleState& st)
{
  const RigidTransform back{-st.angle, {0.0, 0.0}};
  return {-st.angle, -back.apply(st.position)};
}
RigidTransform to_world(const ParticleState& st)
{
  return {st.angle, st.position};
}

const CrackHistory kNoHistory{};

/// The longest boundary a contact's force is spread over, as a fraction of the particle's
/// perimeter (1). Reason: a contact flattened on a convex particle covers at most about one
/// side of it; a crushing width |F| / (t sigma_ci) beyond that means the whole particle is
/// crushed, which the crack analysis sees as a load over half its boundary (the XFEM solver
/// refuses a load longer than the perimeter: measured on 5-10 mm fragments in force chains
/// of BE 2 MPa, 400 grains, 29 failed analyses).
constexpr double kMaxContactWidthFraction = 0.5;

} // namespace

double Coupler::contact_width(const ContactLoad& load, const MaterialDef& material,
                              double thickness) const
{
  switch (scene_.effects.breakage->contact_width)
  {
  case ContactWidth::crushing:
    return load.force.norm() / (thickness * material.ucs);
  case ContactWidth::overlap:
    return load.length;
  case ContactWidth::point:
    return 0.0;
  }
  return 0.0;
}

Coupler::Coupler(DemEngine& dem, CrackSolver& solver, const SceneDef& scene, int threads)
    : dem_(dem), solver_(solver), scene_(scene),
      threads_(threads > 0 ? threads
                           : std::max(1, static_cast<int>(std::thread::hardware_concurrency())))
{
  require(scene.effects.breakage.has_value(), "the coupler needs [effects.breakage]",
          "declare [effects.breakage] in the scene", kWhere);
}

std::int64_t Coupler::interval_cycles(double interval_percent, std::int64_t stage_cycles)
{
  require(interval_percent > 0.0, "the breakage interval must be positive",
          "set effects.breakage.interval_percent > 0", kWhere);
  return std::max<std::int64_t>(
      1, std::llround(interval_percent / 100.0 * static_cast<double>(stage_cycles)));
}

const CrackHistory& Coupler::history(ParticleId id) const
{
  const auto it = histories_.find(id);
  return it == histories_.end() ? kNoHistory : it->second;
}

int Coupler::n_cracked() const
{
  int n = 0;
  for (const auto& [id, h] : histories_)
    if (!h.empty() && dem_.alive(id))
      ++n;
  return n;
}

BreakageRound Coupler::round()
{
  const auto start = std::chrono::steady_clock::now();
  BreakageRound r;
  states_.clear();
  loads_.clear();
  dem_.particle_states(states_);
  dem_.contact_loads(loads_);

  // Jobs in increasing id order; loads are grouped by particle in the same order.
  jobs_.clear();
  std::size_t l = 0;
  for (std::size_t s = 0; s < states_.size(); ++s)
  {
    const ParticleState& st = states_[s];
    while (l < loads_.size() && loads_[l].particle < st.id)
      ++l;
    std::size_t end = l;
    while (end < loads_.size() && loads_[end].particle == st.id)
      ++end;
    if (st.fixed)
      continue;
    if (st.on_boundary)
    {
      ++r.skipped_boundary;
      continue;
    }
    if (dem_.shape(st.id).equivalent_diameter() < scene_.effects.breakage->min_diameter)
    {
      ++r.skipped_small;
      continue;
    }
    if (end - l < 2)
    {
      // The crack solver's contract: fewer than two loads is no crack. Not calling it is
      // therefore exact, not a screen.
      ++r.skipped_unloaded;
      continue;
    }
    jobs_.push_back({st.id, s, l, end - l});
  }
  r.analysed = static_cast<int>(jobs_.size());

  // Analyses, in parallel by particle. Each job writes only its own result slot.
  results_.assign(jobs_.size(), CrackResult{});
  std::vector<ConvexPolygon> shapes;
  shapes.reserve(jobs_.size());
  for (const Job& j : jobs_)
  {
    // A rigid particle's body-frame shape never changes: it is computed once, so that the
    // solver sees the very same vertices every round (and can keep its mesh and
    // factorization) instead of a re-rotated copy that differs in the last bits.
    auto it = body_shapes_.find(j.id);
    if (it == body_shapes_.end())
      it =
          body_shapes_.emplace(j.id, dem_.shape(j.id).transformed(to_body(states_[j.state]))).first;
    shapes.push_back(it->second);
  }
  std::atomic<std::size_t> next{0};
  // A particle whose analysis fails (a numerical failure of the solver on one grain) is left
  // as it was for this round; the others go on. Each slot is written by its own job only.
  std::vector<std::string> failures(jobs_.size());
  auto work = [&]()
  {
    CrackAnalysisInput in;
    for (std::size_t k = next++; k < jobs_.size(); k = next++)
    {
      const Job& j = jobs_[k];
      const ParticleState& st = states_[j.state];
      const RigidTransform body = to_body(st);
      const Mat2 back = body.rotation();
      in.id = j.id;
      in.shape = &shapes[k];
      in.material = &scene_.materials[static_cast<std::size_t>(st.material)];
      in.thickness = scene_.dem.thickness;
      in.history = &history(j.id);
      in.loads.clear();
      const double max_width = kMaxContactWidthFraction * shapes[k].perimeter();
      for (std::size_t q = j.first_load; q < j.first_load + j.n_loads; ++q)
        in.loads.push_back(
            {body.apply(loads_[q].point), back * loads_[q].force,
             std::min(contact_width(loads_[q], *in.material, in.thickness), max_width)});
      try
      {
        results_[k] = solver_.analyse(in);
      }
      catch (const Error& e)
      {
        results_[k] = CrackResult{};
        failures[k] = e.what();
      }
    }
  };
  const int n_threads = std::min<int>(threads_, static_cast<int>(jobs_.size()));
  if (n_threads <= 1)
    work();
  else
  {
    std::vector<std::thread> pool;
    for (int t = 0; t < n_threads; ++t)
      pool.emplace_back(work);
    for (std::thread& t : pool)
      t.join();
  }

  // Events in id order.
  const double min_fraction = scene_.effects.breakage->min_fragment_fraction;
  std::vector<BreakageEvent> events;
  std::vector<ParticleId> parents;
  for (std::size_t k = 0; k < jobs_.size(); ++k)
  {
    CrackResult& res = results_[k];
    const Job& j = jobs_[k];
    if (!failures[k].empty())
    {
      ++r.failed_analyses;
      if (totals_.first_failure.empty())
        totals_.first_failure = failures[k];
      continue; // its history and shape stay as they were
    }
    r.solves += res.n_solves;
    r.enrichments_removed += res.n_enrichments_removed;
    r.started_tensile += res.start == CrackStart::tensile ? 1 : 0;
    r.started_shear += res.start == CrackStart::shear ? 1 : 0;
    r.growth_steps += res.n_growth_steps;
    r.arrest_steps += res.n_arrest_steps;
    r.failing_elsewhere += res.fails_elsewhere ? 1 : 0;
    r.chips_dropped += res.chip_dropped ? 1 : 0;
    if (res.outcome == CrackOutcome::no_crack)
      continue;
    if (res.outcome == CrackOutcome::stopped)
    {
      ++r.newly_cracked;
      histories_[j.id] = std::move(res.history);
      continue;
    }
    require(res.piece_a && res.piece_b, "the crack solver reported a break without pieces",
            "a CrackSolver must set piece_a and piece_b when the outcome is broken", kWhere);
    const double parent_area = shapes[k].area();
    if (std::min(res.piece_a->area(), res.piece_b->area()) < min_fraction * parent_area)
    {
      // The particle stays as it was before the round (its earlier crack, if any): the
      // crack that makes the sliver runs through it, and a particle kept whole with such a
      // crack has pieces that nothing holds together (a singular crack analysis next round).
      ++r.rejected_slivers;
      continue;
    }
    const ParticleState& st = states_[j.state];
    const RigidTransform world = to_world(st);
    events.push_back({j.id, res.piece_a->transformed(world), res.piece_b->transformed(world)});
    parents.push_back(j.id);
    // A grain, not an analysis: only a split that passed the fragment rules above counts.
    r.second_failure_splits += res.n_second_failure_splits > 0 ? 1 : 0;
  }
  std::vector<ParticleId> children;
  if (!events.empty())
    dem_.apply_breakage(events, children);
  for (const ParticleId p : parents)
  {
    histories_.erase(p);
    body_shapes_.erase(p);
    solver_.forget(p);
  }
  r.broken = static_cast<int>(events.size());

  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++totals_.rounds;
  totals_.broken += r.broken;
  totals_.rejected_slivers += r.rejected_slivers;
  totals_.started_tensile += r.started_tensile;
  totals_.started_shear += r.started_shear;
  totals_.growth_steps += r.growth_steps;
  totals_.arrest_steps += r.arrest_steps;
  totals_.failing_elsewhere += r.failing_elsewhere;
  totals_.second_failure_splits += r.second_failure_splits;
  totals_.chips_dropped += r.chips_dropped;
  totals_.failed_analyses += r.failed_analyses;
  totals_.wall_seconds += r.wall_seconds;
  totals_.cache = solver_.cache_use();
  return r;
}

namespace
{
/// The layout of Coupler's state; a change of what save_state() writes changes it.
constexpr std::string_view kCouplerStateTag = "coupler state 1";

template <class Io, class Totals>
void totals_fields(Io&& io, Totals& t)
{
  io(t.rounds);
  io(t.broken);
  io(t.rejected_slivers);
  io(t.started_tensile);
  io(t.started_shear);
  io(t.growth_steps);
  io(t.arrest_steps);
  io(t.failing_elsewhere);
  io(t.second_failure_splits);
  io(t.chips_dropped);
  io(t.failed_analyses);
  io(t.first_failure);
  io(t.wall_seconds);
  io(t.cache.budget_bytes);
  io(t.cache.builds);
  io(t.cache.evictions);
}
} // namespace

void Coupler::save_state(StateWriter& out) const
{
  out.tag(kCouplerStateTag);
  out.put(static_cast<std::uint64_t>(histories_.size()));
  for (const auto& [id, h] : histories_)
  {
    out.put(id.index);
    out.put(id.generation);
    out.put(h.path);
  }
  out.put(static_cast<std::uint64_t>(body_shapes_.size()));
  for (const auto& [id, shape] : body_shapes_)
  {
    out.put(id.index);
    out.put(id.generation);
    out.put(shape.vertices());
  }
  totals_fields([&](const auto& x) { out.put(x); }, totals_);
}

void Coupler::restore_state(StateReader& in)
{
  require(totals_.rounds == 0 && histories_.empty(),
          "a checkpoint is restored into a coupler that has run", "restore into a new coupler",
          "Coupler");
  in.expect(kCouplerStateTag);
  auto read_id = [&]
  {
    ParticleId id;
    in.get(id.index);
    in.get(id.generation);
    return id;
  };
  std::uint64_t n = 0;
  in.get(n);
  for (std::uint64_t k = 0; k < n; ++k)
  {
    const ParticleId id = read_id();
    in.get(histories_[id].path);
  }
  in.get(n);
  std::vector<Vec2> vertices;
  for (std::uint64_t k = 0; k < n; ++k)
  {
    const ParticleId id = read_id();
    in.get(vertices);
    body_shapes_.insert_or_assign(id, ConvexPolygon(vertices));
  }
  totals_fields([&](auto& x) { in.get(x); }, totals_);
}

} // namespace rubble
