#pragma once
/// @file
/// A progress bar on stderr, shown only when stderr is a terminal: stage, fraction done,
/// and the estimated time left in the stage.

#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace rubble::io
{

class ProgressBar
{
public:
  ProgressBar() : enabled_(::isatty(STDERR_FILENO) == 1) {}
  ~ProgressBar() { finish(); }

  /// Shows `fraction` (0..1) of `stage`. Cheap when called often: redraws at most 10 times/s.
  void update(const std::string& stage, double fraction)
  {
    if (!enabled_)
      return;
    const auto now = std::chrono::steady_clock::now();
    if (stage != stage_)
    {
      stage_ = stage;
      stage_start_ = now;
    }
    else if (fraction < 1.0 && now - last_draw_ < std::chrono::milliseconds(100))
      return;
    last_draw_ = now;
    const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
    const int width = 30;
    const int filled = static_cast<int>(fraction * width + 0.5);
    std::string bar(static_cast<std::size_t>(std::max(0, std::min(width, filled))), '#');
    bar.resize(width, '-');
    char eta[32] = "";
    if (fraction > 0.01 && fraction < 1.0)
      std::snprintf(eta, sizeof eta, "  %.0f s left", elapsed * (1.0 - fraction) / fraction);
    std::fprintf(stderr, "\r\033[K%-28s [%s] %3.0f%%%s", stage.c_str(), bar.c_str(),
                 100.0 * fraction, eta);
    std::fflush(stderr);
    drawn_ = true;
  }

  void finish()
  {
    if (enabled_ && drawn_)
      std::fprintf(stderr, "\n");
    drawn_ = false;
  }

private:
  bool enabled_;
  bool drawn_ = false;
  std::string stage_;
  std::chrono::steady_clock::time_point stage_start_{}, last_draw_{};
};

} // namespace rubble::io
