#pragma once
/// @file
/// A test double of rubble::CrackSolver: particles listed by the test break along a given
/// line (body frame) or crack and stop; all others have no crack. It honours the contract
/// (fewer than two loads: no crack; broken: two pieces whose areas add up), and counts calls.

#include "rubble/crack_solver.h"

#include <atomic>
#include <map>
#include <mutex>

namespace rubble::testing
{

class ScriptedCrackSolver final : public CrackSolver
{
public:
  std::string_view name() const override { return "scripted"; }
  CrackResult analyse(const CrackAnalysisInput& input) override;
  void forget(ParticleId id) override;

  /// `id` breaks along the line through a and b (body frame) at its next analysis; with
  /// `by_second_failure` the result says it broke along a second failure's crack.
  void break_along(ParticleId id, const Vec2& a, const Vec2& b, bool by_second_failure = false);
  /// The analysis of `id` throws rubble::Error, as a solver's numerical failure would.
  void fail_on(ParticleId id);
  /// `id` gets a crack from a to b that stops inside the particle.
  void crack_to(ParticleId id, const Vec2& a, const Vec2& b);

  int calls() const { return calls_; }
  /// The longest PointLoad::length it was given, over the analysed particle's perimeter.
  double longest_load_over_perimeter() const;
  int forgotten() const { return forgotten_; }

private:
  struct Script
  {
    bool breaks = false;
    Vec2 a, b;
    bool by_second_failure = false;
    bool fails = false;
  };
  mutable std::mutex mutex_;
  std::map<ParticleId, Script> scripts_;
  std::atomic<int> calls_{0};
  std::atomic<int> forgotten_{0};
  double longest_load_over_perimeter_ = 0.0; // guarded by mutex_
};

} // namespace rubble::testing
