#pragma once
/// @file
/// The contract of a crack solver (implemented in fem_backend/: "xfem", "fem_line").
///
/// Lifecycle:
///  1. construct from a CrackDef (the backend registry does this);
///  2. analyse() any number of particles, from several threads at once if the particles
///     differ (a solver may cache per particle id: meshes, factorizations);
///  3. forget() a particle that no longer exists, so that its cache is freed;
///  4. destroy.
///
/// Frame: the particle's own body frame, in metres, with its centroid at the origin. Loads
/// are forces in N (on the whole thickness), at a point or spread uniformly over a length of
/// the boundary (PointLoad::length; it may wrap around a polygon vertex). The crack history is kept
/// by the caller and handed back at the next analysis: a crack that stopped is where the next one
/// starts.

#include "rubble/geometry/convex_polygon.h"
#include "rubble/particle_id.h"
#include "rubble/scene_def.h"

#include <Eigen/Core>
#include <optional>
#include <string_view>
#include <vector>

namespace rubble
{

struct PointLoad
{
  Vec2 point{0.0, 0.0}; ///< m, body frame, on or near the boundary
  Vec2 force{0.0, 0.0}; ///< N
  double length = 0.0;  ///< m: the force is spread uniformly over this length of boundary, centred
                        ///< on the point's projection onto the boundary; 0 = a point load
};

/// A particle's crack so far: a polyline from where it started to its tip(s).
struct CrackHistory
{
  std::vector<Vec2> path; ///< m, body frame; empty if the particle has never cracked
  bool empty() const noexcept { return path.empty(); }
};

enum class CrackOutcome
{
  no_crack, ///< nothing failed
  stopped,  ///< a crack started or grew, and stopped inside the particle
  broken    ///< the crack reached the boundary: the particle splits in two
};

struct CrackAnalysisInput
{
  ParticleId id;                        ///< for per-particle caching
  const ConvexPolygon* shape = nullptr; ///< body frame, centroid at the origin
  const MaterialDef* material = nullptr;
  double thickness = 1.0; ///< m
  std::vector<PointLoad> loads;
  const CrackHistory* history = nullptr;
};

/// How a new crack started (the failure mode of its first element, paper §3.3.1).
enum class CrackStart
{
  none,    ///< no new crack in this analysis (none, or an old one grew)
  tensile, ///< Eq. (14) governed: the crack is perpendicular to sigma_3
  shear    ///< Eq. (15) governed: the crack is at the shear angle to sigma_1
};

struct CrackResult
{
  CrackOutcome outcome = CrackOutcome::no_crack;
  CrackHistory history;                 ///< the updated crack (equal to the input if no_crack)
  std::optional<ConvexPolygon> piece_a; ///< body frame, when broken
  std::optional<ConvexPolygon> piece_b; ///< body frame, when broken
  int n_solves = 0;                     ///< linear solves done
  int n_enrichments_removed = 0;        ///< enriched DoFs dropped for tiny support
  CrackStart start = CrackStart::none;  ///< a crack started here, and how (none: fem_line)
  /// m, body frame: where it started (the centroid of the cell that failed; valid when
  /// `start` is not none).
  Vec2 start_point{0.0, 0.0};
  int n_growth_steps = 0; ///< elements the crack grew by after its start
  /// How an existing crack grew in its first step of this analysis (tensile or shear
  /// governing at its tip; none: it did not grow, or it is new, see `start`).
  CrackStart growth_mode = CrackStart::none;
  /// Growth steps taken below the criterion, on the energy a running crack released before
  /// (the run-arrest balance of the critical-distance rule; 0 for the paper's rule).
  int n_arrest_steps = 0;
  /// The crack stopped inside the particle while some region of the particle farther than
  /// the averaging radius from it fails by the criterion: a second failure that a one-crack
  /// particle does not follow (counted, xfem_solver.h).
  bool fails_elsewhere = false;
  /// Of those: the particle broke along a crack of that other failure
  /// (CrackDef::second_failure = split); 0 or 1.
  int n_second_failure_splits = 0;
  /// The crack reached the boundary at both ends on the same face (a chip), which a straight
  /// split cannot make (the line through its ends runs along the face): the analysis was
  /// dropped and the particle keeps the history it came with (docs/studies/
  /// breakage_objectivity/findings.md, "Chips").
  bool chip_dropped = false;
};

/// The fields of one solved state (optional capability, CrackSolver::fields): what a
/// specimen run writes (results.h5, plots, probes). Stresses in Pa, tension positive.
struct CrackFields
{
  std::vector<Vec2> nodes;                   ///< m, body frame
  std::vector<std::vector<unsigned>> cells;  ///< node indices, counter-clockwise
  std::vector<Eigen::Vector3d> cell_stress;  ///< Pa, (sxx, syy, sxy) averaged per cell
  std::vector<double> cell_safety;           ///< 1, Hoek-Brown safety factor (Eq. 14-15)
  std::vector<int> cell_mode;                ///< 0 none (SF >= 1), 1 tensile, 2 shear
  std::vector<double> cell_sigma_3;          ///< Pa, minor principal stress, compression +
  std::vector<char> cell_cut;                ///< 1 if the crack crosses the cell
  std::vector<unsigned> enriched_nodes;      ///< indices into nodes
  std::vector<Eigen::Vector3d> probe_stress; ///< Pa, (sxx, syy, sxy) at each probe point
  Vec2 reaction_force{0.0, 0.0};             ///< N, of the supports
  double reaction_moment = 0.0;              ///< N m
};

/// What a solver's cache of per-particle models has done so far (CrackSolver::cache_use).
/// It changes the time a run takes, never its results.
struct CrackCacheUse
{
  std::size_t budget_bytes = 0; ///< 0: unlimited (CrackDef::cache_mb)
  std::size_t builds = 0;       ///< models built: first use, changed shape, or evicted before
  std::size_t evictions = 0;    ///< models dropped to keep within the budget
};

class CrackSolver
{
public:
  virtual ~CrackSolver() = default;

  /// The registry name ("xfem", "fem_line").
  virtual std::string_view name() const = 0;

  /// @pre input.shape, input.material, input.history are non-null.
  /// @post outcome == broken iff piece_a and piece_b are set; their areas add up to the
  ///       shape's. A particle with fewer than two loads is returned as no_crack.
  /// Thread-safe for distinct input.id.
  virtual CrackResult analyse(const CrackAnalysisInput& input) = 0;

  /// Drops anything cached for `id`. Default: nothing is cached.
  virtual void forget(ParticleId /*id*/) {}

  /// Optional: solves `input` with the crack `*input.history` as it is (no initiation, no
  /// growth) and returns the fields, with the stress at `probes` (m, body frame, inside the
  /// shape). Used by specimen runs. Default: throws rubble::Error (not offered).
  virtual CrackFields fields(const CrackAnalysisInput& input, const std::vector<Vec2>& probes);

  /// The cache's use so far. Default: no cache (zeros). Thread-safe.
  virtual CrackCacheUse cache_use() const { return {}; }
};

} // namespace rubble
