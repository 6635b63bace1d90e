#include "rubble/io/progress.h"

#include <algorithm>
#include <cmath>
#include <sys/ioctl.h>
#include <unistd.h>

namespace rubble::io
{
namespace
{
/// The shown estimate may also rise by this many seconds per wall second (s/s), so that a
/// short estimate that proves too short is not stuck near zero. Reason: half a second per
/// second keeps a 10 s estimate within 10 %/s, and corrects a 1 s one in a few seconds.
constexpr double kEtaRiseFloor = 0.5;
/// Expected cycles of a relax or hydrostatic stage when the scene has no compaction to
/// scale them by (cycles). Reason: the relax and hydrostatic stages of the examples take
/// 1,000-10,000 cycles; the rise limit covers the rest.
constexpr double kUnknownStageCycles = 5000.0;

double now_seconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int terminal_width()
{
  winsize w{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0)
    return w.ws_col;
  return 80;
}

/// 12345 -> "12,345".
std::string grouped(std::int64_t n)
{
  std::string digits = std::to_string(n < 0 ? -n : n), out;
  for (std::size_t i = 0; i < digits.size(); ++i)
  {
    if (i > 0 && (digits.size() - i) % 3 == 0)
      out += ',';
    out += digits[i];
  }
  return n < 0 ? "-" + out : out;
}

/// The stage's name without the " k" of a default name ("relax 2" of stage 2/4 -> "relax").
std::string stage_name(const RunProgress& p)
{
  const std::string suffix = " " + std::to_string(p.stage_number);
  if (p.stage.size() > suffix.size() &&
      p.stage.compare(p.stage.size() - suffix.size(), suffix.size(), suffix) == 0)
    return p.stage.substr(0, p.stage.size() - suffix.size());
  return p.stage;
}

std::string format(const char* f, double v)
{
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
} // namespace

std::string clock_text(double seconds)
{
  const long s = std::lround(std::max(0.0, seconds));
  char b[32];
  if (s >= 3600)
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(b, sizeof b, "%ld:%02ld", s / 60, s % 60);
  return b;
}

// ---------------------------------------------------------------------------------------

RunEstimate::RunEstimate(const SceneDef& scene) : scene_(scene), done_cycles_(scene.stages.size())
{
}

double RunEstimate::expected_cycles(std::size_t k, double void_ratio, double axial_strain,
                                    double dt) const
{
  const StageDef& st = scene_.stages[k];
  switch (st.type)
  {
  case StageType::isotropic_compaction:
    return std::max(0.0, std::log((1.0 + void_ratio) / (1.0 + st.target_void_ratio)) /
                             (2.0 * st.strain_rate * dt));
  case StageType::biaxial_shear:
    return std::max(0.0, (std::log1p(-std::min(axial_strain, st.max_axial_strain)) -
                          std::log1p(-st.max_axial_strain)) /
                             (st.axial_strain_rate * dt));
  case StageType::relax:
  case StageType::hydrostatic:
    break;
  }
  return compaction_cycles_ > 0.0 ? kUnknownStageShare * compaction_cycles_ : kUnknownStageCycles;
}

void RunEstimate::update(const RunProgress& p, double now)
{
  const double wall = started_ ? now - last_now_ : 0.0;
  double raw = -1.0;
  if (!p.sample || p.time_step <= 0.0 || p.stage_number < 1 ||
      p.stage_number > static_cast<int>(scene_.stages.size()))
  {
    // A specimen or the particle generation: the stage's own fraction.
    stage_fraction_ = std::max(stage_fraction_, p.fraction);
    if (p.stage_number >= 1)
    {
      if (!started_)
        first_now_ = now;
      run_fraction_ = stage_fraction_;
      if (stage_fraction_ > 0.0 && now > first_now_)
        raw = (now - first_now_) * (1.0 - stage_fraction_) / stage_fraction_;
    }
  }
  else
  {
    const StageSample& x = *p.sample;
    const std::size_t k = static_cast<std::size_t>(p.stage_number - 1);
    const StageDef& st = scene_.stages[k];
    if (static_cast<int>(k) != stage_)
    {
      // A stage starts where the previous one ended (its first report comes a check
      // interval later), or, resumed from a checkpoint, before this process started.
      const std::int64_t start = p.stage_first_cycle;
      if (stage_ >= 0)
      {
        done_cycles_[static_cast<std::size_t>(stage_)] =
            static_cast<double>(last_cycle_ - stage_first_cycle_);
        if (scene_.stages[static_cast<std::size_t>(stage_)].type == StageType::isotropic_compaction)
          compaction_cycles_ = done_cycles_[static_cast<std::size_t>(stage_)];
      }
      stage_ = static_cast<int>(k);
      stage_first_cycle_ = start;
      stage_fraction_ = 0.0;
      stage_unbalanced_ = x.unbalanced;
    }
    // The stage's fraction, never decreasing. A relax stage's criterion is the unbalanced
    // force ratio, which falls over decades: its fraction is the decades done.
    double f = p.fraction;
    if (st.type == StageType::relax && stage_unbalanced_ > st.unbalanced_force_ratio &&
        x.unbalanced > 0.0)
      f = std::log(stage_unbalanced_ / x.unbalanced) /
          std::log(stage_unbalanced_ / st.unbalanced_force_ratio);
    stage_fraction_ = std::max(stage_fraction_, std::clamp(f, 0.0, 1.0));

    // Cycles per wall second, averaged over kRateAveragingSeconds.
    if (started_ && wall > 0.0 && x.cycle >= last_cycle_)
    {
      const double instant = static_cast<double>(x.cycle - last_cycle_) / wall;
      const double weight = 1.0 - std::exp(-wall / kRateAveragingSeconds);
      rate_ = rate_ > 0.0 ? rate_ + weight * (instant - rate_) : instant;
    }
    // Cycles left: the current stage from its state now, the later ones from the scene.
    const double done = static_cast<double>(x.cycle - stage_first_cycle_);
    double left = expected_cycles(k, x.void_ratio, x.axial_strain, p.time_step);
    if (st.type == StageType::relax || st.type == StageType::hydrostatic)
      left = std::max(left - done, kOverrunShare * done);
    if (st.type == StageType::isotropic_compaction)
      compaction_cycles_ = done + left;
    for (std::size_t j = k + 1; j < scene_.stages.size(); ++j)
    {
      const double sf = scene_.particles.placement.solid_fraction;
      const double e0 = j == 0 && sf > 0.0 ? 1.0 / sf - 1.0 : x.void_ratio;
      left += expected_cycles(j, e0, 0.0, p.time_step);
    }
    const double total_done = static_cast<double>(x.cycle);
    run_fraction_ = total_done + left > 0.0 ? total_done / (total_done + left) : 1.0;
    if (rate_ > 0.0)
      raw = left / rate_;
    last_cycle_ = x.cycle;
  }
  if (raw >= 0.0)
  {
    if (shown_ < 0.0)
      shown_ = raw;
    else
    {
      // Falls freely; rises by at most kEtaRisePerSecond (and kEtaRiseFloor) per second.
      const double cap = shown_ * (1.0 + kEtaRisePerSecond * wall) + kEtaRiseFloor * wall;
      shown_ = std::min(raw, cap);
    }
  }
  last_now_ = now;
  started_ = true;
}

// ---------------------------------------------------------------------------------------

ProgressBar::ProgressBar(const SceneDef& scene)
    : ProgressBar(scene, stderr, ::isatty(STDERR_FILENO) == 1 ? Mode::terminal : Mode::log,
                  terminal_width(), now_seconds)
{
}

ProgressBar::ProgressBar(const SceneDef& scene, std::FILE* out, Mode mode, int width,
                         std::function<double()> clock)
    : scene_(scene), out_(out), mode_(mode), width_(std::max(width, 20)), clock_(std::move(clock)),
      estimate_(scene)
{
}

std::string ProgressBar::line(const RunProgress& p) const
{
  std::vector<std::string> fields;
  std::string head = p.stage_number > 0 ? "stage " + std::to_string(p.stage_number) + "/" +
                                              std::to_string(p.n_stages) + " " + stage_name(p)
                                        : p.stage;
  fields.push_back(head + format(" %.0f%%", 100.0 * estimate_.stage_fraction()));
  const double left = estimate_.seconds_left();
  if (left >= 0.0)
    fields.push_back(p.n_stages > 1 ? "run " + format("%.0f%%", 100.0 * estimate_.run_fraction()) +
                                          ", " + clock_text(left) + " left"
                                    : clock_text(left) + " left");
  if (const StageSample* x = p.sample)
  {
    fields.push_back(format("e %.3f", x->void_ratio));
    fields.push_back(format("q %.3g MPa", x->deviatoric * 1e-6));
    if (scene_.effects.breakage && (x->n_broken > 0 || x->n_cracked > 0))
      fields.push_back("broken " + std::to_string(x->n_broken) + ", cracked " +
                       std::to_string(x->n_cracked));
    fields.push_back(format("unbalanced %.1e", x->unbalanced));
    fields.push_back(grouped(x->cycle) + " cycles");
  }
  // The fields that fit the width, in order of importance.
  std::string text;
  for (const std::string& f : fields)
  {
    const std::string next = text.empty() ? f : text + " | " + f;
    if (static_cast<int>(next.size()) > width_ - 1)
      break;
    text = next;
  }
  if (text.empty())
    text = fields.front().substr(0, static_cast<std::size_t>(width_ - 1));
  return text;
}

void ProgressBar::log_stage_end()
{
  if (!has_last_ || last_.stage_number < 1)
    return;
  const double wall = clock_() - stage_start_;
  std::string text = "rubble: stage " + std::to_string(last_.stage_number) + "/" +
                     std::to_string(last_.n_stages) + " " + stage_name(last_) + ": ";
  if (has_sample_)
  {
    const StageSample& x = last_sample_;
    text += grouped(x.cycle - stage_first_cycle_) + " cycles in " + format("%.1f s", wall) +
            format("; e %.3f", x.void_ratio) + format(", q %.3g MPa", x.deviatoric * 1e-6) +
            format(", unbalanced %.1e", x.unbalanced);
    if (scene_.effects.breakage)
      text += ", broken " + std::to_string(x.n_broken) + ", cracked " + std::to_string(x.n_cracked);
  }
  else
    text += format("%.1f s", wall);
  std::fprintf(out_, "%s\n", text.c_str());
  std::fflush(out_);
}

void ProgressBar::update(const RunProgress& p)
{
  if (mode_ == Mode::off)
    return;
  const double now = clock_();
  const bool new_stage = !has_last_ || p.stage_number != last_.stage_number;
  if (new_stage)
  {
    if (mode_ == Mode::log)
      log_stage_end();
    stage_start_ = now;
    // The stage starts where the previous one's last sample ended (or, resumed, before this
    // process started), not at its own first report, which comes a check interval later.
    stage_first_cycle_ = p.stage_first_cycle;
  }
  estimate_.update(p, now);
  last_ = p;
  last_.sample = nullptr; // valid during the call only
  has_last_ = true;
  has_sample_ = p.sample != nullptr;
  if (p.sample)
    last_sample_ = *p.sample;
  if (mode_ != Mode::terminal)
    return;
  if (!new_stage && now - last_draw_ < 1.0 / kRedrawsPerSecond)
    return;
  last_draw_ = now;
  std::fprintf(out_, "\r\033[K%s", line(p).c_str());
  std::fflush(out_);
  drawn_ = true;
}

void ProgressBar::finish()
{
  if (mode_ == Mode::log)
    log_stage_end();
  if (mode_ == Mode::terminal && drawn_)
    std::fprintf(out_, "\n");
  drawn_ = false;
  has_last_ = false;
}

} // namespace rubble::io
