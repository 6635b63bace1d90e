#pragma once
/// @file
/// The crack solver "fem_line": the FEM breakage-path predictor of Bagherzadeh-Khalkhali
/// that the paper compares against (§3.4, Fig. 11).
///
/// One linear FE solve of the uncracked particle (the same mesh, supports and Hoek–Brown
/// safety factors as "xfem", xfem_solver.h); no crack propagation. If at least
/// `FemLineOptions::min_failed_elements` elements fail (SF < 1), the breakage path is the
/// best-fit line through them (total least squares through their centroids, weighted by
/// area) and the particle is split along it. Otherwise no_crack. The history is not used:
/// a particle either breaks or stays intact.

#include "rubble/crack_solver.h"
#include "rubble/fem/xfem_solver.h"

#include <memory>

namespace rubble::fem
{

struct FemLineOptions
{
  /// Failed elements needed to predict a path. Reason: a line through fewer than 3 points is
  /// decided by the mesh, not by the stress field (the method's known mesh sensitivity).
  int min_failed_elements = 3;
};

class FemLineSolver final : public CrackSolver
{
public:
  explicit FemLineSolver(const CrackDef& def, const FemLineOptions& options = {});
  ~FemLineSolver() override;

  std::string_view name() const override { return "fem_line"; }
  /// Thread-safe for distinct input.id (no cache: one model per call).
  CrackResult analyse(const CrackAnalysisInput& input) override;
  /// One solve of the shape with the crack *input.history (the predicted line, if any).
  CrackFields fields(const CrackAnalysisInput& input, const std::vector<Vec2>& probes) override;

private:
  CrackDef def_;
  FemLineOptions options_;
};

} // namespace rubble::fem
