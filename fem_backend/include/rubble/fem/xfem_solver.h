#pragma once
/// @file
/// The XFEM crack solver of the paper (§3.2–§3.3.1) on deal.II, usable without the DEM.
///
/// Two layers:
/// - `XfemModel`: one particle (or rock specimen): its mesh, a crack polyline, supports,
///   point loads, a linear solve, and everything a post-processor needs (per-element stress
///   and safety factor, enriched nodes, stress and displacement at probe points, reactions).
/// - `XfemSolver`: the `rubble::CrackSolver` "xfem": initiation and element-by-element
///   propagation with Hoek–Brown, the split of a broken particle, and a per-particle cache.
///
/// Discretisation (what `XfemModel` does):
/// - mesh (CrackDef::mesh): structured (structured_mesh.h) or unstructured through gmsh
///   (unstructured_mesh.h); element (CrackDef::element): FE_Q(1) (q1, default), FE_Q(2) (q2)
///   on quadrilaterals with MappingQ(1), FE_SimplexP(1) (p1, the paper's) or FE_SimplexP(2)
///   (p2) on triangles with MappingFE(FE_SimplexP(1)); the elements, mapping and FE
///   collection are built once per element type and shared by all models;
/// - plane stress (default) or plane strain, linear elastic, thickness t: point forces are in
///   N over the whole thickness, stresses in Pa, **tension positive** (Hoek–Brown converts);
/// - Heaviside enrichment, Eq. (1)–(12): u = sum N_I u_I + sum_J N_J (H(x) - H(x_J)) q_J
///   with H = +1 on the left of the crack (walking along the polyline), -1 on its right.
///   deal.II: hp::FECollection {FESystem(FE,2, FE_Nothing(cell type, dominating),2),
///   FESystem(FE,2, FE,2)}: the second on every cell that holds an enriched node;
///   enriched DoFs of nodes that are not enriched are constrained to zero (AffineConstraints).
///   No hanging-node constraints are needed between the two: the shifted enrichment of a node
///   vanishes on every face shared with a cell the crack does not touch.
/// - enriched nodes: nodes of cut cells and nodes on the crack, except the nodes of the edge
///   holding a crack tip (or the node, if the tip is on one), so the crack closes at its tip,
///   and except nodes whose enrichment would live on less than
///   `XfemOptions::min_enrichment_area_fraction` of their support (counted as removed);
/// - cut cells are integrated on sub-triangles on either side of the crack, cut in real space
///   (the crack is straight inside a cell), with collapsed Gauss points (4 x 4 on structured
///   quadrilaterals), mapped to the reference cell (FEValues with a per-cell quadrature; more
///   points on gmsh's quadrilaterals and for degree 2, degree + 1 on triangles); other cells by
///   QGauss(degree + 1) or QGaussSimplex(degree + 1);
/// - loads: at the nearest boundary point, consistently (f_i = N_i(p) F); a spread load
///   (PointLoad::length > 0) as the consistent integral of the uniform traction F / length
///   along the boundary over that length, centred on the nearest boundary point (wrapping
///   around polygon vertices), 2 Gauss points per boundary face piece, pieces split where the
///   crack meets the boundary. Inertia relief balances the resultant as applied (the moment
///   about the centroid of the forces where they act on the boundary);
/// - supports (CrackDef::support):
///   * inertia_relief: the loads' resultant force and moment are balanced by a rigid-body
///     inertia body force (uniform density), and three constraints remove the rigid modes:
///     both components at the node nearest the centroid and the component perpendicular to the
///     line to the node farthest from it. Independent of the contacts; reactions ~ 0.
///   * statically_determinate (the paper's): a pin at the node nearest one contact point and
///     a roller (perpendicular to the line joining them) at the node nearest another; the two
///     are the pair of load points farthest apart (the stiffest choice; ties: first). All loads
///     are applied, so balanced loads give reactions ~ 0 and the paper's solution.
///   * prescribed (tests, specimens): displacements at the nodes nearest given points.
///
/// Failure and growth (what `XfemSolver` does), §3.3 and §3.3.1. Two rules, CrackDef::growth:
///
/// `paper` (the paper's rule, as it reads):
/// - per element: area-averaged stress, principal stresses, safety factors Eq. (14)–(15);
/// - initiation: the element with the lowest SF < 1 gets a straight crack through its centroid
///   along the mode's direction (hoek_brown.h), from edge to edge;
/// - propagation: at each open tip the area-averaged stress of the uncut cells around the tip
///   (`XfemModel::average_stress_at_tip`) decides (SF < 1) and gives the direction.
/// Its averaging length is the element size h: near a tip the stress grows like K / sqrt(r),
/// so the average over h is ~K / sqrt(h) and a crack grows at K ~ sigma_t sqrt(h): finer
/// meshes crack more easily (measured: docs/studies/breakage_objectivity).
///
/// `critical_distance` (default): the same Hoek–Brown criterion, applied to the stress
/// averaged over a *material* length, the theory of critical distances (critical_distance.h):
/// - the averaging radius R = (0.6705 K_Ic / sigma_t)^2 comes from the rock's fracture
///   toughness (MaterialDef::fracture_toughness; by default Zhang's sigma_t / 6.88), so that a
///   smooth field fails at the tensile strength and a long crack grows at K_I = K_Ic;
/// - initiation: the cell whose centroid's full-disk average has the lowest SF < 1 (if no
///   cell fails locally, none can on average: Hoek–Brown's admissible set is convex);
/// - propagation: at each open tip the half-disk average ahead of the tip
///   (`XfemModel::nonlocal_stress`) gives the driving ratio D = 1 / SF and the direction:
///   with a tensile minor stress an extension crack along sigma_1, under biaxial compression
///   the Hoek–Brown shear plane;
/// - run-arrest: within one analysis (one load) a crack that grew with D > 1 keeps the energy
///   it released beyond the fracture energy, sum (D^2 - 1) da (D^2 = G / G_c for a long
///   tensile crack), and spends it on steps where D < 1: a running crack arrests when that
///   energy is used up (Mott's energy balance of a fast crack; Freund 1990, Dynamic Fracture
///   Mechanics). This is what carries a splitting crack through the compressed zone under a
///   loading jaw or contact, where a static criterion stops it one element short;
/// - a crack that stops inside the particle while another region of it fails is counted
///   (CrackResult::fails_elsewhere): a particle carries one crack (the paper's main crack).
///   With CrackDef::second_failure = split that other failure is analysed on its own, the
///   stopped crack closed (initiation farther than R from it, growth, run-arrest): if its
///   crack runs through, the particle breaks along it (CrackResult::n_second_failure_splits);
///   otherwise the particle keeps the crack it had.
/// It reduces to the paper's rule when R is below the element size: the averages then hold
/// only the cell itself (initiation) and the cells next to the tip (growth).
///
/// Both rules: the tip with the largest D grows by exactly one element (to the exit edge of
/// the next cell), then the model is solved again. A kink is limited to `max_kink_angle`. A tip
/// stops if the next cell is already cut. At most `max_growth_steps` growth steps per
/// analysis. Broken: both ends of the crack on the particle boundary; the particle is split
/// along the straight line from one end to the other (geometry/split.h).

#include "rubble/crack_solver.h"
#include "rubble/fem/hoek_brown.h"
#include "rubble/scene_def.h"

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rubble::fem
{

/// Numerical options of the XFEM solver, with their defaults.
struct XfemOptions
{
  /// 1: a node whose enrichment would be non-zero on less than this fraction of the area of
  /// its support is not enriched (ill-conditioning, Dolbow's rule). Reason for 1e-4: the
  /// enriched stiffness scales with that area; 1e-4 keeps the condition number growth below
  /// 1e4 while dropping enrichments that change the crack opening by < 1e-4 of an element.
  double min_enrichment_area_fraction = 1e-4;
  /// rad: largest turn of the crack in one growth step (75 deg); a larger turn asked by the
  /// criterion is limited to it, so that the crack keeps moving into new cells.
  double max_kink_angle = 75.0 * M_PI / 180.0;
  /// growth steps per analysis at most; 0 means the number of cells (each step cuts a cell).
  int max_growth_steps = 0;
};

/// A prescribed displacement component at the mesh node nearest to `point`.
struct PrescribedDisplacement
{
  Vec2 point{0.0, 0.0}; ///< m, body frame
  int component = 0;    ///< 0: x, 1: y
  double value = 0.0;   ///< m
};

/// Per-element results of the last solve.
struct ElementResult
{
  Vec2 centroid{0.0, 0.0};
  double area = 0.0;                                ///< m^2
  Eigen::Vector3d stress = Eigen::Vector3d::Zero(); ///< Pa, (sxx, syy, sxy), tension positive,
                                                    ///< averaged over the element
  PrincipalStress principal;                        ///< compression positive
  SafetyFactor safety;                              ///< Eq. (14)–(15)
  bool cut = false;                                 ///< the crack crosses its interior
};

/// Reactions of the supports in the last solve.
struct Reactions
{
  Vec2 force{0.0, 0.0}; ///< N, sum over the constrained components
  double moment = 0.0;  ///< N m about the centroid
  /// N, per constrained node: (node index, reaction force).
  std::vector<std::pair<unsigned, Vec2>> nodal;
};

/// One particle's XFEM model. Not thread-safe, not even for its const members (they remake
/// data that release_setup_objects() dropped); one per thread or per particle.
class XfemModel
{
public:
  /// Meshes `shape` (body frame, any position) and assembles the uncracked system.
  /// Throws rubble::Error for invalid material data (or a failed unstructured mesh).
  XfemModel(const ConvexPolygon& shape, const MaterialDef& material, double thickness,
            const CrackDef& def, const XfemOptions& options = {});
  ~XfemModel();
  XfemModel(const XfemModel&) = delete;
  XfemModel& operator=(const XfemModel&) = delete;

  // --- mesh -------------------------------------------------------------------------------
  const ConvexPolygon& shape() const;
  std::size_t n_cells() const;
  std::size_t n_dofs() const; ///< of the current (possibly enriched) system
  /// The FE nodes (support points): the mesh vertices first (indices < n_vertices(), the
  /// ones cells() refers to), then for degree 2 one node per edge and (q2) one per cell.
  /// enriched_nodes() and the nodal reactions index this list.
  const std::vector<Vec2>& nodes() const;
  std::size_t n_vertices() const;
  /// Vertex indices per cell: quadrilaterals in deal.II's lexicographic order; triangles
  /// (p1, p2) counter-clockwise in the first three entries, the fourth kNoVertex.
  const std::vector<std::array<unsigned, 4>>& cells() const;
  unsigned vertices_per_cell() const; ///< 4 (q1, q2) or 3 (p1, p2)
  double element_size() const;        ///< m, sqrt(area / n_cells)

  // --- crack ------------------------------------------------------------------------------
  /// Sets the crack (body frame polyline, >= 2 points, or empty for none) and rebuilds the
  /// enrichment. An end strictly inside a cell is extended along its last segment to the
  /// cell's edge (the tip is always on an edge). Cheap if the path did not change.
  void set_crack(const std::vector<Vec2>& path);
  const std::vector<Vec2>& crack_path() const;
  std::vector<unsigned> enriched_nodes() const;
  std::vector<unsigned> cut_cells() const;
  int n_enrichments_removed() const; ///< enriched DoFs dropped for tiny support (2 per node)
  /// True if `p` lies on the particle boundary (to kOnBoundaryTolerance x element size).
  bool on_boundary(const Vec2& p) const;

  // --- supports and solve -----------------------------------------------------------------
  void use_support(SupportScheme scheme);
  void use_prescribed(std::vector<PrescribedDisplacement> constraints);
  /// Solves for `loads` (N, at or near the boundary). Reuses the factorization when the
  /// crack and the supports did not change.
  void solve(const std::vector<PointLoad>& loads);
  int n_factorizations() const; ///< how many times the matrix was factorized so far
  /// Bytes held by this model (mesh, DoF handler, matrices, factorization, quadrature data):
  /// deal.II's memory_consumption() plus the capacities of the model's own arrays. An
  /// estimate for the cache budget, a function of the model's current state only.
  std::size_t memory_bytes() const;
  /// Drops the deal.II triangulation and DoF handler, which only a new system setup (a changed
  /// crack or support) needs (that setup makes them again, the same), and the results of the
  /// last solve (elements(), reactions() and the fields are empty or invalid until the next
  /// solve()). For a model kept between analyses (XfemSolver's cache under a budget): 21 % of
  /// a 120-cell model.
  void release_setup_objects();

  // --- results of the last solve ----------------------------------------------------------
  const std::vector<ElementResult>& elements() const;
  const HoekBrown& hoek_brown() const;
  /// Pa, tension positive, at `p` (on the side `side` = +1 / -1 of the crack if p is on it).
  Eigen::Vector3d stress_at(const Vec2& p, int side = 1) const;
  /// m, at `p` on side `side` of the crack.
  Vec2 displacement_at(const Vec2& p, int side = 1) const;
  /// m, displacement jump u(left) - u(right) across the crack at `p`.
  Vec2 crack_opening_at(const Vec2& p) const;
  const Reactions& reactions() const;
  /// Area-averaged stress (Pa, tension positive) of the uncut cells whose centroid is within
  /// `radius` of `p`; the nearest cell's if none.
  Eigen::Vector3d average_stress_near(const Vec2& p, double radius) const;

  /// The stress deciding a tip's growth (Pa, tension positive): area-averaged over the uncut
  /// cells that share a node with the edge holding `tip` (the ring of cells around the tip;
  /// the cell ahead is one of them). average_stress_near(tip, 1.5 h) if there are none.
  Eigen::Vector3d average_stress_at_tip(const Vec2& tip) const;

  /// The critical-distance stress at `p` (Pa, tension positive): the stress of the last solve
  /// averaged with the bell weight (1 - r^2 / radius^2)^2 over the part of the particle within
  /// `radius` of p, from every quadrature point (critical_distance.h); with `ahead` non-zero,
  /// over the half-disk in front of p along it only (a crack tip's). Zero if none is inside.
  Eigen::Vector3d nonlocal_stress(const Vec2& p, double radius,
                                  const Vec2& ahead = Vec2::Zero()) const;
  /// The full-disk average at every cell centroid (indexed like elements()), integrated over
  /// the quadrature points within `radius` as nonlocal_stress() does.
  void nonlocal_cell_stresses(double radius, std::vector<Eigen::Vector3d>& out) const;
  /// The same for the cells whose average can fail `hb` only (can_fail[c] = 1; the others get
  /// can_fail[c] = 0 and their own stress in `out`). A cell's average cannot fail when no
  /// quadrature point within `radius` of its centroid lies outside the convex inner set of
  /// Hoek–Brown's admissible stresses, {sigma_3 >= -sigma_t, sigma_1 <= sigma_1f(sigma_3)}:
  /// the average is a convex combination of those points. So the cells that fail, and which
  /// fails most, are those of the full call; only the far cells' averaging is saved. (A cell
  /// none of whose own points is within `radius` is never skipped: its own stress decides.)
  void nonlocal_cell_stresses(double radius, const HoekBrown& hb, std::vector<Eigen::Vector3d>& out,
                              std::vector<unsigned char>& can_fail) const;

  /// The cell containing `p` (to a tolerance), or -1.
  int find_cell(const Vec2& p) const;
  /// The cell entered when leaving `p` in direction `d`, or -1 if that is outside.
  int cell_ahead(const Vec2& p, const Vec2& d) const;
  /// Where the ray from `p` along `d` leaves cell `cell` (p inside or on it).
  Vec2 exit_point(int cell, const Vec2& p, const Vec2& d) const;

  struct Impl;

private:
  std::unique_ptr<Impl> impl_;
};

/// The fields of `model`'s last solve (CrackSolver::fields), with the stress at `probes`.
CrackFields collect_fields(const XfemModel& model, const std::vector<Vec2>& probes);

/// What one XfemSolver analysis did, beyond the CrackResult (for specimens and plots).
struct XfemAnalysisDetail
{
  CrackResult result;
  std::vector<ElementResult> elements; ///< of the last solve
  std::vector<unsigned> enriched_nodes;
  Reactions reactions;
  int n_growth_steps = 0;
};

/// The crack solver "xfem". Thread-safe for distinct `input.id.index` (the cache is a
/// lock-free table of per-particle slots, with a mutex only for the budget's LRU list).
///
/// Memory budget (CrackDef::cache_mb, MB; 0 = unlimited): after an analysis the cached models
/// are trimmed until they fit: stale ones (not used for two analyses per live particle) first,
/// then the most recently used other than the one just used, which keeps part of the coupler's
/// cyclic round cached where least-recently-used eviction would keep none of it. A model in use by
/// an analysis is never dropped. A dropped model is rebuilt on demand from the particle's shape,
/// material and crack: an XfemModel is a function of those and the loads only (setup_system
/// rebuilds the DoFs, matrices and factorization from scratch whenever the crack or the supports
/// change), so results do not depend on the budget or on which models were evicted: only time does.
class XfemSolver final : public CrackSolver
{
public:
  explicit XfemSolver(const CrackDef& def, const XfemOptions& options = {});
  ~XfemSolver() override;

  std::string_view name() const override { return "xfem"; }
  CrackResult analyse(const CrackAnalysisInput& input) override;
  void forget(ParticleId id) override;
  /// Solves the (cached) model of input.id with the crack *input.history, no growth.
  CrackFields fields(const CrackAnalysisInput& input, const std::vector<Vec2>& probes) override;

  /// analyse() plus the details of the last solve.
  XfemAnalysisDetail analyse_detailed(const CrackAnalysisInput& input);

  /// The cached model of `id` (null if none). Under a budget (CrackDef::cache_mb > 0) its
  /// results are released after each analysis (XfemModel::release_setup_objects): read
  /// fields() for probe points rather than this model's stresses.
  const XfemModel* model(ParticleId id) const;

  /// The per-particle cache and its budget (CrackDef::cache_mb).
  struct CacheStats
  {
    std::size_t budget_bytes = 0; ///< 0: unlimited
    std::size_t bytes = 0;        ///< held now (XfemModel::memory_bytes of the cached models)
    std::size_t peak_bytes = 0;   ///< most held at once
    std::size_t models = 0;       ///< cached now
    std::size_t builds = 0;       ///< models built (first use, changed shape, or evicted before)
    std::size_t evictions = 0;    ///< models dropped for the budget
  };
  CacheStats cache_stats() const;
  CrackCacheUse cache_use() const override;

  struct Cache;

private:
  /// A model lent to one analysis: a cached slot (returned to the LRU list at the end) or an
  /// uncached model of its own.
  struct Lease;
  XfemAnalysisDetail run(const CrackAnalysisInput& input, bool with_detail);
  /// The cached model of input.id (rebuilt if its shape or material changed), or an uncached
  /// one in `lease`.
  XfemModel* model_for(const CrackAnalysisInput& input, Lease& lease);

  CrackDef def_;
  XfemOptions options_;
  std::unique_ptr<Cache> cache_;
};

/// The fourth vertex index of a triangle in XfemModel::cells().
inline constexpr unsigned kNoVertex = 0xffffffffu;

/// Relative tolerance (x element size) for a point on the boundary or on the crack.
/// Reason: crack points are computed by ray-edge intersections, exact to ~1e-15 relative;
/// 1e-9 absorbs that with margin and is far below any physical crack feature.
inline constexpr double kOnBoundaryTolerance = 1e-9;

} // namespace rubble::fem
