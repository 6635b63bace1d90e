// Run feedback: the progress line and its whole-run estimate (scripted, with a fake clock),
// the same line as a terminal shows it (the rubble command in a pseudo-terminal, through
// `script`), the per-stage log lines without a terminal, and the key results at the end.
#include "rubble/io/progress.h"
#include "rubble/io/scene_reader.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <gtest/gtest.h>
#include <regex>
#include <string>
#include <sys/wait.h>

using namespace rubble;
namespace fs = std::filesystem;

namespace
{
/// An update may raise the shown estimate by at most this factor (1), plus one second for
/// the rounding of the "m:ss" text. Reason: the issue's bound for "never runs backwards by
/// more than noise"; the estimator itself allows 5 %/s at 4 redraws a second.
constexpr double kMaxRise = 1.2;

SceneDef quickstart()
{
  return io::read_scene_file(std::string(RUBBLE_EXAMPLES) + "/quickstart.toml", {});
}

/// A scripted run of the quickstart's four stages at `rate` cycles per wall second, the
/// shear slowing to a third of it halfway (breakage rounds): calls `on` with each report,
/// every 25 cycles, and the wall time (s). Returns the wall time of the whole run.
template <class Fn>
double scripted_run(const SceneDef& scene, double rate, Fn&& on)
{
  const double dt = 2e-6; // s
  StageSample x;
  double now = 0.0;
  std::int64_t cycle = 0, first = 0;
  auto step = [&](int stage, double fraction, double cycles_per_second)
  {
    if (stage != x.stage)
      first = cycle;
    x.stage = stage;
    x.cycle = cycle;
    on(RunProgress{scene.stages[static_cast<std::size_t>(stage)].name, stage + 1,
                   static_cast<int>(scene.stages.size()), fraction, &x, dt, first},
       now);
    cycle += 25;
    now += 25.0 / cycles_per_second;
  };
  // Compaction from e = 0.9 to its target at its strain rate: e follows the areal strain.
  const StageDef& c = scene.stages[0];
  x.void_ratio = 0.9;
  while (x.void_ratio > c.target_void_ratio)
  {
    step(0, (0.9 - x.void_ratio) / (0.9 - c.target_void_ratio), rate);
    x.void_ratio = (1.0 + x.void_ratio) * std::exp(-2.0 * c.strain_rate * 25 * dt) - 1.0;
  }
  // Relax: the unbalanced force ratio falls by a decade every 2,000 cycles, noisily.
  x.unbalanced = 0.1;
  for (int k = 0; x.unbalanced > scene.stages[1].unbalanced_force_ratio; ++k)
  {
    step(1, 0.0, rate);
    x.unbalanced = 0.1 * std::pow(10.0, -k * 25 / 2000.0) * (1.0 + 0.5 * std::sin(k));
  }
  for (int k = 0; k < 3000 / 25; ++k)
    step(2, k / 120.0, rate);
  const StageDef& s = scene.stages[3];
  x.axial_strain = 0.0;
  while (x.axial_strain < s.max_axial_strain)
  {
    step(3, x.axial_strain / s.max_axial_strain,
         x.axial_strain < 0.5 * s.max_axial_strain ? rate : rate / 3.0);
    x.axial_strain = -std::expm1(std::log1p(-x.axial_strain) - s.axial_strain_rate * 25 * dt);
  }
  return now;
}
} // namespace

TEST(Progress, WholeRunEstimateNeverJumpsUpAndEndsRight)
{
  const SceneDef scene = quickstart();
  io::RunEstimate estimate(scene);
  double last_shown = -1.0, last_time = -1e9;
  int updates = 0, rises = 0;
  std::vector<std::pair<double, double>> shown; // (wall time, estimate)
  const double total = scripted_run(scene, 10000.0,
                                    [&](const RunProgress& p, double now)
                                    {
                                      estimate.update(p, now);
                                      if (now - last_time < 0.25) // a redraw every 0.25 s
                                        return;
                                      last_time = now;
                                      const double e = estimate.seconds_left();
                                      if (e < 0.0)
                                        return;
                                      if (last_shown >= 0.0)
                                      {
                                        ++updates;
                                        EXPECT_LE(e, kMaxRise * last_shown + 1.0)
                                            << "at " << now << " s";
                                        rises += e > last_shown;
                                      }
                                      last_shown = e;
                                      shown.push_back({now, e});
                                    });
  ASSERT_GT(updates, 100);
  EXPECT_GT(rises, 0) << "the slow-down must show in the estimate";
  // In the last quarter of the run, the estimate is within 25 % of the real time left
  // (plus a second): by then it has seen the slow shear.
  for (const auto& [now, e] : shown)
  {
    if (now > 0.75 * total)
    {
      EXPECT_NEAR(e, total - now, 0.25 * (total - now) + 1.0) << "at " << now << " s";
    }
  }
  EXPECT_NEAR(estimate.run_fraction(), 1.0, 0.01);
}

TEST(Progress, LineShowsStageCyclesStateAndEstimateWithinTheWidth)
{
  const SceneDef scene = quickstart();
  double t = 0.0;
  io::ProgressBar bar(scene, stdout, io::ProgressBar::Mode::off, 200, [&] { return t; });
  StageSample x;
  x.stage = 3;
  x.cycle = 12345;
  x.void_ratio = 0.231;
  x.deviatoric = 5.12e6;
  x.unbalanced = 3.1e-3;
  x.n_broken = 4;
  x.n_cracked = 87;
  const RunProgress p{"biaxial_shear 4", 4, 4, 0.62, &x, 2e-6};
  const std::string line = bar.line(p);
  for (const char* part : {"stage 4/4 biaxial_shear", "12,345 cycles", "e 0.231", "q 5.12 MPa",
                           "unbalanced 3.1e-03", "broken 4, cracked 87"})
    EXPECT_NE(line.find(part), std::string::npos) << part << " not in: " << line;
  io::ProgressBar narrow(scene, stdout, io::ProgressBar::Mode::off, 40, [&] { return t; });
  EXPECT_LE(narrow.line(p).size(), 39u);
  EXPECT_NE(narrow.line(p).find("stage 4/4"), std::string::npos);
}

TEST(Progress, AStageResumedFromACheckpointCountsItsCyclesFromItsStart)
{
  // A run resumed in the middle of its hydrostatic stage: this process sees that stage from
  // its middle on, the report telling it where the stage began. Its log line gives the
  // stage's cycles as the uninterrupted run's does, not the cycles since the run began.
  const SceneDef scene = quickstart();
  const auto log_of = [&](std::int64_t resume_cycle)
  {
    std::FILE* f = std::tmpfile();
    double t = 0.0;
    {
      io::ProgressBar bar(scene, f, io::ProgressBar::Mode::log, 200, [&] { return t; });
      scripted_run(scene, 10000.0,
                   [&](const RunProgress& p, double now)
                   {
                     t = now;
                     if (p.sample && p.sample->cycle >= resume_cycle)
                       bar.update(p);
                   });
    }
    std::rewind(f);
    std::string text;
    for (int c; (c = std::fgetc(f)) != EOF;)
      text.push_back(static_cast<char>(c));
    std::fclose(f);
    return text;
  };
  const auto cycles_of = [](const std::string& text, const std::string& tag)
  {
    const std::size_t at = text.find(tag);
    return at == std::string::npos ? std::string("(no line)")
                                   : text.substr(at, text.find(" cycles", at) - at);
  };
  const std::string whole = log_of(0);
  // The scripted hydrostatic stage is 3000 cycles; resume 1000 cycles into it.
  std::int64_t hydro_first = -1;
  scripted_run(scene, 10000.0,
               [&](const RunProgress& p, double)
               {
                 if (p.stage_number == 3 && hydro_first < 0)
                   hydro_first = p.stage_first_cycle;
               });
  ASSERT_GT(hydro_first, 0);
  const std::string resumed = log_of(hydro_first + 1000);
  const std::string tag = "rubble: stage 3/4 hydrostatic";
  EXPECT_NE(whole.find(tag), std::string::npos) << whole;
  EXPECT_EQ(cycles_of(resumed, tag), cycles_of(whole, tag)) << resumed;
  EXPECT_EQ(resumed.find("stage 1/4"), std::string::npos) << "stages before the resume";
}

namespace
{
struct Output
{
  int status = -1;
  std::string text;
};

Output shell(const std::string& command)
{
  Output r;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p)
    return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0)
    r.text.append(buf.data(), n);
  const int s = ::pclose(p);
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return r;
}

std::string run_command(const fs::path& out)
{
  return std::string(RUBBLE_EXE) + " run " + RUBBLE_SOURCE + "/tests/data/reduced_biaxial.toml" +
         " --out " + out.string() + " --set stage[3].max_axial_strain_percent=3" +
         " --set output.polygons=false";
}
} // namespace

TEST(Progress, TerminalShowsStagesAndAnEstimateThatDoesNotJump)
{
  const fs::path out = fs::temp_directory_path() / "rubble_test_progress_tty";
  fs::remove_all(out);
  // `script` gives the command a pseudo-terminal, so rubble draws its progress line.
  const Output r = shell("COLUMNS=160 script -qfec \"" + run_command(out) + "\" /dev/null");
  ASSERT_EQ(r.status, 0) << r.text;
  for (const char* part : {"stage 1/4", "stage 2/4", "stage 3/4", "stage 4/4", "left", "cycles",
                           "phi_max", "q_peak", "e at the start of shear", "results in"})
    EXPECT_NE(r.text.find(part), std::string::npos) << part << " not in:\n" << r.text;
  // Every redraw of the line, in order: its estimate never rises by more than kMaxRise.
  const std::regex left(R"((\d+):(\d\d) left)");
  double last = -1.0;
  int draws = 0;
  for (auto it = std::sregex_iterator(r.text.begin(), r.text.end(), left);
       it != std::sregex_iterator(); ++it, ++draws)
  {
    const double e = std::stod((*it)[1]) * 60 + std::stod((*it)[2]);
    if (last >= 0.0)
    {
      EXPECT_LE(e, kMaxRise * last + 1.0) << "draw " << draws << ": " << last << " s -> " << e;
    }
    last = e;
  }
  EXPECT_GT(draws, 2);
  fs::remove_all(out);
}

TEST(Progress, WithoutATerminalOneLinePerStage)
{
  const fs::path out = fs::temp_directory_path() / "rubble_test_progress_log";
  fs::remove_all(out);
  const Output r = shell(run_command(out) + " 2>&1 </dev/null | cat");
  ASSERT_EQ(r.status, 0) << r.text;
  EXPECT_EQ(r.text.find('\r'), std::string::npos) << "no redrawn line without a terminal";
  for (int k = 1; k <= 4; ++k)
  {
    const std::string tag = "rubble: stage " + std::to_string(k) + "/4 ";
    const std::size_t first = r.text.find(tag);
    EXPECT_NE(first, std::string::npos) << tag << "not in:\n" << r.text;
    EXPECT_EQ(r.text.find(tag, first + 1), std::string::npos) << "two lines for " << tag;
  }
  fs::remove_all(out);
}
