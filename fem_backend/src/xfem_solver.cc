// XfemSolver: initiation, element-by-element propagation and splitting (paper §3.3), with
// a lock-free per-particle cache of XfemModel (see xfem_solver.h).
#include "rubble/fem/xfem_solver.h"

#include "rubble/error.h"
#include "rubble/geometry/split.h"

#include <algorithm>
#include <atomic>
#include <cmath>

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
  };
  struct Chunk
  {
    std::array<Slot, kChunkSize> slots;
  };
  std::array<std::atomic<Chunk*>, kMaxChunks> chunks{};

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
};

namespace
{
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
};
} // namespace

XfemSolver::XfemSolver(const CrackDef& def, const XfemOptions& options)
    : def_(def), options_(options), cache_(std::make_unique<Cache>())
{
  require(def.target_elements >= 4, "crack.target_elements must be at least 4",
          "the paper uses about 120 elements per particle", "XfemSolver");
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
  if (s.id == id)
    s.model.reset();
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

XfemModel* XfemSolver::model_for(const CrackAnalysisInput& input, std::unique_ptr<XfemModel>& local)
{
  // The particle's model: cached per id, rebuilt when its shape or material changed.
  Cache::Slot* slot = input.id.valid() ? cache_->slot(input.id.index) : nullptr;
  if (!slot)
  {
    local =
        std::make_unique<XfemModel>(*input.shape, *input.material, input.thickness, def_, options_);
    return local.get();
  }
  if (!slot->model || slot->id != input.id || slot->vertices != input.shape->vertices() ||
      !same_material(slot->material, *input.material) || slot->thickness != input.thickness)
  {
    slot->model.reset();
    slot->model =
        std::make_unique<XfemModel>(*input.shape, *input.material, input.thickness, def_, options_);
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
  std::unique_ptr<XfemModel> local;
  XfemModel* model = model_for(input, local);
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

  std::unique_ptr<XfemModel> local;
  XfemModel* model = model_for(input, local);

  const HoekBrown& hb = model->hoek_brown();
  std::vector<Vec2> path = input.history->path;
  model->set_crack(path);
  path = model->crack_path(); // ends extended to cell edges
  model->solve(input.loads);
  ++result.n_solves;
  bool changed = path != input.history->path;

  // Initiation: the element with the lowest safety factor below 1.
  if (path.empty())
  {
    const auto& el = model->elements();
    std::size_t worst = 0;
    for (std::size_t c = 1; c < el.size(); ++c)
      if (el[c].safety.value < el[worst].safety.value)
        worst = c;
    if (!(el[worst].safety.value < 1.0))
    {
      if (with_detail)
      {
        detail.elements = el;
        detail.reactions = model->reactions();
      }
      result.n_enrichments_removed = model->n_enrichments_removed();
      return detail;
    }
    const ElementResult& e = el[worst];
    result.start = e.safety.mode == FailureMode::tensile ? CrackStart::tensile : CrackStart::shear;
    const Vec2 d = crack_direction(hb, e.principal, e.safety.mode, Vec2(1.0, 0.0));
    const int c = static_cast<int>(worst);
    path = {model->exit_point(c, e.centroid, -d), model->exit_point(c, e.centroid, d)};
    model->set_crack(path);
    path = model->crack_path();
    changed = true;
    if (!(model->on_boundary(path.front()) && model->on_boundary(path.back())))
    {
      model->solve(input.loads);
      ++result.n_solves;
    }
  }

  // Propagation: one element per step at the weakest open tip.
  std::array<bool, 2> stopped{false, false};
  const int max_steps = options_.max_growth_steps > 0 ? options_.max_growth_steps
                                                      : static_cast<int>(model->n_cells());
  for (int step = 0; step < max_steps && path.size() >= 2; ++step)
  {
    TipCandidate best;
    best.sf = 1.0;
    for (int end = 0; end < 2; ++end)
    {
      const Vec2& tip = end == 0 ? path.front() : path.back();
      const Vec2& prev = end == 0 ? path[1] : path[path.size() - 2];
      if (stopped[end] || model->on_boundary(tip))
        continue;
      const Vec2 forward = (tip - prev).normalized();
      const Eigen::Vector3d s = model->average_stress_at_tip(tip);
      const PrincipalStress p = principal_compression(s[0], s[1], s[2]);
      const SafetyFactor sf = safety_factor(hb, p);
      if (!(sf.value < best.sf))
        continue;
      Vec2 d = crack_direction(hb, p, sf.mode, forward);
      const double turn = std::atan2(cross(forward, d), forward.dot(d));
      if (std::abs(turn) > options_.max_kink_angle)
        d = rotate(forward, std::copysign(options_.max_kink_angle, turn));
      best = {end, sf.value, d};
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
    if ((grown - tip).norm() < kOnBoundaryTolerance * model->element_size())
    {
      stopped[best.end] = true;
      continue;
    }
    if (best.end == 0)
      path.insert(path.begin(), grown);
    else
      path.push_back(grown);
    model->set_crack(path);
    ++detail.n_growth_steps;
    ++result.n_growth_steps;
    changed = true;
    // Through the particle: it is broken, and the two pieces would have no unique static
    // solution (a singular matrix), so there is nothing more to solve.
    if (model->on_boundary(path.front()) && model->on_boundary(path.back()))
      break;
    model->solve(input.loads);
    ++result.n_solves;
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
  result.history.path = path;
  result.outcome = CrackOutcome::stopped;
  if (path.size() >= 2 && model->on_boundary(path.front()) && model->on_boundary(path.back()))
  {
    SplitResult pieces = split(*input.shape, path.front(), path.back());
    if (pieces.status == SplitStatus::split)
    {
      result.outcome = CrackOutcome::broken;
      result.piece_a = std::move(pieces.left);
      result.piece_b = std::move(pieces.right);
    }
  }
  return detail;
}

} // namespace rubble::fem
