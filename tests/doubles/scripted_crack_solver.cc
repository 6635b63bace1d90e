#include "doubles/scripted_crack_solver.h"

#include "rubble/error.h"
#include "rubble/geometry/split.h"

#include <algorithm>

namespace rubble::testing
{

CrackResult ScriptedCrackSolver::analyse(const CrackAnalysisInput& input)
{
  require(input.shape && input.material && input.history, "analyse: null input",
          "set shape, material and history", "ScriptedCrackSolver");
  ++calls_;
  {
    const double perimeter = input.shape->perimeter();
    std::lock_guard<std::mutex> lock(mutex_);
    for (const PointLoad& l : input.loads)
      longest_load_over_perimeter_ = std::max(longest_load_over_perimeter_, l.length / perimeter);
  }
  CrackResult result;
  result.history = *input.history;
  if (input.loads.size() < 2)
    return result;
  Script script;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = scripts_.find(input.id);
    if (it == scripts_.end())
      return result;
    script = it->second;
  }
  if (script.fails)
    throw Error("a scripted numerical failure", "", "ScriptedCrackSolver");
  result.n_solves = 1;
  result.history.path = {script.a, script.b};
  if (!script.breaks)
  {
    result.outcome = CrackOutcome::stopped;
    return result;
  }
  SplitResult s = split(*input.shape, script.a, script.b);
  if (s.status != SplitStatus::split)
  {
    result.outcome = CrackOutcome::stopped;
    return result;
  }
  result.outcome = CrackOutcome::broken;
  result.n_second_failure_splits = script.by_second_failure ? 1 : 0;
  result.piece_a = std::move(s.left);
  result.piece_b = std::move(s.right);
  return result;
}

double ScriptedCrackSolver::longest_load_over_perimeter() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return longest_load_over_perimeter_;
}

void ScriptedCrackSolver::forget(ParticleId id)
{
  std::lock_guard<std::mutex> lock(mutex_);
  scripts_.erase(id);
  ++forgotten_;
}

void ScriptedCrackSolver::break_along(ParticleId id, const Vec2& a, const Vec2& b,
                                      bool by_second_failure)
{
  std::lock_guard<std::mutex> lock(mutex_);
  scripts_[id] = {true, a, b, by_second_failure};
}

void ScriptedCrackSolver::fail_on(ParticleId id)
{
  std::lock_guard<std::mutex> lock(mutex_);
  scripts_[id].fails = true;
}

void ScriptedCrackSolver::crack_to(ParticleId id, const Vec2& a, const Vec2& b)
{
  std::lock_guard<std::mutex> lock(mutex_);
  scripts_[id] = {false, a, b};
}

} // namespace rubble::testing
