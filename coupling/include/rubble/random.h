#pragma once
/// @file
/// The one source of randomness. Every random choice in a run derives from the scene's seed
/// through this class, and the numbers are the same on every platform and compiler: the
/// engine is std::mt19937_64 (fully specified by the standard) and the conversions to real
/// and integer numbers below are our own (std:: distributions are not portable).

#include <cstdint>
#include <random>

namespace rubble
{

class Random
{
public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (hi - lo small; the modulo bias is below 1e-17).
  int integer(int lo, int hi)
  {
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<int>(engine_() % span);
  }
  /// An independent stream for a sub-task (e.g. one per particle type), reproducible.
  Random fork() { return Random(engine_() ^ 0x9e3779b97f4a7c15ULL); }

private:
  std::mt19937_64 engine_;
};

} // namespace rubble
