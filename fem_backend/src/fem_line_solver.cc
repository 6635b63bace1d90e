// FemLineSolver: one FE solve, the best-fit line through the failed elements, a split.
#include "rubble/fem/fem_line_solver.h"

#include "rubble/error.h"
#include "rubble/geometry/split.h"

#include <Eigen/Eigenvalues>

namespace rubble::fem
{

FemLineSolver::FemLineSolver(const CrackDef& def, const FemLineOptions& options)
    : def_(def), options_(options)
{
  require(options.min_failed_elements >= 2, "fem_line needs at least 2 failed elements",
          "set FemLineOptions::min_failed_elements >= 2", "FemLineSolver");
}

FemLineSolver::~FemLineSolver() = default;

CrackResult FemLineSolver::analyse(const CrackAnalysisInput& input)
{
  require(input.shape && input.material && input.history,
          "crack analysis input needs a shape, a material and a history", "",
          "FemLineSolver::analyse");
  CrackResult result;
  result.history = *input.history;
  if (input.loads.size() < 2)
    return result;
  XfemModel model(*input.shape, *input.material, input.thickness, def_);
  model.solve(input.loads);
  result.n_solves = 1;

  // Area-weighted centroid and scatter of the failed elements.
  double weight = 0.0;
  Vec2 mean(0, 0);
  int failed = 0;
  for (const ElementResult& e : model.elements())
    if (e.safety.value < 1.0)
    {
      ++failed;
      weight += e.area;
      mean += e.area * e.centroid;
    }
  if (failed < options_.min_failed_elements)
    return result;
  mean /= weight;
  Mat2 scatter = Mat2::Zero();
  for (const ElementResult& e : model.elements())
    if (e.safety.value < 1.0)
    {
      const Vec2 d = e.centroid - mean;
      scatter += e.area * d * d.transpose();
    }
  // Direction of the line: the eigenvector of the largest eigenvalue.
  const Eigen::SelfAdjointEigenSolver<Mat2> eig(scatter);
  const Vec2 direction = eig.eigenvectors().col(1);
  const SplitResult pieces = split(*input.shape, mean - direction, mean + direction);
  if (pieces.status != SplitStatus::split)
    return result;
  // The path: the chord of the line across the particle.
  Vec2 a = mean, b = mean;
  const auto& v = input.shape->vertices();
  double t_min = 0.0, t_max = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    const Vec2 p = v[i], q = v[(i + 1) % v.size()];
    const Vec2 e = q - p;
    const double den = cross(direction, e);
    if (den == 0.0)
      continue;
    const double s = cross(p - mean, direction) / den; // along the edge
    if (s < 0.0 || s > 1.0)
      continue;
    const double t = cross(p - mean, e) / den; // along the line
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
  }
  a = mean + t_min * direction;
  b = mean + t_max * direction;
  result.outcome = CrackOutcome::broken;
  result.history.path = {a, b};
  result.piece_a = std::move(pieces.left);
  result.piece_b = std::move(pieces.right);
  return result;
}

CrackFields FemLineSolver::fields(const CrackAnalysisInput& input, const std::vector<Vec2>& probes)
{
  require(input.shape && input.material && input.history,
          "crack analysis input needs a shape, a material and a history", "",
          "FemLineSolver::fields");
  XfemModel model(*input.shape, *input.material, input.thickness, def_);
  model.set_crack(input.history->path);
  model.solve(input.loads);
  return collect_fields(model, probes);
}

} // namespace rubble::fem
