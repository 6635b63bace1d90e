// XfemSolver: initiation, element-by-element propagation and splitting (paper §3.3), with
// a lock-free per-particle cache of XfemModel (see xfem_solver.h).
#include "rubble/fem/xfem_solver.h"

#include "rubble/error.h"
#include "rubble/fem/critical_distance.h"
#include "rubble/geometry/split.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>

namespace rubble::fem
{

struct XfemSolver::Cache
{
  /// Particle slots per chunk, chunks at most: 2^10 x 2^13 = 8.4 million particle indices.
  /// Reason: far above any assembly (the paper's has 1194 particles, ~10^4 after breakage);
  /// a particle with a larger index is analysed without caching.
  static constexpr std::size_t kChunkSize = 1024;
  static constexpr std::size_t kMaxChunks = 8192;

  struct Slot
  {
    ParticleId id;
    std::vector<Vec2> vertices;
    MaterialDef material;
    double thickness = 0.0;
    std::unique_ptr<XfemModel> model;
    // The budget's recency list (guarded by `lru_mutex`; Cache::victim picks from it): a slot
    // whose model is being analysed is not in it (`in_use`), so it is never evicted.
    std::size_t bytes = 0;      ///< model->memory_bytes() when it was last released
    std::uint64_t last_use = 0; ///< the cache's clock when it was last released
    Slot* newer = nullptr;
    Slot* older = nullptr;
    bool linked = false;
    bool in_use = false;
    bool live = false; ///< counted in `live_particles` (analysed, not forgotten)
  };
  struct Chunk
  {
    std::array<Slot, kChunkSize> slots;
  };
  std::array<std::atomic<Chunk*>, kMaxChunks> chunks{};

  std::size_t budget = 0; ///< bytes, 0 = unlimited
  std::mutex lru_mutex;
  Slot* newest = nullptr;
  Slot* oldest = nullptr;
  CacheStats stats;               ///< guarded by lru_mutex
  std::uint64_t clock = 0;        ///< analyses released so far (guarded by lru_mutex)
  std::size_t live_particles = 0; ///< particles analysed and not forgotten (lru_mutex)

  ~Cache()
  {
    for (auto& c : chunks)
      delete c.load();
  }

  /// The slot of `index`, allocated on first use (lock-free: a lost race frees its chunk).
  Slot* slot(std::uint32_t index)
  {
    const std::size_t ci = index / kChunkSize;
    if (ci >= kMaxChunks)
      return nullptr;
    Chunk* chunk = chunks[ci].load(std::memory_order_acquire);
    if (!chunk)
    {
      auto* fresh = new Chunk;
      if (chunks[ci].compare_exchange_strong(chunk, fresh, std::memory_order_acq_rel))
        chunk = fresh;
      else
        delete fresh; // another thread won; `chunk` now holds its pointer
    }
    return &chunk->slots[index % kChunkSize];
  }

  const Slot* find(ParticleId id) const
  {
    const std::size_t ci = id.index / kChunkSize;
    if (ci >= kMaxChunks)
      return nullptr;
    const Chunk* chunk = chunks[ci].load(std::memory_order_acquire);
    if (!chunk)
      return nullptr;
    const Slot& s = chunk->slots[id.index % kChunkSize];
    return s.model && s.id == id ? &s : nullptr;
  }

  // --- LRU list (callers hold lru_mutex) ---
  void unlink(Slot* s)
  {
    if (!s->linked)
      return;
    (s->newer ? s->newer->older : newest) = s->older;
    (s->older ? s->older->newer : oldest) = s->newer;
    s->newer = s->older = nullptr;
    s->linked = false;
  }
  void link_newest(Slot* s)
  {
    s->older = newest;
    s->newer = nullptr;
    (newest ? newest->newer : oldest) = s;
    newest = s;
    s->linked = true;
  }
  /// Drops the slot's model from the accounting; the model itself goes to `dropped`, to be
  /// destroyed outside the lock.
  void drop(Slot* s, std::vector<std::unique_ptr<XfemModel>>& dropped)
  {
    unlink(s);
    stats.bytes -= s->bytes;
    s->bytes = 0;
    if (s->model)
    {
      --stats.models;
      dropped.push_back(std::move(s->model));
    }
  }

  /// Takes the slot out of the LRU list for an analysis.
  void acquire(Slot* s)
  {
    std::lock_guard<std::mutex> lock(lru_mutex);
    unlink(s);
    s->in_use = true;
  }

  /// The model to drop when the cache is over its budget after `current` was used: the
  /// least recently used one if it is stale (unused for more than two analyses per live
  /// particle: its particle is no longer analysed, e.g. it joined the boundary), otherwise the
  /// most recently used one other than `current`. Reason: the coupler analyses the particles
  /// in the same order every round, a cyclic scan, and least-recently-used eviction of a
  /// cyclic scan longer than the cache drops exactly the model needed next (no hits at all);
  /// dropping the newest keeps a fixed part of the scan cached, so that a budget holding C
  /// models of a round of N keeps about C - 1 hits per round.
  Slot* victim(const Slot* current) const
  {
    if (oldest && oldest != current && clock - oldest->last_use > 2 * live_particles)
      return oldest;
    return newest != current ? newest : current->older;
  }

  /// Puts the slot back as the most recently used, with its model's current size, and trims
  /// the others (victim()) to the budget. The slot itself is kept even if it alone exceeds
  /// the budget (its caller may still read it: XfemSolver::model).
  void release(Slot* s, bool built)
  {
    std::vector<std::unique_ptr<XfemModel>> dropped;
    if (s->model && budget > 0)
      s->model->release_setup_objects(); // a budget: keep what re-analysis needs only
    const std::size_t now = s->model ? s->model->memory_bytes() : 0;
    {
      std::lock_guard<std::mutex> lock(lru_mutex);
      s->in_use = false;
      s->last_use = ++clock;
      if (!s->live)
      {
        s->live = true;
        ++live_particles;
      }
      stats.builds += built ? 1 : 0;
      if (built)
        ++stats.models;
      stats.bytes = stats.bytes - s->bytes + now;
      s->bytes = now;
      if (s->model)
        link_newest(s);
      stats.peak_bytes = std::max(stats.peak_bytes, stats.bytes);
      while (budget > 0 && stats.bytes > budget)
      {
        Slot* v = victim(s);
        if (!v)
          break;
        drop(v, dropped);
        ++stats.evictions;
      }
    }
    // `dropped` is destroyed here, outside the lock.
  }
};

namespace
{
/// The safety factor of a cell whose averaged stress cannot fail (nonlocal_cell_stresses).
SafetyFactor holds()
{
  constexpr double inf = std::numeric_limits<double>::infinity();
  return SafetyFactor{inf, inf, inf, FailureMode::none};
}

bool same_material(const MaterialDef& a, const MaterialDef& b)
{
  return a.youngs_modulus == b.youngs_modulus && a.poisson_ratio == b.poisson_ratio &&
         a.ucs == b.ucs && a.hoek_brown_mi == b.hoek_brown_mi;
}

Vec2 rotate(const Vec2& v, double angle)
{
  const double c = std::cos(angle), s = std::sin(angle);
  return Vec2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

/// Growth at one tip: lowest SF around it and the direction it asks for.
struct TipCandidate
{
  int end = -1; // 0: front of the path, 1: back
  double sf = 0.0;
  Vec2 direction{0, 0};
  FailureMode mode = FailureMode::none;
};

CrackStart start_of(FailureMode m)
{
  return m == FailureMode::tensile ? CrackStart::tensile
         : m == FailureMode::shear ? CrackStart::shear
                                   : CrackStart::none;
}

/// The direction a crack takes. The paper's rule: Hoek–Brown's plane of the governing mode.
/// The critical-distance rule: with a tensile minor stress (sigma_3 < 0, compression
/// positive) an extension crack along sigma_1, perpendicular to the tension (Griffith; and
/// Eq. 16's phi tends to 90 deg there, where both planes meet); under biaxial compression the
/// Hoek–Brown shear plane. Reason: in the mixed tension-compression region the shear plane
/// lies a few degrees either side of sigma_1, and taking the one nearer the current direction
/// locks the crack onto whichever side the first element chose, which the mesh decides.
Vec2 growth_direction(const HoekBrown& hb, const PrincipalStress& p, FailureMode mode,
                      const Vec2& forward, bool critical_distance)
{
  if (critical_distance && p.sigma_3 < 0.0)
    mode = FailureMode::tensile;
  return crack_direction(hb, p, mode, forward);
}

/// True if no cell of the last solve fails by Hoek–Brown (every local safety factor >= 1).
/// Then no average of the cells' stresses fails either, so the critical-distance rule needs
/// no averages: Hoek–Brown's admissible stresses (with the tension cut-off) form a convex set
/// (sigma_1 - sigma_3 is convex in the stress tensor, -sqrt(m_i sigma_3 / sigma_ci + 1) and
/// -sigma_3 are convex because sigma_3 is concave), and an average with non-negative weights
/// is a convex combination. An exact shortcut, not a screen.
bool all_cells_hold(const std::vector<ElementResult>& el)
{
  for (const ElementResult& e : el)
    if (e.safety.value < 1.0)
      return false;
  return true;
}

double distance_to_polyline(const Vec2& p, const std::vector<Vec2>& path)
{
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
  {
    const Vec2 d = path[i + 1] - path[i];
    const double l2 = d.squaredNorm();
    const double t = l2 > 0.0 ? std::clamp((p - path[i]).dot(d) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (p - (path[i] + t * d)).norm());
  }
  return best;
}
} // namespace

XfemSolver::XfemSolver(const CrackDef& def, const XfemOptions& options)
    : def_(def), options_(options), cache_(std::make_unique<Cache>())
{
  require(def.target_elements >= 4, "crack.target_elements must be at least 4",
          "the paper uses about 120 elements per particle", "XfemSolver");
  require(def.cache_mb >= 0, "crack.cache_mb must not be negative", "0 means unlimited",
          "XfemSolver");
  cache_->budget = static_cast<std::size_t>(def.cache_mb) << 20;
  cache_->stats.budget_bytes = cache_->budget;
}

XfemSolver::CacheStats XfemSolver::cache_stats() const
{
  std::lock_guard<std::mutex> lock(cache_->lru_mutex);
  return cache_->stats;
}

CrackCacheUse XfemSolver::cache_use() const
{
  const CacheStats s = cache_stats();
  return CrackCacheUse{s.budget_bytes, s.builds, s.evictions};
}

XfemSolver::~XfemSolver() = default;

void XfemSolver::forget(ParticleId id)
{
  const std::size_t ci = id.index / Cache::kChunkSize;
  if (ci >= Cache::kMaxChunks)
    return;
  Cache::Chunk* chunk = cache_->chunks[ci].load(std::memory_order_acquire);
  if (!chunk)
    return;
  Cache::Slot& s = chunk->slots[id.index % Cache::kChunkSize];
  std::vector<std::unique_ptr<XfemModel>> dropped;
  {
    std::lock_guard<std::mutex> lock(cache_->lru_mutex);
    if (s.id == id && !s.in_use)
    {
      cache_->drop(&s, dropped);
      if (s.live)
      {
        s.live = false;
        --cache_->live_particles;
      }
    }
  }
}

const XfemModel* XfemSolver::model(ParticleId id) const
{
  const Cache::Slot* s = cache_->find(id);
  return s ? s->model.get() : nullptr;
}

CrackResult XfemSolver::analyse(const CrackAnalysisInput& input)
{
  return run(input, false).result;
}

XfemAnalysisDetail XfemSolver::analyse_detailed(const CrackAnalysisInput& input)
{
  return run(input, true);
}

struct XfemSolver::Lease
{
  Cache* cache = nullptr;
  Cache::Slot* slot = nullptr;
  bool built = false;
  std::unique_ptr<XfemModel> local;
  Lease() = default;
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  ~Lease()
  {
    if (slot)
      cache->release(slot, built);
  }
};

XfemModel* XfemSolver::model_for(const CrackAnalysisInput& input, Lease& lease)
{
  // The particle's model: cached per id, rebuilt when its shape or material changed, or when
  // the budget evicted it.
  Cache::Slot* slot = input.id.valid() ? cache_->slot(input.id.index) : nullptr;
  if (!slot)
  {
    lease.local =
        std::make_unique<XfemModel>(*input.shape, *input.material, input.thickness, def_, options_);
    return lease.local.get();
  }
  cache_->acquire(slot);
  lease.cache = cache_.get();
  lease.slot = slot;
  if (!slot->model || slot->id != input.id || slot->vertices != input.shape->vertices() ||
      !same_material(slot->material, *input.material) || slot->thickness != input.thickness)
  {
    if (slot->model)
    {
      std::vector<std::unique_ptr<XfemModel>> dropped;
      std::lock_guard<std::mutex> lock(cache_->lru_mutex);
      cache_->drop(slot, dropped); // the old model; the new one is counted at release
    }
    slot->model =
        std::make_unique<XfemModel>(*input.shape, *input.material, input.thickness, def_, options_);
    lease.built = true;
    slot->id = input.id;
    slot->vertices = input.shape->vertices();
    slot->material = *input.material;
    slot->thickness = input.thickness;
  }
  return slot->model.get();
}

CrackFields XfemSolver::fields(const CrackAnalysisInput& input, const std::vector<Vec2>& probes)
{
  require(input.shape && input.material && input.history,
          "crack analysis input needs a shape, a material and a history", "", "XfemSolver::fields");
  Lease lease;
  XfemModel* model = model_for(input, lease);
  model->set_crack(input.history->path);
  model->solve(input.loads);
  return collect_fields(*model, probes);
}

XfemAnalysisDetail XfemSolver::run(const CrackAnalysisInput& input, bool with_detail)
{
  require(input.shape && input.material && input.history,
          "crack analysis input needs a shape, a material and a history", "",
          "XfemSolver::analyse");
  XfemAnalysisDetail detail;
  CrackResult& result = detail.result;
  result.history = *input.history;
  if (input.loads.size() < 2)
    return detail;

  Lease lease; // returns the model to the cache (and trims it) when the analysis ends
  XfemModel* model = model_for(input, lease);

  const HoekBrown& hb = model->hoek_brown();
  std::vector<Vec2> path = input.history->path;
  auto through = [&](const std::vector<Vec2>& p)
  { return p.size() >= 2 && model->on_boundary(p.front()) && model->on_boundary(p.back()); };
  // The particle broken along a crack through it, if rubble::split makes two pieces of it;
  // otherwise the result is left as it is (the particle stays as its history says).
  auto break_along = [&](const std::vector<Vec2>& p)
  {
    SplitResult pieces = split(*input.shape, p.front(), p.back());
    if (pieces.status != SplitStatus::split)
    {
      // The line through two boundary points runs inside a convex particle unless both lie
      // on one face: it grazes (or, tilted by rounding, leaves a sliver below the polygon's
      // smallest area).
      result.chip_dropped =
          pieces.status == SplitStatus::grazes || pieces.status == SplitStatus::sliver_rejected;
      return;
    }
    result.history.path = p;
    result.outcome = CrackOutcome::broken;
    result.piece_a = std::move(pieces.left);
    result.piece_b = std::move(pieces.right);
  };
  if (through(path))
  {
    // A crack through the particle (a caller kept it although it splits the particle): its
    // pieces are not held together, so there is no static solution (the matrix is singular).
    // The particle is broken along it; nothing is solved or grown.
    break_along(path);
    return detail;
  }
  model->set_crack(path);
  path = model->crack_path(); // ends extended to cell edges
  model->solve(input.loads);
  ++result.n_solves;
  bool changed = path != input.history->path;

  // The stress that decides: the paper's (one element; the cells around a tip) or the
  // critical-distance average over the material's radius (critical_distance.h).
  const bool nonlocal = def_.growth == CrackGrowth::critical_distance;
  const double radius = nonlocal ? averaging_radius(*input.material) : 0.0;
  auto tip_stress = [&](const Vec2& tip, const Vec2& forward)
  {
    return nonlocal ? model->nonlocal_stress(tip, radius, forward)
                    : model->average_stress_at_tip(tip);
  };
  double excess = 0.0; // m: energy released beyond the fracture energy in this run, per G_c t

  auto finish_without_crack = [&]() -> XfemAnalysisDetail
  {
    if (with_detail)
    {
      detail.elements = model->elements();
      detail.reactions = model->reactions();
    }
    result.n_enrichments_removed = model->n_enrichments_removed();
    return std::move(detail);
  };

  // Initiation: the cell with the lowest safety factor below 1 (farther than the averaging
  // radius from `keep_clear` when it is given). Returns false if none fails.
  auto initiate = [&](const std::vector<Vec2>* keep_clear) -> bool
  {
    const auto& el = model->elements();
    thread_local std::vector<PrincipalStress> principal;
    thread_local std::vector<SafetyFactor> safety;
    principal.resize(el.size());
    safety.resize(el.size());
    if (nonlocal && all_cells_hold(el))
      return false;
    if (nonlocal)
    {
      thread_local std::vector<Eigen::Vector3d> s;
      thread_local std::vector<unsigned char> can_fail;
      model->nonlocal_cell_stresses(radius, hb, s, can_fail);
      for (std::size_t c = 0; c < el.size(); ++c)
      {
        principal[c] = principal_compression(s[c][0], s[c][1], s[c][2]);
        safety[c] = can_fail[c] ? safety_factor(hb, principal[c]) : holds();
      }
    }
    else
      for (std::size_t c = 0; c < el.size(); ++c)
      {
        principal[c] = el[c].principal;
        safety[c] = el[c].safety;
      }
    std::size_t worst = el.size();
    for (std::size_t c = 0; c < el.size(); ++c)
      if ((worst == el.size() || safety[c].value < safety[worst].value) &&
          (!keep_clear || distance_to_polyline(el[c].centroid, *keep_clear) > radius))
        worst = c;
    if (worst == el.size() || !(safety[worst].value < 1.0))
      return false;
    const ElementResult& e = el[worst];
    result.start =
        safety[worst].mode == FailureMode::tensile ? CrackStart::tensile : CrackStart::shear;
    result.start_point = e.centroid;
    const Vec2 d =
        growth_direction(hb, principal[worst], safety[worst].mode, Vec2(1.0, 0.0), nonlocal);
    const int c = static_cast<int>(worst);
    path = {model->exit_point(c, e.centroid, -d), model->exit_point(c, e.centroid, d)};
    const double drive = 1.0 / safety[worst].value;
    excess += (drive * drive - 1.0) * (path.back() - path.front()).norm();
    model->set_crack(path);
    path = model->crack_path();
    if (!through(path))
    {
      model->solve(input.loads);
      ++result.n_solves;
    }
    return true;
  };

  // Propagation: one element per step at the open tip with the largest driving ratio
  // D = 1 / SF. The paper's rule grows while D >= 1. The critical-distance rule adds the
  // run-arrest energy balance (xfem_solver.h): a crack running at fixed load keeps the
  // energy it released beyond the fracture energy, sum (D^2 - 1) da (D^2 = G / G_c for a
  // long tensile crack), and spends it on steps with D < 1, arresting when it is used up.
  auto grow = [&]()
  {
    std::array<bool, 2> stopped{false, false};
    const int max_steps = options_.max_growth_steps > 0 ? options_.max_growth_steps
                                                        : static_cast<int>(model->n_cells());
    for (int step = 0; step < max_steps && path.size() >= 2; ++step)
    {
      TipCandidate best;
      best.sf = nonlocal ? std::numeric_limits<double>::infinity() : 1.0;
      for (int end = 0; end < 2; ++end)
      {
        const Vec2& tip = end == 0 ? path.front() : path.back();
        const Vec2& prev = end == 0 ? path[1] : path[path.size() - 2];
        if (stopped[end] || model->on_boundary(tip))
          continue;
        const Vec2 forward = (tip - prev).normalized();
        const Eigen::Vector3d s = tip_stress(tip, forward);
        const PrincipalStress p = principal_compression(s[0], s[1], s[2]);
        const SafetyFactor sf = safety_factor(hb, p);
        if (!(sf.value < best.sf) && best.end >= 0)
          continue;
        if (!nonlocal && !(sf.value < best.sf))
          continue;
        // Below failure (an arresting run) the crack follows the mode nearer to failure.
        const FailureMode mode = sf.mode != FailureMode::none ? sf.mode
                                 : sf.tensile <= sf.shear     ? FailureMode::tensile
                                                              : FailureMode::shear;
        Vec2 d =
            std::isfinite(sf.value) ? growth_direction(hb, p, mode, forward, nonlocal) : forward;
        const double turn = std::atan2(cross(forward, d), forward.dot(d));
        if (std::abs(turn) > options_.max_kink_angle)
          d = rotate(forward, std::copysign(options_.max_kink_angle, turn));
        best = {end, sf.value, d, mode};
      }
      if (best.end < 0)
        break;
      const Vec2 tip = best.end == 0 ? path.front() : path.back();
      const int next = model->cell_ahead(tip, best.direction);
      const auto cut = model->cut_cells();
      if (next < 0 || std::find(cut.begin(), cut.end(), static_cast<unsigned>(next)) != cut.end())
      {
        stopped[best.end] = true;
        continue;
      }
      const Vec2 grown = model->exit_point(next, tip, best.direction);
      const double da = (grown - tip).norm();
      if (da < kOnBoundaryTolerance * model->element_size())
      {
        stopped[best.end] = true;
        continue;
      }
      const double drive = std::isfinite(best.sf) ? 1.0 / best.sf : 0.0;
      const double release = (drive * drive - 1.0) * da; // > 0: beyond G_c; < 0: short of it
      if (release < 0.0 && (!nonlocal || excess + release < 0.0))
        break; // arrested: no tip has the energy to go on
      excess += release;
      result.n_arrest_steps += release < 0.0 ? 1 : 0;
      if (result.n_growth_steps == 0 && result.start == CrackStart::none)
        result.growth_mode = start_of(best.mode);
      if (best.end == 0)
        path.insert(path.begin(), grown);
      else
        path.push_back(grown);
      model->set_crack(path);
      ++detail.n_growth_steps;
      ++result.n_growth_steps;
      // Through the particle: it is broken, and the two pieces would have no unique static
      // solution (a singular matrix), so there is nothing more to solve.
      if (through(path))
        break;
      model->solve(input.loads);
      ++result.n_solves;
    }
  };

  if (path.empty())
  {
    if (!initiate(nullptr))
      return finish_without_crack();
    changed = true;
  }
  const std::size_t n_before = path.size();
  grow();
  changed = changed || path.size() != n_before;

  // A crack that stays inside the particle: does the particle fail somewhere else too?
  if (nonlocal && path.size() >= 2 && !through(path) && !all_cells_hold(model->elements()))
  {
    thread_local std::vector<Eigen::Vector3d> s;
    thread_local std::vector<unsigned char> can_fail;
    model->nonlocal_cell_stresses(radius, hb, s, can_fail);
    const auto& el = model->elements();
    for (std::size_t c = 0; c < el.size() && !result.fails_elsewhere; ++c)
    {
      if (!can_fail[c])
        continue;
      const PrincipalStress p = principal_compression(s[c][0], s[c][1], s[c][2]);
      result.fails_elsewhere =
          safety_factor(hb, p).value < 1.0 && distance_to_polyline(el[c].centroid, path) > radius;
    }
    // CrackDef::second_failure = split: the failure elsewhere is analysed on its own, as if
    // the stopped crack were closed; if its crack splits the particle, the particle breaks
    // along it, and otherwise it keeps the crack it had.
    if (result.fails_elsewhere && def_.second_failure == SecondFailure::split)
    {
      const std::vector<Vec2> kept = path;
      const CrackStart kept_start = result.start;
      const Vec2 kept_point = result.start_point;
      path.clear();
      excess = 0.0;
      model->set_crack(path);
      model->solve(input.loads);
      ++result.n_solves;
      if (initiate(&kept))
        grow();
      if (path.size() >= 2 && through(path))
        ++result.n_second_failure_splits;
      else
      {
        path = kept;
        result.start = kept_start;
        result.start_point = kept_point;
        model->set_crack(path);
        if (with_detail) // the detail reports the field of the crack that is kept
        {
          model->solve(input.loads);
          ++result.n_solves;
        }
      }
    }
  }

  if (with_detail)
  {
    detail.elements = model->elements();
    detail.enriched_nodes = model->enriched_nodes();
    detail.reactions = model->reactions();
  }
  result.n_enrichments_removed = model->n_enrichments_removed();
  if (!changed)
    return detail;
  if (through(path))
  {
    break_along(path);
    return detail;
  }
  result.history.path = path;
  result.outcome = CrackOutcome::stopped;
  return detail;
}

} // namespace rubble::fem
