#pragma once
/// @file
/// rubble's own DEM engine for rigid convex polygons (scene name "polygon").
///
/// Contact law (per contact between polygons i and j, SI units):
/// - overlap A (m^2) and contact chord of length L (m) from rubble::intersect;
/// - normal n perpendicular to the chord, pointing from i to j; equivalent depth
///   delta = A / L (m), so that for two flat faces pressed together delta is the
///   interpenetration, and normal force F_n = k_n delta (N), k_n in N/m (Table 2: 2e7).
///   Without a chord (one polygon inside the other), n is the centroid-to-centroid
///   direction and delta = sqrt(A);
/// - the force acts at the centroid of the overlap;
/// - [effects.friction]: an incremental tangential spring, dF_t = -k_t du_t with du_t the
///   relative tangential displacement at the contact point in a step, kept per contact
///   across steps, rotated with the contact's tangent, and capped at mu F_n (Coulomb);
/// - [effects.viscous_damping]: a normal dashpot c = 2 zeta sqrt(m_eff k_n), never making the
///   normal force attractive.
/// Masses: m = density * area * thickness; moments of inertia: density * thickness * J_polar;
/// a fragment lighter than dem.fragment_mass_floor x the lightest intact grain is given that
/// mass (density scaling, see DemDef::fragment_mass_floor).
/// Integration: central differences (leapfrog) for translation and rotation, with
/// dt = time_step_safety * sqrt(m_min / k_n). [effects.local_damping]: Cundall's local
/// non-viscous damping along the velocity, F <- F - alpha |F . v^| v^ (v^ = v / |v|) and
/// T <- T - alpha |T| sign(omega). The per-component form would depend on the orientation of
/// the axes (a rotated scene would not give rotated results), and a damping force of
/// alpha |F| along v could exceed F's component along v and reverse the motion each step,
/// so that particles jitter instead of coming to rest. With local_damping.frame = "field"
/// the velocity and spin damped are those relative to the boundary's homogeneous field
/// (v - L (x - c), omega - (L21 - L12) / 2; c the ring's or the walls' centre), so that a
/// sample that deforms with its boundary is not dragged by the damping as a whole.
/// [effects.gravity]: m g.
/// Broad phase: a Verlet list. A uniform grid built by counting sort (O(N), no allocation once
/// grown) finds the pairs within a skin (kVerletSkinFraction of the smallest circumradius);
/// the list is kept until some particle has moved by half the skin, and each step tests only
/// its pairs' boxes. Particles larger than a cell (floors, walls) are tested against all.
/// Persistent contacts are a list sorted by pair, merged each step with the new pairs.
///
/// Boundaries (set_boundary):
/// - rubber ring (the paper's): every kRingRefreshSteps the boundary particles are found as
///   the owners of the vertices of the convex envelope of all particles; the boundary is the
///   convex polygon through their centres. Each boundary particle's velocity is prescribed,
///   in both directions, by the velocity gradient (the homogeneous field v = L (x - c));
///   its rotation is free. With dem.ring_stiffness > 0 (a compliant ring) a boundary particle
///   moves by its forces instead, plus a spring of that stiffness towards an anchor that moves
///   with the field and a critical damper on its velocity relative to the field; a particle
///   joins the ring with its anchor where the spring balances its contact forces, and one that
///   leaves loses its spring. Neighbours on the ring then overlap only as their forces allow;
/// - servo walls: four fixed, frictionless rectangles against the assembly's bounding box
///   (smooth platens, as in a laboratory biaxial test); each moves along its normal with the
///   velocity gradient.

#include "rubble/dem_engine.h"
#include "rubble/geometry/overlap.h"
#include "rubble/scene_def.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace rubble::dem
{

/// What the polygon engine is built from.
struct PolygonEngineDef
{
  DemDef dem;
  EffectsDef effects;
  std::vector<MaterialDef> materials{MaterialDef{}};

  static PolygonEngineDef from_scene(const SceneDef& scene);
};

class PolygonEngine final : public DemEngine
{
public:
  /// Throws rubble::Error for invalid parameters (e.g. a time-step safety factor outside
  /// (0, 1], beyond which central differences are unstable).
  explicit PolygonEngine(const PolygonEngineDef& def);

  std::string_view name() const override { return "polygon"; }
  ParticleId add_particle(const ParticleDef& def) override;
  void remove_particle(ParticleId id) override;
  bool alive(ParticleId id) const override;
  std::size_t n_particles() const override { return n_alive_; }
  void step(int n_cycles) override;
  double time_step() const override;
  void contact_loads(std::vector<ContactLoad>& out) const override;
  void particle_states(std::vector<ParticleState>& out) const override;
  ConvexPolygon shape(ParticleId id) const override;
  void apply_breakage(const std::vector<BreakageEvent>& events,
                      std::vector<ParticleId>& children) override;
  AssemblyStress assembly_stress() const override;
  DemDiagnostics diagnostics() const override;
  void set_velocity(ParticleId id, const Vec2& velocity, double angular_velocity) override;
  void set_friction_coefficient(double mu) override;
  void set_boundary(BoundaryType type) override;
  void set_boundary_velocity_gradient(const Mat2& velocity_gradient) override;
  BoundaryState boundary_state() const override;
  /// Contact detection, contact forces and integration on `n` threads (<= 0: every core).
  /// Bit-identical results for any `n`: each thread handles a fixed range of pairs or
  /// particles and the forces are summed per particle in the order of the sorted pairs.
  void set_threads(int n) override;
  int threads() const { return threads_; }
  /// How a step uses the threads of set_threads (the results are the same either way).
  enum class ThreadUse
  {
    /// The default: the engine times its steps and every `probe_period_s` of wall time runs a
    /// window of steps on the other choice (the pool, or one thread), keeping the faster.
    /// Reason: when other jobs keep the cores busy, a pool's hand-overs wait for a descheduled
    /// peer, and two threads were measured slower than one (1.5x at 1194 grains, 40x at 120).
    automatic,
    always, ///< the pool for every step of enough particles (for benchmarks of the pool)
  };
  /// probe_period_s: s of wall time between two comparisons (0: at every window, for tests).
  void set_thread_use(ThreadUse use, double probe_period_s = 1.0);
  /// Time steps taken on the pool (the others, on one thread), since construction.
  std::int64_t cycles_on_pool() const { return cycles_on_pool_; }
  /// Everything a step reads that an earlier step wrote: the particles, the pair list with
  /// its separating edges and Verlet positions, the contacts with their tangential springs,
  /// the boundary. Not the threads (the results do not depend on them).
  void save_state(StateWriter& out) const override;
  void restore_state(StateReader& in) override;

  /// Mass (kg) and moment of inertia about the centroid (kg m^2) of a free particle; for a
  /// fragment scaled up by dem.fragment_mass_floor, the scaled values it moves with.
  double mass(ParticleId id) const;
  double moment_of_inertia(ParticleId id) const;
  /// Critical time step sqrt(m_min / k_n) over the free particles, s.
  double critical_time_step() const;

private:
  struct Contact
  {
    std::uint64_t key = 0;           ///< (i << 32) | j with i < j, slot indices
    Vec2 tangential_force{0.0, 0.0}; ///< N, on j, kept across steps
    Vec2 normal{0.0, 0.0};           ///< from i to j
    Vec2 point{0.0, 0.0};            ///< m
    double normal_force = 0.0;       ///< N, >= 0
    double area = 0.0;               ///< m^2, overlap
    double length = 0.0;             ///< m, contact chord (0 without one)
    bool touching = false;           ///< overlap > 0 this step
  };

  std::uint32_t slot_of(ParticleId id) const;
  void update_world_geometry();
  void find_candidate_pairs();
  bool moved_beyond_skin() const; ///< some particle did, at the last integrate()
  void compute_contact_forces();
  void integrate();
  /// Recomputes dt_ from the smallest free mass if particles were added or removed since.
  void refresh_time_step() const;
  /// Raises fragment i's mass to dem.fragment_mass_floor x intact_min_mass_ if it is lighter.
  void scale_fragment_mass(std::uint32_t i);
  /// add_particle, for a user's particle or (fragment) a piece made by apply_breakage, which
  /// does not lower intact_min_mass_.
  ParticleId add_slot(const ParticleDef& def, bool fragment);
  PolygonView world_view(std::uint32_t i) const;
  void update_ring();
  /// The compliant ring's force on boundary particle i (spring and damper), N.
  Vec2 ring_force(std::uint32_t i) const;
  void drive_walls();
  double enclosed_area() const;
  /// The boundary polygon through the ring grains' current centres, counter-clockwise.
  void ring_polygon_now(std::vector<Vec2>& polygon) const;
  Mat2 stress_sum() const;
  /// Calls io(field) for every field of the state, in one order (save_state, restore_state).
  template <class Io, class Self>
  static void state_fields(Io&& io, Self& engine);
  template <class Io, class C>
  static void contact_fields(Io&& io, C& contact); ///< the same for one contact

  PolygonEngineDef def_;
  double friction_ = 0.0; ///< mu, 0 without [effects.friction]
  // The time step, refreshed lazily: adding N particles one by one must not cost O(N^2).
  mutable double dt_ = 0.0;
  mutable bool dt_stale_ = true;

  // Per slot (data-oriented arrays; a free slot has alive_ == 0).
  std::vector<std::uint32_t> generation_;
  std::vector<unsigned char> alive_, fixed_;
  std::vector<unsigned char> smooth_; ///< frictionless particle (the servo walls)
  std::vector<int> material_;
  std::vector<Vec2> position_, velocity_, force_;
  std::vector<double> angle_, angular_velocity_, torque_;
  std::vector<double> mass_, inv_mass_, inertia_, inv_inertia_;
  /// kg, the lightest free particle added outside apply_breakage (0 before any): the
  /// reference of dem.fragment_mass_floor.
  double intact_min_mass_ = 0.0;
  std::vector<double> area_, polar_; ///< m^2, m^4 of the shape
  std::vector<double> radius_;       ///< m, largest distance from the centroid to a vertex
  std::vector<std::uint32_t> vertex_begin_, vertex_count_;
  std::vector<Vec2> local_vertices_; ///< body frame, centroid at origin
  std::vector<Vec2> world_vertices_; ///< same layout, updated each step
  std::vector<Box2> box_;
  std::vector<std::uint32_t> free_slots_;
  std::size_t n_alive_ = 0;
  std::int64_t cycles_ = 0;

  // Broad phase scratch (kept to avoid allocation).
  std::vector<std::uint32_t> small_, large_, cell_start_, cell_items_, cell_of_;
  std::vector<std::uint64_t> pairs_;
  /// Per pair of pairs_: the edge (numbered as for edge_gap) that separated it when last
  /// tested, or none; kept through a rebuild for the pairs that stay.
  std::vector<std::uint16_t> pair_edge_;
  std::vector<std::uint64_t> old_pairs_;     ///< rebuild scratch
  std::vector<std::uint16_t> old_pair_edge_; ///< rebuild scratch
  // Verlet list: pairs_ holds the pairs within skin_ when verlet_position_/_angle_ were taken.
  std::vector<Vec2> verlet_position_;
  std::vector<double> verlet_angle_;
  double skin_ = 0.0; ///< m
  bool pairs_stale_ = true;
  /// Per part of the last integrate(): a particle of it moved beyond half the skin.
  std::vector<unsigned char> part_moved_;

  // Boundary. Rubber ring: the boundary particles (on_ring_) are those with a vertex on the
  // convex envelope; their velocity follows the velocity gradient. Walls: four fixed
  // particles (left, right, bottom, top) driven by the velocity gradient.
  BoundaryType boundary_ = BoundaryType::none;
  Mat2 gradient_ = Mat2::Zero();
  std::vector<unsigned char> on_ring_;
  std::vector<unsigned char> was_on_ring_; ///< update_ring scratch
  /// Compliant ring (dem.ring_stiffness > 0): per slot, the anchor of a boundary particle's
  /// spring (m; moves with the ring's field), and the boundary particles.
  std::vector<Vec2> ring_anchor_;
  std::vector<std::uint32_t> ring_members_;
  std::vector<Vec2> ring_polygon_;        ///< at the last refresh
  std::vector<std::uint32_t> ring_owner_; ///< the grains at ring_polygon_'s vertices, in order
  Vec2 ring_centre_{0.0, 0.0};
  /// m, where the boundary's homogeneous field is at rest (the ring's centre, or the walls'
  /// box centre): the local damping's field frame.
  Vec2 field_centre_{0.0, 0.0};
  int steps_since_ring_ = 0;
  std::uint32_t walls_[4] = {0, 0, 0, 0};
  std::vector<Vec2> hull_points_;
  std::vector<std::uint32_t> hull_owner_;
  std::vector<std::size_t> hull_, hull_order_;

  // Stress sums of the steps of the last step() call, for a time-averaged stress.
  Mat2 stress_accumulator_ = Mat2::Zero();
  int stress_steps_ = 0;

  // Contacts of this step (sorted by key) and of the previous step.
  std::vector<Contact> contacts_, previous_;
  Overlap overlap_;

  // Threads (set_threads): a persistent pool; per thread its contacts of the step (its range
  // of pairs_) and its overlap scratch, kept to avoid allocation.
  class WorkerPool;
  /// The pool; a copied engine gets a pool of its own of the same size.
  struct PoolHolder
  {
    std::unique_ptr<WorkerPool> pool;
    PoolHolder();
    PoolHolder(const PoolHolder& other);
    PoolHolder(PoolHolder&& other) noexcept;
    PoolHolder& operator=(const PoolHolder& other);
    PoolHolder& operator=(PoolHolder&& other) noexcept;
    ~PoolHolder();
    WorkerPool* operator->() const { return pool.get(); }
    explicit operator bool() const { return pool != nullptr; }
  };
  PoolHolder pool_;
  int threads_ = 1;
  /// Whether a step uses the pool now (ThreadUse::automatic switches it; see PoolChoice).
  struct PoolChoice
  {
    ThreadUse use = ThreadUse::automatic;
    double probe_period_s = 1.0;
    bool on_pool = true;
    /// 0: until the next probe; 1: timing a window on the current choice; 2: on the other.
    int phase = 1;
    int cycles = 0;            ///< timed in this window
    double window_s = 0.0;     ///< s, this window's steps
    double current_s = 0.0;    ///< s, the window before on the current choice
    double next_probe_s = 0.0; ///< s (steady clock) when phase 0 ends
    /// After one timed cycle of `seconds` at clock time `now_s`.
    void after_cycle(double seconds, double now_s);
  };
  PoolChoice pool_choice_;
  std::int64_t cycles_on_pool_ = 0;
  /// Whether this step's loops run on the pool: a pool, enough particles, and chosen.
  bool on_pool() const;
  /// One thread's contacts and overlap workspace, on cache lines of its own: intersect()
  /// writes its Overlap for every candidate pair, and side by side the two threads' writes
  /// would share lines (false sharing; no difference measured on the 2-core machine, whose
  /// cross-core latency dominates: docs/studies/scaling/README.md).
  struct alignas(64) ThreadScratch
  {
    std::vector<Contact> contacts; ///< of its range of pairs_, this step
    /// Of the same range, the step before: where the thread finds its contacts' tangential
    /// springs while the ranges stay (between pair rebuilds). Reason: the joined list of the
    /// step before was written by the main thread, and on a machine whose cores are far
    /// apart (a 400 ns round trip) the other thread's reading it cost more than its share
    /// of the contacts saved.
    std::vector<Contact> previous;
    Overlap overlap;
  };
  std::vector<ThreadScratch> scratch_;
  /// The threads' `contacts` are the last step's, for the current ranges: false after a pair
  /// rebuild, a change of threads, or a step on one thread.
  bool scratch_current_ = false;
  /// Calls range(first, last, part) for contiguous, ordered parts of the slots [0, alive_.size()),
  /// one per thread, part = 0, 1, ... (a single part 0 without a pool or for few particles).
  template <class Range>
  void for_each_part(Range& range);
  /// The contact of pairs_[k] for k in [begin, end), appended to `out` (no force summation).
  /// Updates pair_edge_ of those pairs (threads work on disjoint ranges).
  /// `previous`: contacts of the step before, sorted by key, holding at least those of the
  /// range (for the tangential springs).
  void contacts_of_range(std::size_t begin, std::size_t end, std::vector<Contact>& out,
                         Overlap& overlap, const std::vector<Contact>& previous);
};

} // namespace rubble::dem
