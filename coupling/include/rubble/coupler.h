#pragma once
/// @file
/// The DEM-XFEM coupler: one breakage round of the paper's two-stage loop (§3, Fig. 2).
///
/// A round, called by the driver every `interval` DEM cycles:
///  1. reads every particle's state and contact loads from the DEM engine;
///  2. analyses each breakable particle with the crack solver, under its current loads (each
///     contact force spread over BreakageDef::contact_width: by default the crushing width
///     |F| / (t sigma_ci), which does not depend on the DEM's contact stiffness; or the
///     overlap chord the engine reports, ContactLoad::length; or a point) and its crack
///     history, in its own body frame (centroid at the origin, rotated back by its angle, so
///     that a crack stays where it is in the grain as the grain turns);
///  3. replaces every particle whose crack reached its boundary by its two pieces.
///
/// Breakable: free (not fixed), not a boundary particle (paper §4), not smaller than
/// BreakageDef::min_diameter, with two or more loads.
/// Work is split over threads by particle; the results are gathered by particle index and
/// the events applied in increasing id order, so the outcome does not depend on the number
/// of threads.
///
/// Breakage events: the children inherit the parent's material and rigid-body velocity
/// field (the DEM engine's apply_breakage does that), and their crack histories start empty
/// (they are re-meshed at their next analysis). A split that would leave a piece smaller
/// than BreakageDef::min_fragment_fraction of the parent is not made; the particle stays as
/// it was before the round (its earlier crack, if any) and the round counts it in
/// `rejected_slivers`.

#include "rubble/crack_solver.h"
#include "rubble/dem_engine.h"
#include "rubble/scene_def.h"

#include <cstdint>
#include <map>
#include <vector>

namespace rubble
{

class StateWriter;
class StateReader;

/// What one breakage round did.
struct BreakageRound
{
  int analysed = 0;         ///< particles handed to the crack solver
  int skipped_boundary = 0; ///< boundary particles (never broken)
  int skipped_unloaded = 0; ///< free particles with fewer than two loads
  int skipped_small = 0;    ///< below BreakageDef::min_diameter
  int newly_cracked = 0;    ///< particles whose crack started or grew and stopped
  int broken = 0;           ///< particles replaced by two
  int rejected_slivers = 0; ///< splits not made: a piece below the fragment threshold
  int solves = 0;           ///< linear solves of the crack solver
  int enrichments_removed = 0;
  int started_tensile = 0;   ///< new cracks whose first element failed in tension
  int started_shear = 0;     ///< new cracks whose first element failed in shear
  int growth_steps = 0;      ///< elements grown by, over all analyses of the round
  int arrest_steps = 0;      ///< of those, taken on released energy (CrackResult::n_arrest_steps)
  int failing_elsewhere = 0; ///< stopped cracks whose particle fails elsewhere too
  int second_failure_splits = 0; ///< of those, broken along that other failure's crack
  /// Analyses whose crack ended at both ends on the same face (CrackResult::chip_dropped).
  int chips_dropped = 0;
  /// Analyses the crack solver could not complete (it threw rubble::Error, e.g. a singular
  /// stiffness matrix): the particle is left as it was for this round, not the run stopped.
  int failed_analyses = 0;
  double wall_seconds = 0.0; ///< s
};

/// The cumulative state of breakage in a run.
struct BreakageTotals
{
  int rounds = 0;
  int broken = 0; ///< breakage events applied
  int rejected_slivers = 0;
  int started_tensile = 0;       ///< cracks started in tension (Eq. 14)
  int started_shear = 0;         ///< cracks started in shear (Eq. 15)
  int growth_steps = 0;          ///< elements grown by, in all analyses
  int arrest_steps = 0;          ///< of those, taken on released energy
  int failing_elsewhere = 0;     ///< analyses: a stopped crack's particle fails elsewhere too
  int second_failure_splits = 0; ///< of those, broken along that other failure's crack
  int chips_dropped = 0;         ///< analyses dropped as chips (BreakageRound::chips_dropped)
  int failed_analyses = 0;       ///< analyses left undone (BreakageRound::failed_analyses)
  std::string first_failure;     ///< the first of their errors, for the run's warning
  double wall_seconds = 0.0;     ///< s, in rounds
  CrackCacheUse cache;           ///< the crack solver's model cache, after the last round
};

class Coupler
{
public:
  /// @param threads number of worker threads for the analyses; 0: all hardware threads.
  Coupler(DemEngine& dem, CrackSolver& solver, const SceneDef& scene, int threads = 0);

  /// One breakage round (see the file comment).
  BreakageRound round();

  /// The crack history of a living particle (empty if it never cracked).
  const CrackHistory& history(ParticleId id) const;
  /// Particles alive now whose crack history is not empty.
  int n_cracked() const;
  const BreakageTotals& totals() const noexcept { return totals_; }

  /// Cycles between two rounds for a stage of `stage_cycles` DEM cycles:
  /// interval_percent of them, at least one.
  static std::int64_t interval_cycles(double interval_percent, std::int64_t stage_cycles);

  /// @name Checkpoints (state_io.h)
  /// The crack histories, the body-frame shapes and the totals: what the next rounds read.
  /// Not the crack solver's cached models (a model is a function of the particle and its
  /// crack: a restored run rebuilds them, and only its `totals().cache` counts differ).
  /// restore_state() is for a coupler that has run no round, on the restored engine.
  /// @{
  void save_state(StateWriter& out) const;
  void restore_state(StateReader& in);
  /// @}

private:
  /// m: the boundary length the crack solver spreads `load` over (BreakageDef::contact_width).
  double contact_width(const ContactLoad& load, const MaterialDef& material,
                       double thickness) const;

  struct Job
  {
    ParticleId id;
    std::size_t state; ///< index into states_
    std::size_t first_load, n_loads;
  };

  DemEngine& dem_;
  CrackSolver& solver_;
  const SceneDef& scene_;
  int threads_;
  std::map<ParticleId, CrackHistory> histories_;
  std::map<ParticleId, ConvexPolygon> body_shapes_; ///< body frame, fixed for a rigid particle
  BreakageTotals totals_;
  // Scratch, kept between rounds.
  std::vector<ParticleState> states_;
  std::vector<ContactLoad> loads_;
  std::vector<Job> jobs_;
  std::vector<CrackResult> results_;
};

} // namespace rubble
