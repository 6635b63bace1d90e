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
/// are point forces in N (on the whole thickness). The crack history is kept by the caller
/// and handed back at the next analysis: a crack that stopped is where the next one starts.

#include "rubble/geometry/convex_polygon.h"
#include "rubble/particle_id.h"
#include "rubble/scene_def.h"

#include <optional>
#include <string_view>
#include <vector>

namespace rubble
{

struct PointLoad
{
  Vec2 point{0.0, 0.0}; ///< m, body frame, on or near the boundary
  Vec2 force{0.0, 0.0}; ///< N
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
  int n_growth_steps = 0;               ///< elements the crack grew by after its start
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
};

} // namespace rubble
