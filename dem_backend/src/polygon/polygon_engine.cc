#include "rubble/dem/polygon_engine.h"

#include "rubble/error.h"
#include "rubble/geometry/convex_hull.h"
#include "rubble/geometry/tolerances.h"
#include "rubble/state_io.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace rubble::dem
{
namespace
{
constexpr const char* kWhere = "dem (polygon engine)";

/// Steps between two searches of the rubber ring's boundary particles. Reason: in 25 steps
/// a particle moves about 25 dt v, far below its size, so the set changes little, and the
/// search (a convex hull of all vertices) costs a small fraction of a step. It equals the
/// stage runner's check interval: each refresh jolts the ring a little, and with 10 steps
/// the intervals held 2 or 3 refreshes in turn, which showed as a +-20 % alternation of the
/// measured sigma_2 on 120 grains (9 % with 25).
constexpr int kRingRefreshSteps = 25;

/// The Verlet skin as a fraction of the smallest free particle's circumradius (1). Candidate
/// pairs are found with the particles grown by the skin and kept until some particle has
/// moved (translation plus rotation times its circumradius) by half the skin since: no pair
/// can come into contact in between. Reason: 0.1 lets a grain of the biaxial test move for
/// 50-100 steps at the shear rates used before the list is rebuilt, while the extra pairs it
/// admits are rejected by a box test per step.
constexpr double kVerletSkinFraction = 0.1;

/// The largest time-step safety factor accepted. Reason: central differences need
/// omega_max dt < 2. A grain with Z contacts vibrates up to about sqrt(Z) times faster than
/// one spring of k_n on m_min (Z ~ 4 in a dense assembly), and rotation of elongated grains
/// faster still, so the limit on the safety factor is about 0.7; measured on the reduced
/// biaxial test, 0.8 no longer reaches a static state while 0.4 does (README, accuracy
/// against time).
constexpr double kMaxTimeStepSafety = 0.5;

/// Particles per thread below which a step's loops run on one thread. Reason: waking a
/// worker costs some microseconds; the work of 64 particles (their contacts and
/// integration) about as much as 32. The results do not depend on it (set_threads).
constexpr std::size_t kMinParticlesPerThread = 32;

/// Time steps per timed window of ThreadUse::automatic, and how much faster the other choice
/// must be to be taken. Reason: a window of 32 steps of a thousand grains takes about 10 ms,
/// long enough against the clock and the scheduler's time slices, and short enough that a
/// probe of the slower choice once a second costs about 1 % when the pool is 40x slower
/// (120 grains, busy cores); the margin keeps two choices within 10 % of each other from
/// switching back and forth on noise. Steps that rebuild the pair list are not timed (they
/// are serial, and one in a window would outweigh the difference).
constexpr int kPoolWindowCycles = 32;
constexpr double kPoolSwitchRatio = 0.9;

/// s, the steady clock as a number.
inline double clock_s()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A pair's remembered separating edge skips its overlap only if its gap exceeds this many
/// times intersect()'s on-line tolerance (kOnLineTolerance times the larger box diagonal).
/// Reason: intersect() gives no area for a gap wider than one tolerance; the margin of three
/// more absorbs the rounding of computing the gap another way, so that the contacts are the
/// same, to the bit, as without the shortcut.
constexpr double kSkipGapTolerances = 4.0;

/// No remembered separating edge (pair_edge_).
constexpr std::uint16_t kNoEdge = 0xffff;

/// Tells the core that this is a spin-wait loop (cheaper for the other hardware thread).
inline void cpu_relax()
{
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

/// [begin, end) of part t of T of n items: contiguous, in order, sizes differing by one.
inline std::pair<std::size_t, std::size_t> part(std::size_t n, int t, int T)
{
  return {n * static_cast<std::size_t>(t) / static_cast<std::size_t>(T),
          n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T)};
}

inline std::uint64_t pair_key(std::uint32_t i, std::uint32_t j)
{
  return (static_cast<std::uint64_t>(i) << 32) | j;
}
inline Vec2 perp(const Vec2& v)
{
  return Vec2(-v.y(), v.x());
}
inline double sign(double x)
{
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}
} // namespace

/// A persistent pool: run(f) calls f(t) for t = 0 .. size() - 1, t = 0 on the calling
/// thread, and returns when all are done. No allocation per run (the task is a function
/// pointer and a context), so that stepping stays allocation-free.
class PolygonEngine::WorkerPool
{
public:
  explicit WorkerPool(int n) : n_(n)
  {
    for (int t = 1; t < n; ++t)
      workers_.emplace_back([this, t] { loop(t); });
  }
  ~WorkerPool()
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      generation_.fetch_add(1);
    }
    wake_.notify_all();
    for (std::thread& w : workers_)
      w.join();
  }
  int size() const { return n_; }

  template <class F>
  void run(F& f)
  {
    if (n_ == 1)
    {
      f(0);
      return;
    }
    task_ = [](void* c, int t) { (*static_cast<F*>(c))(t); };
    context_ = &f;
    pending_.store(n_ - 1);
    {
      // Under the lock, so that a worker about to block sees the new generation or is
      // woken; it counts itself in sleeping_ before it takes the lock.
      std::lock_guard<std::mutex> lock(mutex_);
      generation_.fetch_add(1);
    }
    if (sleeping_.load() > 0)
      wake_.notify_all();
    f(0);
    if (!spin_until([this] { return pending_.load() == 0; }))
    {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return pending_.load() == 0; });
    }
  }

private:
  /// Waits for `ready` by spinning for up to kSpin, then gives up (false). Reason: a DEM step
  /// of a thousand grains takes a few hundred microseconds and has three parallel parts; a
  /// blocking wait costs tens of microseconds per part (measured: two threads were slower than
  /// one), a spin about one. After kSpin of nothing (the run is in a breakage round, or done)
  /// the waiter blocks and leaves the core.
  template <class Ready>
  static bool spin_until(Ready ready)
  {
    constexpr auto kSpin = std::chrono::microseconds(500);
    if (ready())
      return true;
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (int k = 1;; ++k)
    {
      if (ready())
        return true;
      if (k % 64 == 0)
      {
        if (std::chrono::steady_clock::now() > until)
          return ready();
        std::this_thread::yield(); // now and then, for a machine with fewer free cores
      }
      else
        cpu_relax();
    }
  }

  void loop(int t)
  {
    std::uint64_t seen = 0;
    for (;;)
    {
      if (!spin_until([&] { return generation_.load() != seen; }))
      {
        sleeping_.fetch_add(1);
        {
          std::unique_lock<std::mutex> lock(mutex_);
          wake_.wait(lock, [&] { return generation_.load() != seen; });
        }
        sleeping_.fetch_sub(1);
      }
      seen = generation_.load();
      if (stop_)
        return;
      task_(context_, t);
      if (pending_.fetch_sub(1) == 1)
      {
        // The caller may be blocked (not spinning): wake it under the lock, so that it
        // cannot miss the notification between its test and its wait.
        std::lock_guard<std::mutex> lock(mutex_);
        done_.notify_one();
      }
    }
  }

  int n_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<int> sleeping_{0};
  bool stop_ = false; // written under the lock before the last generation
  void (*task_)(void*, int) = nullptr;
  void* context_ = nullptr;
};

PolygonEngineDef PolygonEngineDef::from_scene(const SceneDef& scene)
{
  return PolygonEngineDef{scene.dem, scene.effects, scene.materials};
}

PolygonEngine::PolygonEngine(const PolygonEngineDef& def) : def_(def)
{
  const DemDef& d = def_.dem;
  if (!(d.time_step_safety > 0.0 && d.time_step_safety <= kMaxTimeStepSafety))
    throw Error("the time-step safety factor " + std::to_string(d.time_step_safety) +
                    " is beyond the stability limit of the explicit scheme (it must be in "
                    "(0, 0.5]: the step is safety x sqrt(m_min / k_n))",
                "use dem.time_step_safety = 0.2 (the default) or smaller", kWhere);
  require(d.normal_stiffness > 0.0, "the normal stiffness must be positive",
          "set dem.normal_stiffness_n_m, e.g. 2e7 (Table 2)", kWhere);
  require(d.tangential_stiffness >= 0.0, "the tangential stiffness must not be negative",
          "set dem.tangential_stiffness_n_m, e.g. 2e7 (Table 2)", kWhere);
  require(d.thickness > 0.0, "the thickness must be positive", "set dem.thickness_m", kWhere);
  require(!def_.materials.empty(), "no material is defined", "add a [[material]]", kWhere);
  require(d.ring_stiffness >= 0.0 && d.ring_stiffness <= d.normal_stiffness,
          "the ring's stiffness must be between 0 and the contacts' normal stiffness (the time "
          "step is set by the contacts)",
          "give dem.ring_stiffness_ratio at most dem.normal_stiffness_ratio", kWhere);
  if (def_.effects.friction)
    set_friction_coefficient(def_.effects.friction->coefficient);
}

PolygonEngine::PoolHolder::PoolHolder() = default;
PolygonEngine::PoolHolder::PoolHolder(const PoolHolder& other)
    : pool(other.pool ? std::make_unique<WorkerPool>(other.pool->size()) : nullptr)
{
}
PolygonEngine::PoolHolder::PoolHolder(PoolHolder&& other) noexcept = default;
PolygonEngine::PoolHolder& PolygonEngine::PoolHolder::operator=(const PoolHolder& other)
{
  if (this != &other)
    pool = other.pool ? std::make_unique<WorkerPool>(other.pool->size()) : nullptr;
  return *this;
}
PolygonEngine::PoolHolder&
PolygonEngine::PoolHolder::operator=(PoolHolder&& other) noexcept = default;
PolygonEngine::PoolHolder::~PoolHolder() = default;

void PolygonEngine::set_threads(int n)
{
  if (n <= 0)
    n = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (n == threads_ && (n == 1 || pool_))
    return;
  pool_.pool.reset();
  threads_ = n;
  scratch_current_ = false;
  set_thread_use(pool_choice_.use, pool_choice_.probe_period_s); // a fresh choice
  if (n > 1)
    pool_.pool = std::make_unique<WorkerPool>(n);
  scratch_.resize(static_cast<std::size_t>(n));
}

void PolygonEngine::set_thread_use(ThreadUse use, double probe_period_s)
{
  require(probe_period_s >= 0.0, "the threads' probe period must not be negative", "", kWhere);
  pool_choice_ = PoolChoice{};
  pool_choice_.use = use;
  pool_choice_.probe_period_s = probe_period_s;
}

bool PolygonEngine::on_pool() const
{
  return pool_ && pool_choice_.on_pool &&
         alive_.size() >= kMinParticlesPerThread * static_cast<std::size_t>(threads_);
}

void PolygonEngine::PoolChoice::after_cycle(double seconds, double now_s)
{
  if (phase == 0)
  {
    if (now_s < next_probe_s)
      return;
    phase = 1;
  }
  window_s += seconds;
  if (++cycles < kPoolWindowCycles)
    return;
  if (phase == 1)
  {
    current_s = window_s;
    on_pool = !on_pool; // the probe
    phase = 2;
  }
  else
  {
    if (!(window_s < kPoolSwitchRatio * current_s))
      on_pool = !on_pool; // back
    phase = 0;
    next_probe_s = now_s + probe_period_s;
  }
  cycles = 0;
  window_s = 0.0;
}

template <class Range>
void PolygonEngine::for_each_part(Range& range)
{
  const std::size_t n = alive_.size();
  if (!on_pool())
    return range(0, static_cast<std::uint32_t>(n), 0);
  auto task = [&](int t)
  {
    const auto [a, b] = part(n, t, threads_);
    range(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b), t);
  };
  pool_->run(task);
}

// ---------------------------------------------------------------------------------------
// Particles

ParticleId PolygonEngine::add_particle(const ParticleDef& def)
{
  return add_slot(def, false);
}

ParticleId PolygonEngine::add_slot(const ParticleDef& def, bool fragment)
{
  require(def.material >= 0 && def.material < static_cast<int>(def_.materials.size()),
          "particle material index " + std::to_string(def.material) + " is not defined", "",
          kWhere);
  std::uint32_t i;
  if (!free_slots_.empty())
  {
    // Reuse the lowest free slot (deterministic), with a new generation.
    const auto lowest = std::min_element(free_slots_.begin(), free_slots_.end());
    i = *lowest;
    *lowest = free_slots_.back();
    free_slots_.pop_back();
  }
  else
  {
    i = static_cast<std::uint32_t>(alive_.size());
    generation_.push_back(0);
    alive_.push_back(0);
    fixed_.push_back(0);
    smooth_.push_back(0);
    material_.push_back(0);
    position_.emplace_back(0.0, 0.0);
    velocity_.emplace_back(0.0, 0.0);
    force_.emplace_back(0.0, 0.0);
    angle_.push_back(0.0);
    angular_velocity_.push_back(0.0);
    torque_.push_back(0.0);
    mass_.push_back(0.0);
    inv_mass_.push_back(0.0);
    inertia_.push_back(0.0);
    inv_inertia_.push_back(0.0);
    area_.push_back(0.0);
    polar_.push_back(0.0);
    radius_.push_back(0.0);
    vertex_begin_.push_back(0);
    vertex_count_.push_back(0);
    box_.emplace_back();
    on_ring_.push_back(0);
    ring_anchor_.emplace_back(0.0, 0.0);
  }
  on_ring_[i] = 0;
  const MaterialDef& m = def_.materials[static_cast<std::size_t>(def.material)];
  const ConvexPolygon& s = def.shape;
  alive_[i] = 1;
  fixed_[i] = def.fixed ? 1 : 0;
  smooth_[i] = 0;
  material_[i] = def.material;
  position_[i] = s.centroid();
  velocity_[i] = def.velocity;
  force_[i].setZero();
  angle_[i] = 0.0;
  angular_velocity_[i] = def.angular_velocity;
  torque_[i] = 0.0;
  area_[i] = s.area();
  polar_[i] = s.polar_moment();
  radius_[i] = s.circumradius();
  mass_[i] = m.density * s.area() * def_.dem.thickness;
  inertia_[i] = m.density * s.polar_moment() * def_.dem.thickness;
  inv_mass_[i] = def.fixed ? 0.0 : 1.0 / mass_[i];
  inv_inertia_[i] = def.fixed ? 0.0 : 1.0 / inertia_[i];
  if (!def.fixed && !fragment && (intact_min_mass_ == 0.0 || mass_[i] < intact_min_mass_))
    intact_min_mass_ = mass_[i];
  // Vertices: appended to the pools; the range of a removed particle is garbage until the
  // pools are compacted (see remove_particle).
  vertex_begin_[i] = static_cast<std::uint32_t>(local_vertices_.size());
  vertex_count_[i] = static_cast<std::uint32_t>(s.n_vertices());
  for (const Vec2& v : s.vertices())
  {
    local_vertices_.push_back(v - s.centroid());
    world_vertices_.push_back(v);
  }
  box_[i] = s.bounding_box();
  ++n_alive_;
  pairs_stale_ = true;
  dt_stale_ = true;
  return ParticleId{i, generation_[i]};
}

std::uint32_t PolygonEngine::slot_of(ParticleId id) const
{
  require(alive(id),
          "particle " + std::to_string(id.index) + "." + std::to_string(id.generation) +
              " does not exist (removed or never added)",
          "use the ids returned by add_particle or apply_breakage", kWhere);
  return id.index;
}

void PolygonEngine::remove_particle(ParticleId id)
{
  const std::uint32_t i = slot_of(id);
  alive_[i] = 0;
  ++generation_[i];
  free_slots_.push_back(i);
  --n_alive_;
  pairs_stale_ = true;
  if (on_ring_[i])
    steps_since_ring_ = kRingRefreshSteps; // re-find the ring at the next step
  // Compact the vertex pools when more than half of them is garbage.
  std::size_t live = 0;
  for (std::uint32_t k = 0; k < alive_.size(); ++k)
    if (alive_[k])
      live += vertex_count_[k];
  if (2 * live < local_vertices_.size())
  {
    std::vector<Vec2> local, world;
    local.reserve(2 * live);
    world.reserve(2 * live);
    for (std::uint32_t k = 0; k < alive_.size(); ++k)
    {
      if (!alive_[k])
        continue;
      const std::uint32_t b = vertex_begin_[k];
      vertex_begin_[k] = static_cast<std::uint32_t>(local.size());
      for (std::uint32_t v = 0; v < vertex_count_[k]; ++v)
      {
        local.push_back(local_vertices_[b + v]);
        world.push_back(world_vertices_[b + v]);
      }
    }
    local_vertices_.swap(local);
    world_vertices_.swap(world);
  }
  dt_stale_ = true;
}

bool PolygonEngine::alive(ParticleId id) const
{
  return id.index < alive_.size() && alive_[id.index] && generation_[id.index] == id.generation;
}

void PolygonEngine::refresh_time_step() const
{
  if (!dt_stale_)
    return;
  const double tc = critical_time_step();
  dt_ = tc > 0.0 ? def_.dem.time_step_safety * tc : 0.0;
  dt_stale_ = false;
}

double PolygonEngine::critical_time_step() const
{
  double m_min = 0.0;
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
    if (alive_[i] && !fixed_[i] && (m_min == 0.0 || mass_[i] < m_min))
      m_min = mass_[i];
  return m_min > 0.0 ? std::sqrt(m_min / def_.dem.normal_stiffness) : 0.0;
}

double PolygonEngine::time_step() const
{
  refresh_time_step();
  return dt_;
}

double PolygonEngine::mass(ParticleId id) const
{
  return mass_[slot_of(id)];
}
double PolygonEngine::moment_of_inertia(ParticleId id) const
{
  return inertia_[slot_of(id)];
}

void PolygonEngine::set_velocity(ParticleId id, const Vec2& velocity, double angular_velocity)
{
  const std::uint32_t i = slot_of(id);
  velocity_[i] = velocity;
  angular_velocity_[i] = angular_velocity;
}

void PolygonEngine::set_friction_coefficient(double mu)
{
  require(def_.effects.friction.has_value(),
          "friction is changed, but the scene does not declare [effects.friction]",
          "declare [effects.friction] in the scene", kWhere);
  require(mu >= 0.0 && std::isfinite(mu), "the friction coefficient must be >= 0", "", kWhere);
  friction_ = mu;
}

ConvexPolygon PolygonEngine::shape(ParticleId id) const
{
  const std::uint32_t i = slot_of(id);
  const RigidTransform t{angle_[i], position_[i]};
  std::vector<Vec2> v(vertex_count_[i]);
  for (std::uint32_t k = 0; k < vertex_count_[i]; ++k)
    v[k] = t.apply(local_vertices_[vertex_begin_[i] + k]);
  return ConvexPolygon(std::move(v));
}

// ---------------------------------------------------------------------------------------
// One time step: geometry, broad phase, contact forces, integration.

void PolygonEngine::step(int n_cycles)
{
  require(n_cycles >= 0, "step: negative number of cycles", "", kWhere);
  if (n_cycles > 0)
  {
    stress_accumulator_.setZero();
    stress_steps_ = 0;
  }
  refresh_time_step();
  // ThreadUse::automatic: each step timed (one clock reading per step), the choice revised.
  const bool timed = pool_ && pool_choice_.use == ThreadUse::automatic &&
                     alive_.size() >= kMinParticlesPerThread * static_cast<std::size_t>(threads_);
  double before = timed ? clock_s() : 0.0;
  for (int k = 0; k < n_cycles; ++k)
  {
    const bool pooled = on_pool();
    update_world_geometry();
    if (boundary_ == BoundaryType::rubber_ring && ++steps_since_ring_ >= kRingRefreshSteps)
      update_ring();
    if (boundary_ == BoundaryType::servo_walls)
      drive_walls();
    const bool rebuild = pairs_stale_ || moved_beyond_skin();
    if (rebuild)
      find_candidate_pairs();
    compute_contact_forces();
    stress_accumulator_ += stress_sum();
    ++stress_steps_;
    integrate();
    ++cycles_;
    cycles_on_pool_ += pooled ? 1 : 0;
    if (timed)
    {
      const double now = clock_s();
      if (!rebuild)
        pool_choice_.after_cycle(now - before, now);
      before = now;
    }
  }
}

void PolygonEngine::update_world_geometry()
{
  auto range = [this](std::uint32_t first, std::uint32_t last, int)
  {
    for (std::uint32_t i = first; i < last; ++i)
    {
      if (!alive_[i])
        continue;
      const double c = std::cos(angle_[i]), s = std::sin(angle_[i]);
      const Vec2 x = position_[i];
      Box2 b{Vec2::Constant(1e300), Vec2::Constant(-1e300)};
      const std::uint32_t begin = vertex_begin_[i], end = begin + vertex_count_[i];
      for (std::uint32_t v = begin; v < end; ++v)
      {
        const Vec2& p = local_vertices_[v];
        const Vec2 w(c * p.x() - s * p.y() + x.x(), s * p.x() + c * p.y() + x.y());
        world_vertices_[v] = w;
        b.lower = b.lower.cwiseMin(w);
        b.upper = b.upper.cwiseMax(w);
      }
      box_[i] = b;
    }
  };
  for_each_part(range);
}

PolygonView PolygonEngine::world_view(std::uint32_t i) const
{
  return PolygonView{world_vertices_.data() + vertex_begin_[i], vertex_count_[i], box_[i],
                     position_[i]};
}

bool PolygonEngine::moved_beyond_skin() const
{
  // Measured by integrate() for each part, as it moved the particles.
  return std::any_of(part_moved_.begin(), part_moved_.end(), [](unsigned char m) { return m; });
}

void PolygonEngine::find_candidate_pairs()
{
  old_pairs_.swap(pairs_);
  old_pair_edge_.swap(pair_edge_);
  pairs_.clear();
  small_.clear();
  large_.clear();
  pairs_stale_ = false;
  scratch_current_ = false; // the threads' ranges of pairs_ change
  double r_min = 0.0;
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
    if (alive_[i] && !fixed_[i])
      r_min = r_min > 0.0 ? std::min(r_min, radius_[i]) : radius_[i];
  skin_ = kVerletSkinFraction * r_min;
  verlet_position_ = position_;
  verlet_angle_ = angle_;
  const double s = skin_;
  auto near = [s](const Box2& a, const Box2& b)
  {
    return a.lower.x() <= b.upper.x() + s && b.lower.x() <= a.upper.x() + s &&
           a.lower.y() <= b.upper.y() + s && b.lower.y() <= a.upper.y() + s;
  };
  // Cell size: the largest extent of a free particle. Larger particles (floors, walls) are
  // tested against every particle instead of going into the grid.
  double h = 0.0;
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
    if (alive_[i] && !fixed_[i])
      h = std::max(h, box_[i].extent().maxCoeff());
  if (h == 0.0)
    for (std::uint32_t i = 0; i < alive_.size(); ++i)
      if (alive_[i])
        h = std::max(h, box_[i].extent().maxCoeff());
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
    if (alive_[i])
      (box_[i].extent().maxCoeff() > h ? large_ : small_).push_back(i);

  if (!small_.empty())
  {
    Vec2 lo = Vec2::Constant(1e300), hi = Vec2::Constant(-1e300);
    for (std::uint32_t i : small_)
    {
      const Vec2 c = 0.5 * (box_[i].lower + box_[i].upper);
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    // A particle flung to infinity (an unstable time step, an absurd rate) would make the
    // grid below meaningless: stop with an error instead.
    if (!(lo.allFinite() && hi.allFinite() && std::isfinite(h)))
      throw Error("the DEM diverged: a particle's position is no longer a finite number "
                  "(after " +
                      std::to_string(cycles_) + " cycles)",
                  "lower dem.time_step_safety or the stage's strain rate", "PolygonEngine");
    // Keep the grid at most ~4 cells per particle, however spread out the particles are.
    long nx = static_cast<long>((hi.x() - lo.x()) / h) + 1;
    long ny = static_cast<long>((hi.y() - lo.y()) / h) + 1;
    const long max_cells = 4 * static_cast<long>(small_.size()) + 16;
    if (nx * ny > max_cells)
    {
      h *= std::sqrt(static_cast<double>(nx * ny) / static_cast<double>(max_cells));
      nx = static_cast<long>((hi.x() - lo.x()) / h) + 1;
      ny = static_cast<long>((hi.y() - lo.y()) / h) + 1;
    }
    const std::size_t n_cells = static_cast<std::size_t>(nx * ny);
    cell_start_.assign(n_cells + 1, 0);
    cell_of_.resize(small_.size());
    cell_items_.resize(small_.size());
    for (std::size_t k = 0; k < small_.size(); ++k)
    {
      const Box2& b = box_[small_[k]];
      const Vec2 c = 0.5 * (b.lower + b.upper);
      const long cx = std::min(nx - 1, static_cast<long>((c.x() - lo.x()) / h));
      const long cy = std::min(ny - 1, static_cast<long>((c.y() - lo.y()) / h));
      cell_of_[k] = static_cast<std::uint32_t>(cy * nx + cx);
      ++cell_start_[cell_of_[k] + 1];
    }
    for (std::size_t c = 0; c < n_cells; ++c)
      cell_start_[c + 1] += cell_start_[c];
    // Counting sort; cell_start_ is shifted back by one cell while filling.
    for (std::size_t k = 0; k < small_.size(); ++k)
      cell_items_[cell_start_[cell_of_[k]]++] = small_[k];
    for (std::size_t c = n_cells; c > 0; --c)
      cell_start_[c] = cell_start_[c - 1];
    cell_start_[0] = 0;

    for (std::size_t k = 0; k < small_.size(); ++k)
    {
      const std::uint32_t i = small_[k];
      const long cx = cell_of_[k] % nx, cy = cell_of_[k] / nx;
      for (long y = std::max(0L, cy - 1); y <= std::min(ny - 1, cy + 1); ++y)
        for (long x = std::max(0L, cx - 1); x <= std::min(nx - 1, cx + 1); ++x)
        {
          const std::size_t c = static_cast<std::size_t>(y * nx + x);
          for (std::uint32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q)
          {
            const std::uint32_t j = cell_items_[q];
            if (j <= i || (fixed_[i] && fixed_[j]) || !near(box_[i], box_[j]))
              continue;
            // Bounding circles: a cheaper test than the overlap that rejects most pairs
            // whose boxes touch diagonally.
            const double reach = radius_[i] + radius_[j] + s;
            if ((position_[i] - position_[j]).squaredNorm() > reach * reach)
              continue;
            pairs_.push_back(pair_key(i, j));
          }
        }
    }
  }
  for (std::uint32_t l : large_)
    for (std::uint32_t j = 0; j < alive_.size(); ++j)
    {
      if (!alive_[j] || j == l || (fixed_[l] && fixed_[j]))
        continue;
      const bool j_large = box_[j].extent().maxCoeff() > h;
      if (j_large && j < l)
        continue; // that pair is found from j
      if (near(box_[l], box_[j]))
        pairs_.push_back(pair_key(std::min(l, j), std::max(l, j)));
    }
  std::sort(pairs_.begin(), pairs_.end());

  // The pairs kept keep their separating edge (both lists are sorted). An edge remembered
  // for a slot that a fragment took since is only a first guess: any edge whose line
  // separates the two polygons proves them apart, whichever polygon it came from.
  pair_edge_.assign(pairs_.size(), kNoEdge);
  std::size_t o = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k)
  {
    while (o < old_pairs_.size() && old_pairs_[o] < pairs_[k])
      ++o;
    if (o < old_pairs_.size() && old_pairs_[o] == pairs_[k])
      pair_edge_[k] = old_pair_edge_[o];
  }
}

void PolygonEngine::contacts_of_range(std::size_t begin, std::size_t end, std::vector<Contact>& out,
                                      Overlap& overlap, const std::vector<Contact>& previous)
{
  const double kn = def_.dem.normal_stiffness, kt = def_.dem.tangential_stiffness;
  const bool viscous = def_.effects.viscous_damping.has_value();
  const double zeta = viscous ? def_.effects.viscous_damping->ratio : 0.0;
  const bool tangential = friction_ > 0.0 && kt > 0.0;

  // previous is sorted by key, as pairs_ is: the merge starts at the range's first pair.
  std::size_t p = 0;
  if (begin < end && begin > 0)
    p = static_cast<std::size_t>(std::lower_bound(previous.begin(), previous.end(), pairs_[begin],
                                                  [](const Contact& c, std::uint64_t key)
                                                  { return c.key < key; }) -
                                 previous.begin());
  for (std::size_t k = begin; k < end; ++k)
  {
    const std::uint64_t key = pairs_[k];
    const std::uint32_t i = static_cast<std::uint32_t>(key >> 32);
    const std::uint32_t j = static_cast<std::uint32_t>(key & 0xffffffffu);
    if (!box_[i].overlaps(box_[j]))
      continue;
    const PolygonView pi = world_view(i), pj = world_view(j);
    // Most candidate pairs are apart, and stay apart along the same edge for many steps: its
    // gap (one edge against the other's vertices) is far cheaper than clipping.
    const double skip_gap =
        kSkipGapTolerances * geometry::kOnLineTolerance *
        std::sqrt(std::max(pi.box.extent().squaredNorm(), pj.box.extent().squaredNorm()));
    std::uint16_t& edge = pair_edge_[k];
    if (edge < pi.n + pj.n && edge_gap(pi, pj, edge) > skip_gap)
      continue;
    intersect(pi, pj, overlap);
    if (!overlap.overlapping())
    {
      const EdgeGap widest = widest_edge_gap(pi, pj);
      edge = widest.gap > skip_gap ? static_cast<std::uint16_t>(widest.edge) : kNoEdge;
      continue;
    }
    edge = kNoEdge;
    Contact c;
    c.key = key;
    double depth;
    if (overlap.has_chord)
    {
      const Vec2 chord = overlap.chord_b - overlap.chord_a;
      const double length = chord.norm();
      c.normal = perp(chord) / length;
      c.length = length;
      depth = overlap.area / length;
    }
    else
    {
      const Vec2 d = position_[j] - position_[i];
      c.normal = d.norm() > 0.0 ? Vec2(d / d.norm()) : Vec2(0.0, 1.0);
      depth = std::sqrt(overlap.area);
    }
    if (c.normal.dot(position_[j] - position_[i]) < 0.0)
      c.normal = -c.normal;
    c.point = overlap.centroid;
    c.area = overlap.area;

    const Vec2 ri = c.point - position_[i], rj = c.point - position_[j];
    const Vec2 v_rel = (velocity_[j] + angular_velocity_[j] * perp(rj)) -
                       (velocity_[i] + angular_velocity_[i] * perp(ri));
    double fn = kn * depth;
    if (viscous)
    {
      const double mi = fixed_[i] ? 0.0 : mass_[i], mj = fixed_[j] ? 0.0 : mass_[j];
      const double m_eff = (mi > 0.0 && mj > 0.0) ? mi * mj / (mi + mj) : std::max(mi, mj);
      fn = std::max(0.0, fn - 2.0 * zeta * std::sqrt(m_eff * kn) * v_rel.dot(c.normal));
    }
    c.normal_force = fn;

    if (tangential && !smooth_[i] && !smooth_[j])
    {
      while (p < previous.size() && previous[p].key < key)
        ++p;
      Vec2 ft = Vec2::Zero();
      if (p < previous.size() && previous[p].key == key)
      {
        // Rotate the stored spring into the current tangent plane, keeping its magnitude.
        const Vec2 old = previous[p].tangential_force;
        ft = old - old.dot(c.normal) * c.normal;
        const double n_old = old.norm(), n_new = ft.norm();
        if (n_new > 0.0)
          ft *= n_old / n_new;
      }
      const Vec2 du = (v_rel - v_rel.dot(c.normal) * c.normal) * dt_;
      ft -= kt * du;
      const double limit = friction_ * fn;
      const double f = ft.norm();
      if (f > limit)
        ft *= limit / f;
      c.tangential_force = ft;
    }

    c.touching = true;
    out.push_back(c);
  }
}

void PolygonEngine::compute_contact_forces()
{
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
  {
    force_[i].setZero();
    torque_[i] = 0.0;
  }
  if (def_.effects.gravity)
    for (std::uint32_t i = 0; i < alive_.size(); ++i)
      if (alive_[i] && !fixed_[i])
        force_[i] = mass_[i] * def_.effects.gravity->acceleration;

  previous_.swap(contacts_);
  contacts_.clear();
  const std::size_t n = pairs_.size();
  if (!on_pool())
  {
    contacts_of_range(0, n, contacts_, overlap_, previous_);
    scratch_current_ = false;
  }
  else
  {
    // Each thread its contiguous range of the sorted pairs; the ranges joined in order give
    // the same list as one thread. While the ranges stay, each thread's own contacts of the
    // step before hold all the springs of its range.
    const bool own = scratch_current_;
    auto task = [&](int t)
    {
      const auto [a, b] = part(n, t, threads_);
      ThreadScratch& sc = scratch_[static_cast<std::size_t>(t)];
      sc.previous.swap(sc.contacts);
      sc.contacts.clear();
      contacts_of_range(a, b, sc.contacts, sc.overlap, own ? sc.previous : previous_);
    };
    pool_->run(task);
    scratch_current_ = true;
    for (const ThreadScratch& sc : scratch_)
      contacts_.insert(contacts_.end(), sc.contacts.begin(), sc.contacts.end());
  }

  // The forces, summed per particle in the order of the sorted pairs whatever the threads
  // (floating-point addition is not associative: this fixes the rounding).
  for (const Contact& c : contacts_)
  {
    const std::uint32_t i = static_cast<std::uint32_t>(c.key >> 32);
    const std::uint32_t j = static_cast<std::uint32_t>(c.key & 0xffffffffu);
    const Vec2 ri = c.point - position_[i], rj = c.point - position_[j];
    const Vec2 f = c.normal_force * c.normal + c.tangential_force; // on j
    force_[j] += f;
    force_[i] -= f;
    torque_[j] += cross(rj, f);
    torque_[i] -= cross(ri, f);
  }
}

void PolygonEngine::integrate()
{
  const double alpha = def_.effects.local_damping ? def_.effects.local_damping->coefficient : 0.0;
  const double dt = dt_;
  const bool compliant = def_.dem.ring_stiffness > 0.0;
  const bool field_frame = alpha > 0.0 && def_.effects.local_damping->frame == DampingFrame::field;
  const double field_spin = field_frame ? 0.5 * (gradient_(1, 0) - gradient_(0, 1)) : 0.0;
  // Whether a particle moved beyond half the skin since the pair list was made, per part,
  // for the next step (with a stale list the next step rebuilds it anyway).
  const bool watch = !pairs_stale_ && verlet_position_.size() == alive_.size();
  const double limit2 = 0.25 * skin_ * skin_;
  if (part_moved_.size() != static_cast<std::size_t>(threads_))
    part_moved_.assign(static_cast<std::size_t>(threads_), 0);
  auto range = [&](std::uint32_t first, std::uint32_t last, int part)
  {
    unsigned char moved = 0;
    for (std::uint32_t i = first; i < last; ++i)
    {
      if (!alive_[i])
        continue;
      if (!fixed_[i])
      {
        Vec2 f = force_[i];
        double t = torque_[i];
        // The rigid ring carries a boundary particle's whole load: its velocity is
        // prescribed. The compliant ring adds its spring and damper.
        if (on_ring_[i])
          f = compliant ? Vec2(f + ring_force(i)) : Vec2::Zero();
        if (alpha > 0.0)
        {
          // Cundall's local damping: oppose the motion with a fraction of the force that
          // drives it. Along the velocity (not per x/y component), so that results do not
          // depend on the orientation of the axes; and a fraction of the force's component
          // along the velocity, never of its whole magnitude, so that damping never reverses
          // the motion (which would make it jitter instead of coming to rest). In the field
          // frame the motion is the fluctuation about the boundary's homogeneous field.
          const Vec2 v = field_frame
                             ? Vec2(velocity_[i] - gradient_ * (position_[i] - field_centre_))
                             : velocity_[i];
          const double speed = v.norm();
          if (speed > 0.0)
          {
            const Vec2 dir = v / speed;
            f -= alpha * std::abs(f.dot(dir)) * dir;
          }
          t -= alpha * std::abs(t) * sign(angular_velocity_[i] - field_spin);
        }
        velocity_[i] += f * (inv_mass_[i] * dt);
        angular_velocity_[i] += t * inv_inertia_[i] * dt;
        // The ring prescribes a boundary particle's velocity, in both directions (the paper's
        // "velocities per direction"): the homogeneous field of the velocity gradient. Its
        // rotation stays free. Prescribing only the normal velocity (tangential motion free)
        // was measured to let the boundary grains arch as a stiff hoop: phi_max 10 degrees
        // for 1194 grains at 2 MPa where servo walls give 25; this form gives 26.
        if (on_ring_[i])
        {
          if (!compliant)
            velocity_[i] = gradient_ * (position_[i] - ring_centre_);
          else
            ring_anchor_[i] += gradient_ * (ring_anchor_[i] - ring_centre_) * dt;
        }
      }
      position_[i] += velocity_[i] * dt;
      angle_[i] += angular_velocity_[i] * dt;
      if (watch && !moved)
      {
        const double d = (position_[i] - verlet_position_[i]).norm() +
                         std::abs(angle_[i] - verlet_angle_[i]) * radius_[i];
        moved = d * d > limit2 ? 1 : 0;
      }
    }
    part_moved_[static_cast<std::size_t>(part)] = moved;
  };
  std::fill(part_moved_.begin(), part_moved_.end(), 0);
  for_each_part(range);
}

// ---------------------------------------------------------------------------------------
// Checkpoints

namespace
{
/// The layout of PolygonEngine's state; a change of what save_state() writes changes it.
constexpr std::string_view kStateTag = "polygon engine state 1";
} // namespace

/// The fields in one order for both directions: io(x) writes or reads x.
template <class Io, class Self>
void PolygonEngine::state_fields(Io&& io, Self& e)
{
  io(e.friction_);
  io(e.generation_);
  io(e.alive_);
  io(e.fixed_);
  io(e.smooth_);
  io(e.material_);
  io(e.position_);
  io(e.velocity_);
  io(e.force_);
  io(e.angle_);
  io(e.angular_velocity_);
  io(e.torque_);
  io(e.mass_);
  io(e.inv_mass_);
  io(e.inertia_);
  io(e.inv_inertia_);
  io(e.intact_min_mass_);
  io(e.area_);
  io(e.polar_);
  io(e.radius_);
  io(e.vertex_begin_);
  io(e.vertex_count_);
  io(e.local_vertices_);
  io(e.world_vertices_);
  io(e.box_);
  io(e.free_slots_);
  io(e.n_alive_);
  io(e.cycles_);
  io(e.pairs_);
  io(e.pair_edge_);
  io(e.verlet_position_);
  io(e.verlet_angle_);
  io(e.skin_);
  io(e.pairs_stale_);
  io(e.part_moved_);
  io(e.boundary_);
  io(e.gradient_);
  io(e.on_ring_);
  io(e.ring_anchor_);
  io(e.ring_members_);
  io(e.ring_polygon_);
  io(e.ring_owner_);
  io(e.ring_centre_);
  io(e.field_centre_);
  io(e.steps_since_ring_);
  for (auto& w : e.walls_)
    io(w);
  io(e.stress_accumulator_);
  io(e.stress_steps_);
}

template <class Io, class C>
void PolygonEngine::contact_fields(Io&& io, C& c)
{
  io(c.key);
  io(c.tangential_force);
  io(c.normal);
  io(c.point);
  io(c.normal_force);
  io(c.area);
  io(c.length);
  io(c.touching);
}

void PolygonEngine::save_state(StateWriter& out) const
{
  out.tag(kStateTag);
  state_fields([&](const auto& x) { out.put(x); }, *this);
  out.put(static_cast<std::uint64_t>(contacts_.size()));
  for (const Contact& c : contacts_)
    contact_fields([&](const auto& x) { out.put(x); }, c);
}

void PolygonEngine::restore_state(StateReader& in)
{
  require(n_alive_ == 0 && alive_.empty(),
          "a checkpoint is restored into an engine that already has particles",
          "restore into an engine made from the scene, before adding particles", kWhere);
  in.expect(kStateTag);
  state_fields([&](auto& x) { in.get(x); }, *this);
  std::uint64_t n = 0;
  in.get(n);
  contacts_.assign(static_cast<std::size_t>(n), Contact{});
  for (Contact& c : contacts_)
    contact_fields([&](auto& x) { in.get(x); }, c);
  previous_.clear();
  // The per-slot scratch that update_ring() and stress_sum() index.
  was_on_ring_.assign(alive_.size(), 0);
  scratch_current_ = false; // the threads start from the joined contacts
  dt_stale_ = true;         // recomputed from the masses, as it was
}

// ---------------------------------------------------------------------------------------
// Reports

void PolygonEngine::contact_loads(std::vector<ContactLoad>& out) const
{
  const std::size_t first = out.size();
  for (const Contact& c : contacts_)
  {
    const std::uint32_t i = static_cast<std::uint32_t>(c.key >> 32);
    const std::uint32_t j = static_cast<std::uint32_t>(c.key & 0xffffffffu);
    const ParticleId a{i, generation_[i]}, b{j, generation_[j]};
    const Vec2 f = c.normal_force * c.normal + c.tangential_force;
    out.push_back({a, b, c.point, -f, c.length});
    out.push_back({b, a, c.point, f, c.length});
  }
  std::stable_sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                   [](const ContactLoad& x, const ContactLoad& y)
                   { return x.particle < y.particle; });
}

void PolygonEngine::particle_states(std::vector<ParticleState>& out) const
{
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
    if (alive_[i])
    {
      ParticleState s;
      s.id = ParticleId{i, generation_[i]};
      s.position = position_[i];
      s.angle = angle_[i];
      s.velocity = velocity_[i];
      s.angular_velocity = angular_velocity_[i];
      s.material = material_[i];
      s.on_boundary = on_ring_[i] != 0;
      s.fixed = fixed_[i] != 0;
      out.push_back(s);
    }
}

void PolygonEngine::apply_breakage(const std::vector<BreakageEvent>& events,
                                   std::vector<ParticleId>& children)
{
  // Reason: the children come from rubble::split, whose areas add up to 1e-12; 1e-9 leaves
  // room for a caller that transformed them to world coordinates.
  constexpr double kAreaMismatch = 1e-9;
  for (const BreakageEvent& e : events)
  {
    const std::uint32_t p = slot_of(e.parent);
    const double parent_area = area_[p];
    require(std::abs(e.child_a.area() + e.child_b.area() - parent_area) <=
                kAreaMismatch * parent_area,
            "a breakage event's children do not add up to the parent's area",
            "make the children with rubble::split of the parent's current shape", kWhere);
    const Vec2 x = position_[p], v = velocity_[p];
    const double w = angular_velocity_[p];
    const int material = material_[p];
    const bool fixed = fixed_[p] != 0;
    remove_particle(e.parent);
    for (const ConvexPolygon* child : {&e.child_a, &e.child_b})
    {
      // The parent's rigid-body velocity field at the child's centroid.
      const Vec2 r = child->centroid() - x;
      const ParticleId id =
          add_slot(ParticleDef{*child, material, v + w * perp(r), w, fixed}, true);
      children.push_back(id);
      scale_fragment_mass(id.index);
    }
  }
}

void PolygonEngine::scale_fragment_mass(std::uint32_t i)
{
  const double floor = def_.dem.fragment_mass_floor * intact_min_mass_;
  if (fixed_[i] || !(mass_[i] < floor))
    return;
  // Density scaling: mass and moment of inertia by the same factor, so the fragment keeps its
  // radius of gyration and its rotational time scale relative to its translational one.
  const double factor = floor / mass_[i];
  mass_[i] = floor;
  inertia_[i] *= factor;
  inv_mass_[i] = 1.0 / mass_[i];
  inv_inertia_[i] = 1.0 / inertia_[i];
  dt_stale_ = true;
}

Mat2 PolygonEngine::stress_sum() const
{
  Mat2 sum = Mat2::Zero();
  if (boundary_ == BoundaryType::rubber_ring)
  {
    if (def_.dem.ring_stiffness > 0.0)
    {
      // The compliant ring: its spring and damper forces are what acts on the sample from
      // outside (the contacts between boundary particles are inside it).
      for (std::uint32_t i : ring_members_)
        if (alive_[i] && on_ring_[i]) // a removed or re-used slot until the next refresh
          sum += (position_[i] - ring_centre_) * ring_force(i).transpose();
      return sum;
    }
    // The stress the rigid ring applies: sum over boundary particles p of (x_p - c) (x) R_p, with
    // R_p = -f_p the ring's reaction (it balances the contact force f_p on p, which the ring
    // takes away in integrate()). In equilibrium this equals the Love-Weber sum over the
    // contacts of the free particles; it is used because it is what the ring does, also while
    // the sample moves. f_p counts only contacts with particles off the ring: two boundary
    // particles both move as the ring prescribes, so their overlap grows with the imposed
    // strain whatever their force, and that force acts on nothing (the ring takes it away
    // from both). Counted, it is a hoop force proportional to k_n (measured at 0.5 MPa,
    // kappa = 300, 350 grains: 273 kN on the ring's contacts against 7 kN inside).
    for (const Contact& c : contacts_)
    {
      const std::uint32_t i = static_cast<std::uint32_t>(c.key >> 32);
      const std::uint32_t j = static_cast<std::uint32_t>(c.key & 0xffffffffu);
      if (on_ring_[i] == on_ring_[j])
        continue; // inside the sample, or along the ring
      const Vec2 f = c.normal_force * c.normal + c.tangential_force; // on j
      if (on_ring_[j] && !fixed_[j])
        sum -= (position_[j] - ring_centre_) * f.transpose();
      if (on_ring_[i] && !fixed_[i])
        sum += (position_[i] - ring_centre_) * f.transpose();
    }
    return sum;
  }
  // Love-Weber: sum over free particles p and their contacts c of (x_c - x_p) (x) f_c.
  for (const Contact& c : contacts_)
  {
    const std::uint32_t i = static_cast<std::uint32_t>(c.key >> 32);
    const std::uint32_t j = static_cast<std::uint32_t>(c.key & 0xffffffffu);
    const Vec2 f = c.normal_force * c.normal + c.tangential_force; // on j
    if (!fixed_[j])
      sum += (c.point - position_[j]) * f.transpose();
    if (!fixed_[i])
      sum -= (c.point - position_[i]) * f.transpose();
  }
  return sum;
}

AssemblyStress PolygonEngine::assembly_stress() const
{
  // sigma = -(1/A) sym(sum), compression positive, averaged over the steps of the last
  // step() call (a snapshot of a few hundred grains fluctuates by several %); A = the
  // boundary's area, or the particles' convex envelope.
  const Mat2 sum = stress_steps_ > 0 ? Mat2(stress_accumulator_ / stress_steps_) : stress_sum();
  const double area = enclosed_area();
  AssemblyStress s;
  if (area <= 0.0)
    return s;
  s.tensor = -0.5 * (sum + sum.transpose()) / (area * def_.dem.thickness);
  const double m = 0.5 * s.tensor.trace();
  const double r = std::sqrt(0.25 * std::pow(s.tensor(0, 0) - s.tensor(1, 1), 2) +
                             s.tensor(0, 1) * s.tensor(0, 1));
  s.sigma_1 = m + r;
  s.sigma_2 = m - r;
  return s;
}

DemDiagnostics PolygonEngine::diagnostics() const
{
  DemDiagnostics d;
  const bool compliant = def_.dem.ring_stiffness > 0.0;
  d.cycles = cycles_;
  d.n_contacts = contacts_.size();
  std::size_t n_free = 0;
  double resultant = 0.0;
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
    if (alive_[i] && !fixed_[i])
    {
      ++n_free;
      d.kinetic_energy += 0.5 * mass_[i] * velocity_[i].squaredNorm() +
                          0.5 * inertia_[i] * angular_velocity_[i] * angular_velocity_[i];
      // The ring carries a boundary particle's load: only the free particles' forces can be
      // unbalanced.
      Vec2 f = force_[i];
      if (on_ring_[i])
        f = compliant ? Vec2(f + ring_force(i)) : Vec2::Zero();
      resultant += f.norm();
    }
  // The mean contact force and overlap leave out contacts between two ring particles: their
  // overlap is imposed by the ring's motion and their force acts on nothing (stress_sum).
  double contact = 0.0, depth = 0.0;
  std::size_t n_acting = 0;
  for (const Contact& c : contacts_)
  {
    if (!compliant && on_ring_[c.key >> 32] && on_ring_[c.key & 0xffffffffu])
      continue;
    ++n_acting;
    contact += c.normal_force;
    depth += c.length > 0.0 ? c.area / c.length : std::sqrt(c.area); // as in the contact law
  }
  if (n_acting > 0)
    d.mean_overlap = depth / static_cast<double>(n_acting);
  if (n_free > 0)
    d.coordination_number = 2.0 * static_cast<double>(contacts_.size()) / n_free;
  if (contact > 0.0 && n_free > 0)
    d.unbalanced_force_ratio = (resultant / n_free) / (contact / n_acting);
  return d;
}

// ---------------------------------------------------------------------------------------
// Boundaries

double PolygonEngine::enclosed_area() const
{
  if (boundary_ == BoundaryType::rubber_ring && def_.dem.ring_stiffness > 0.0)
  {
    std::vector<Vec2> polygon;
    ring_polygon_now(polygon);
    if (polygon.size() < 3)
      return 0.0;
    double a2 = 0.0;
    for (std::size_t k = 0; k < polygon.size(); ++k)
      a2 += cross(polygon[k] - polygon[0], polygon[(k + 1) % polygon.size()] - polygon[0]);
    return 0.5 * a2;
  }
  if (boundary_ == BoundaryType::rubber_ring)
  {
    // The ring polygon's area, computed as boundary_state() does, without the solid-area
    // intersections that boundary_state() also makes.
    const std::size_t n = ring_owner_.size();
    if (n < 3 || std::any_of(ring_owner_.begin(), ring_owner_.end(),
                             [this](std::uint32_t i) { return !alive_[i]; }))
      return boundary_state().area;
    const Vec2 o = position_[ring_owner_.front()];
    double a2 = 0.0;
    for (std::size_t k = 0; k < n; ++k)
      a2 += cross(position_[ring_owner_[k]] - o, position_[ring_owner_[(k + 1) % n]] - o);
    return 0.5 * a2;
  }
  if (boundary_ != BoundaryType::none)
    return boundary_state().area;
  std::vector<Vec2> points;
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
    if (alive_[i] && !fixed_[i])
      for (std::uint32_t v = 0; v < vertex_count_[i]; ++v)
        points.push_back(world_vertices_[vertex_begin_[i] + v]);
  std::vector<std::size_t> hull, order;
  convex_hull(points, hull, order);
  return hull_area(points, hull);
}

void PolygonEngine::set_boundary(BoundaryType type)
{
  require(boundary_ == BoundaryType::none, "the boundary is already set",
          "set the boundary once, before the first stage", kWhere);
  require(n_alive_ > 0, "a boundary needs particles to enclose", "add the particles first", kWhere);
  update_world_geometry();
  boundary_ = type;
  if (type == BoundaryType::rubber_ring)
    update_ring();
  else if (type == BoundaryType::servo_walls)
  {
    Box2 b{Vec2::Constant(1e300), Vec2::Constant(-1e300)};
    for (std::uint32_t i = 0; i < alive_.size(); ++i)
      if (alive_[i] && !fixed_[i])
      {
        b.lower = b.lower.cwiseMin(box_[i].lower);
        b.upper = b.upper.cwiseMax(box_[i].upper);
      }
    const double t = b.extent().maxCoeff();
    const double x0 = b.lower.x(), x1 = b.upper.x(), y0 = b.lower.y(), y1 = b.upper.y();
    auto wall = [&](double a, double c, double d, double e)
    {
      return add_particle(
                 {ConvexPolygon({{a, c}, {d, c}, {d, e}, {a, e}}), 0, {0.0, 0.0}, 0.0, true})
          .index;
    };
    walls_[0] = wall(x0 - t, y0 - t, x0, y1 + t); // left
    walls_[1] = wall(x1, y0 - t, x1 + t, y1 + t); // right
    walls_[2] = wall(x0 - t, y0 - t, x1 + t, y0); // bottom
    walls_[3] = wall(x0 - t, y1, x1 + t, y1 + t); // top
    for (std::uint32_t w : walls_)
      smooth_[w] = 1;
    update_world_geometry();
  }
}

void PolygonEngine::set_boundary_velocity_gradient(const Mat2& velocity_gradient)
{
  require(velocity_gradient.allFinite(), "the boundary velocity gradient is not finite", "",
          kWhere);
  gradient_ = velocity_gradient;
}

Vec2 PolygonEngine::ring_force(std::uint32_t i) const
{
  const double k = def_.dem.ring_stiffness;
  const Vec2 field = gradient_ * (position_[i] - ring_centre_);
  return k * (ring_anchor_[i] - position_[i]) -
         2.0 * std::sqrt(mass_[i] * k) * (velocity_[i] - field);
}

void PolygonEngine::update_ring()
{
  steps_since_ring_ = 0;
  const bool compliant = def_.dem.ring_stiffness > 0.0;
  if (compliant) // who joins the ring at this refresh
    was_on_ring_.assign(on_ring_.begin(), on_ring_.end());
  hull_points_.clear();
  hull_owner_.clear();
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
  {
    on_ring_[i] = 0;
    if (!alive_[i] || fixed_[i])
      continue;
    for (std::uint32_t v = 0; v < vertex_count_[i]; ++v)
    {
      hull_points_.push_back(world_vertices_[vertex_begin_[i] + v]);
      hull_owner_.push_back(i);
    }
  }
  convex_hull(hull_points_, hull_, hull_order_);
  for (std::size_t h : hull_)
    on_ring_[hull_owner_[h]] = 1;

  // The boundary: the convex polygon through the boundary particles' centres.
  hull_points_.clear();
  hull_owner_.clear();
  for (std::uint32_t i = 0; i < alive_.size(); ++i)
    if (alive_[i] && on_ring_[i])
    {
      hull_points_.push_back(position_[i]);
      hull_owner_.push_back(i);
    }
  convex_hull(hull_points_, hull_, hull_order_);
  ring_polygon_.clear();
  ring_owner_.clear();
  for (std::size_t h : hull_)
  {
    ring_polygon_.push_back(hull_points_[h]);
    ring_owner_.push_back(hull_owner_[h]);
  }
  // Centroid of the ring polygon (the mean of the centres if it has no area).
  double a2 = 0.0;
  Vec2 m = Vec2::Zero(), mean = Vec2::Zero();
  for (const Vec2& p : hull_points_)
    mean += p;
  if (!hull_points_.empty())
    mean /= static_cast<double>(hull_points_.size());
  const std::size_t n = ring_polygon_.size();
  for (std::size_t k = 0; k < n; ++k)
  {
    const Vec2 p = ring_polygon_[k] - mean, q = ring_polygon_[(k + 1) % n] - mean;
    const double c = cross(p, q);
    a2 += c;
    m += c * (p + q);
  }
  ring_centre_ = a2 > 0.0 ? Vec2(mean + m / (3.0 * a2)) : mean;
  field_centre_ = ring_centre_;

  // The compliant ring: a particle that joins it starts with the spring force that balances
  // its contact forces of the last step, so that joining is smooth.
  if (compliant)
  {
    ring_members_.clear();
    for (std::uint32_t i = 0; i < alive_.size(); ++i)
      if (alive_[i] && on_ring_[i])
      {
        ring_members_.push_back(i);
        if (!was_on_ring_[i])
          ring_anchor_[i] = position_[i] - force_[i] / def_.dem.ring_stiffness;
      }
  }
}

void PolygonEngine::drive_walls()
{
  const double left = box_[walls_[0]].upper.x(), right = box_[walls_[1]].lower.x();
  const double bottom = box_[walls_[2]].upper.y(), top = box_[walls_[3]].lower.y();
  const Vec2 c(0.5 * (left + right), 0.5 * (bottom + top));
  field_centre_ = c;
  // Each wall moves along its normal only.
  velocity_[walls_[0]] = Vec2((gradient_ * Vec2(left - c.x(), 0.0)).x(), 0.0);
  velocity_[walls_[1]] = Vec2((gradient_ * Vec2(right - c.x(), 0.0)).x(), 0.0);
  velocity_[walls_[2]] = Vec2(0.0, (gradient_ * Vec2(0.0, bottom - c.y())).y());
  velocity_[walls_[3]] = Vec2(0.0, (gradient_ * Vec2(0.0, top - c.y())).y());
}

void PolygonEngine::ring_polygon_now(std::vector<Vec2>& polygon) const
{
  polygon.clear();
  for (std::uint32_t i : ring_owner_)
    if (alive_[i])
      polygon.push_back(position_[i]);
  if (def_.dem.ring_stiffness <= 0.0 || polygon.size() < 3)
    return; // the rigid ring moves affinely between refreshes: the polygon stays convex
  // A compliant ring's grains move by their forces between refreshes, and the polygon through
  // them may turn the wrong way at one: the boundary is their convex envelope.
  std::vector<std::size_t> hull, order;
  convex_hull(polygon, hull, order);
  std::vector<Vec2> points;
  points.swap(polygon);
  for (std::size_t h : hull)
    polygon.push_back(points[h]);
}

BoundaryState PolygonEngine::boundary_state() const
{
  BoundaryState b;
  b.type = boundary_;
  if (boundary_ == BoundaryType::none)
    return b;
  double solid = 0.0;
  if (boundary_ == BoundaryType::servo_walls)
  {
    const double left = box_[walls_[0]].upper.x(), right = box_[walls_[1]].lower.x();
    const double bottom = box_[walls_[2]].upper.y(), top = box_[walls_[3]].lower.y();
    b.polygon = {{left, bottom}, {right, bottom}, {right, top}, {left, top}};
    b.n_boundary_particles = 4;
    for (std::uint32_t i = 0; i < alive_.size(); ++i)
      if (alive_[i] && !fixed_[i])
        solid += area_[i];
  }
  else
  {
    // The polygon through the ring grains' current centres (the grains are those of the
    // last refresh; between refreshes they move with the velocity gradient).
    ring_polygon_now(b.polygon);
    if (b.polygon.size() < 3)
      return b;
    // Inner particles count whole; boundary particles by their part inside the polygon.
    const ConvexPolygon ring(b.polygon);
    Overlap o;
    for (std::uint32_t i = 0; i < alive_.size(); ++i)
    {
      if (!alive_[i] || fixed_[i])
        continue;
      if (!on_ring_[i])
        solid += area_[i];
      else
      {
        ++b.n_boundary_particles;
        intersect(world_view(i), view(ring), o);
        solid += o.area;
      }
    }
  }
  // Overlapping particles share area: the solid is their union, to first order the sum of
  // their areas less the pairwise overlaps (triple overlaps are of higher order).
  for (const Contact& c : contacts_)
  {
    const std::uint32_t i = static_cast<std::uint32_t>(c.key >> 32);
    const std::uint32_t j = static_cast<std::uint32_t>(c.key & 0xffffffffu);
    if (!fixed_[i] && !fixed_[j])
      solid -= c.area;
  }
  b.measure_polygon();
  b.solid_area = solid;
  return b;
}

} // namespace rubble::dem
