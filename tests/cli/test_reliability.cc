// The command line's reliability (issue 13), as a user meets it: every documented element
// runs; what `run` would refuse, `check` refuses first, located, with exit status 2; runs
// that did not do what the scene asked say so; an output folder never mixes two runs.
#include "cli/cli_test_util.h"
#include "rubble/io/checkpoint_file.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace
{
using Result = rubble::testing::CliResult;

using rubble::testing::run_rubble;

/// A fresh temporary folder for one test.
fs::path temp_dir(const std::string& name)
{
  return rubble::testing::fresh_temp_dir("rubble_rel", name);
}

void write(const fs::path& p, const std::string& text)
{
  rubble::testing::write_file(p, text);
}

std::string read(const fs::path& p)
{
  return rubble::testing::read_file(p);
}

const std::string kExamples = RUBBLE_EXAMPLES;
const std::string kBrazilian = kExamples + "/brazilian/sandstone.toml";
const std::string kQuickstart = kExamples + "/quickstart.toml";
const std::string kReduced = kExamples + "/../tests/data/reduced_biaxial.toml";
const std::string kGenerateOnly = kExamples + "/../tests/data/generate_only.toml";
/// A small, fast Brazilian run.
const std::string kSmallSpecimen = " --set crack.target_elements=24 --set specimen.load_step_kn=50 "
                                   "--set output.plots=false";
} // namespace

TEST(Reliability, TriangleElementsRunASpecimen)
{
  const fs::path d = temp_dir("p1");
  for (const char* element : {"p1", "p2"})
    for (const char* mesh : {"structured", "unstructured"})
    {
      const fs::path out = d / (std::string(element) + mesh);
      const Result r = run_rubble("run " + kBrazilian + " --out " + out.string() + kSmallSpecimen +
                                  " --set crack.element=" + element + " --set crack.mesh=" + mesh);
      EXPECT_EQ(r.status, 0) << element << " " << mesh << "\n" << r.output;
      EXPECT_TRUE(fs::exists(out / "summary.json")) << element << " " << mesh;
    }
  fs::remove_all(d);
}

TEST(Reliability, CheckRefusesFirstWhatRunWouldRefuse)
{
  // Each was accepted by `check` and refused (or mishandled) by `run` on main: now `check`
  // refuses it, located at the --set argument, with status 2.
  const std::vector<std::pair<std::string, std::string>> cases{
      {kBrazilian, "specimen.probes_mm=[[0,1e19]]"},
      {kBrazilian, "specimen.disk_rotation_deg=1e19"},
      {kBrazilian, "specimen.diameter_mm=1e-300"},
      {kBrazilian, "specimen.diameter_mm=1e308"},
      {kBrazilian, "specimen.max_load_kn=1.08e9"},
      {kBrazilian, "specimen.load_step_kn=1e-300"},
      {kBrazilian, "specimen.max_load_kn=1e308"},
      {kQuickstart, "particles.grading[0].diameter_mm=1e-300"},
      {kQuickstart, "particles.aspect_ratio_max=9223372036854775807"},
      {kQuickstart, "particles.count=2"},
      {kQuickstart, "stage[3].axial_strain_rate_per_s=1e6"},
      {kQuickstart, "stage[3].axial_strain_rate_per_s=9223372036854775807"},
  };
  const fs::path d = temp_dir("check_first");
  for (const auto& [scene, set] : cases)
  {
    const Result c = run_rubble("check " + scene + " --set '" + set + "'");
    EXPECT_EQ(c.status, 2) << set << "\n" << c.output;
    EXPECT_NE(c.output.find("--set " + set + ": error:"), std::string::npos) << set << "\n"
                                                                             << c.output;
    // `run` refuses it the same way, before creating anything.
    const Result r = run_rubble("run " + scene + " --out " + (d / "out").string() + " --set '" +
                                set + "' --set output.plots=false");
    EXPECT_EQ(r.status, 2) << set << "\n" << r.output;
    EXPECT_TRUE(fs::is_empty(d)) << set;
  }
  fs::remove_all(d);
}

TEST(Reliability, AShearFasterThanTheDenseFlowLimitNamesItsInertialNumber)
{
  const Result r =
      run_rubble("check " + kQuickstart + " --set stage[3].axial_strain_rate_per_s=1e6");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("inertial number I = "), std::string::npos) << r.output;
  // The quickstart's own rate is accepted.
  EXPECT_EQ(run_rubble("check " + kQuickstart).status, 0);
}

TEST(Reliability, AnEmptyOrCommentOnlySceneIsRefused)
{
  const fs::path d = temp_dir("empty");
  write(d / "empty.toml", "");
  write(d / "comments.toml", "# a scene\n\n   # nothing else\n");
  for (const char* name : {"empty.toml", "comments.toml"})
  {
    const Result r = run_rubble("check " + (d / name).string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find((d / name).string() + ":1:1: error: the scene is empty"),
              std::string::npos)
        << r.output;
    const Result run = run_rubble("run " + (d / name).string() + " --out " + (d / "out").string());
    EXPECT_EQ(run.status, 2) << run.output;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
  fs::remove_all(d);
}

TEST(Reliability, ANonEmptyOutIsRefusedAndForceReplacesItAsAWhole)
{
  const fs::path d = temp_dir("nonempty");
  const fs::path out = d / "out";
  fs::create_directories(out);
  write(out / "curves.csv", "a previous run\n");
  const std::string args = "run " + kGenerateOnly + " --out " + out.string() +
                           " --set particles.count=20 --set output.plots=false";
  const Result refused = run_rubble(args);
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("is not empty"), std::string::npos) << refused.output;
  EXPECT_EQ(read(out / "curves.csv"), "a previous run\n");
  EXPECT_FALSE(fs::exists(out / "summary.json"));

  const Result forced = run_rubble(args + " --force");
  ASSERT_EQ(forced.status, 0) << forced.output;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  // The old folder is replaced, not merged: its curves.csv is gone.
  EXPECT_FALSE(fs::exists(out / "curves.csv"));
  // Nothing is left beside it (no staging, no old folder).
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(d))
    entries.push_back(e.path().filename().string());
  EXPECT_EQ(entries, std::vector<std::string>{"out"});

  // An empty folder is fine without --force.
  fs::create_directories(d / "empty");
  EXPECT_EQ(run_rubble("run " + kGenerateOnly + " --out " + (d / "empty").string() +
                       " --set particles.count=20 --set output.plots=false")
                .status,
            0);
  fs::remove_all(d);
}

TEST(Reliability, OutFoldersThatMustNotBeReplacedAreRefusedEvenWithForce)
{
  const fs::path d = temp_dir("dangerous");
  write(d / "scene.toml", "[particles]\ncount = 10\n");
  fs::create_directories(d / "repo" / ".git");
  const std::string scene = (d / "scene.toml").string();
  const std::vector<std::pair<std::string, std::string>> cases{
      {".", "working folder"},
      {"/", "root folder"},
      {d.string(), "holds the scene file"},
      {(d / "repo").string(), "git repository"},
  };
  for (const auto& [out, why] : cases)
  {
    const Result r = run_rubble("run " + scene + " --out " + out + " --force");
    EXPECT_EQ(r.status, 2) << out << "\n" << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << out << "\n" << r.output;
  }
  EXPECT_TRUE(fs::exists(d / "scene.toml"));
  EXPECT_TRUE(fs::exists(d / "repo" / ".git"));
  fs::remove_all(d);
}

namespace
{
/// Runs rubble with `args` in the background, sends `sig` once its staging folder exists,
/// and returns the exit status (-1 if it did not exit normally).
int interrupted_status(const std::vector<std::string>& args, const fs::path& staging_parent,
                       int sig)
{
  const pid_t pid = ::fork();
  if (pid == 0)
  {
    std::vector<char*> argv{const_cast<char*>(RUBBLE_EXE)};
    for (const std::string& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(RUBBLE_EXE, argv.data());
    ::_exit(127);
  }
  // Wait (up to 60 s) for the staging folder, then a little more so that work is under way.
  bool staged = false;
  for (int k = 0; k < 6000 && !staged; ++k)
  {
    for (const auto& e : fs::directory_iterator(staging_parent))
      staged |= e.path().filename().string().find(".partial-") != std::string::npos;
    if (!staged)
      ::usleep(10000);
  }
  EXPECT_TRUE(staged);
  ::usleep(300000);
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
} // namespace

TEST(Reliability, SigintAndSigtermLeaveNoPartialFolder)
{
  const fs::path d = temp_dir("signals");
  for (const auto& [sig, code] : {std::pair{SIGINT, 130}, std::pair{SIGTERM, 143}})
  {
    const fs::path out = d / ("out" + std::to_string(sig));
    const int status = interrupted_status(
        {"run", kReduced, "--out", out.string(), "--set", "output.plots=false"}, d, sig);
    EXPECT_EQ(status, code) << "signal " << sig;
    EXPECT_TRUE(fs::is_empty(d)) << "signal " << sig << ": something was left in " << d;
  }
  fs::remove_all(d);
}

namespace
{
/// Runs rubble with `args`, waits (up to 120 s) for `checkpoint` to appear, and kills the run
/// with SIGKILL at once; true if it was killed (not ended by itself).
bool killed_after_checkpoint(std::vector<std::string> args, const fs::path& checkpoint)
{
  const pid_t pid = ::fork();
  if (pid == 0)
  {
    args.insert(args.begin(), RUBBLE_EXE);
    std::vector<char*> argv;
    for (std::string& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(RUBBLE_EXE, argv.data());
    ::_exit(127);
  }
  for (int k = 0; k < 12000 && !fs::exists(checkpoint); ++k)
    ::usleep(10000);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status);
}
} // namespace

TEST(Reliability, AKilledRunResumesFromItsCheckpointToTheSameResults)
{
  // The reduced BE scene to 1.5 % with a checkpoint every 30 % of the shear: run once
  // through, and once killed (SIGKILL, no clean-up) right after its first checkpoint, then
  // finished by `rubble resume`. The curves and final particles are the same to the byte, and
  // a finished run leaves no checkpoint behind.
  const fs::path d = temp_dir("resume");
  const std::string scene = kExamples + "/../tests/data/reduced_breakage.toml";
  const std::vector<std::string> common = {"--set",
                                           "stage[3].max_axial_strain_percent=1.5",
                                           "--checkpoint-every-percent",
                                           "30",
                                           "--threads",
                                           "1"};
  std::string args = "run " + scene + " --out " + (d / "a").string();
  for (const std::string& a : common)
    args += " " + a;
  const Result whole = run_rubble(args);
  ASSERT_EQ(whole.status, 0) << whole.output;
  EXPECT_FALSE(fs::exists(d / "a.checkpoint.h5"));

  std::vector<std::string> b = {"run", scene, "--out", (d / "b").string()};
  b.insert(b.end(), common.begin(), common.end());
  const fs::path checkpoint = d / "b.checkpoint.h5";
  ASSERT_TRUE(killed_after_checkpoint(b, checkpoint)) << "the run ended before it could be killed";
  ASSERT_TRUE(fs::exists(checkpoint));
  EXPECT_FALSE(fs::exists(d / "b"));

  const Result resumed = run_rubble("resume " + (d / "b").string() + " --threads 2");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming"), std::string::npos) << resumed.output;
  // The killed run's staging folder is gone too: only a, b and nothing beside them.
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_TRUE(e.path().filename() == "a" || e.path().filename() == "b") << e.path();
  EXPECT_EQ(read(d / "a" / "curves.csv"), read(d / "b" / "curves.csv"));
  EXPECT_EQ(read(d / "a" / "particles_final.csv"), read(d / "b" / "particles_final.csv"));
  EXPECT_FALSE(fs::exists(checkpoint));

  // Nothing to resume, and a bad interval: refused before any work.
  const Result none = run_rubble("resume " + (d / "c").string());
  EXPECT_EQ(none.status, 2) << none.output;
  EXPECT_NE(none.output.find("no checkpoint at"), std::string::npos) << none.output;
  const Result bad = run_rubble(args + "0 --checkpoint-every-percent 0");
  EXPECT_EQ(bad.status, 2) << bad.output;
  const Result specimen = run_rubble("run " + kBrazilian + " --out " + (d / "s").string() +
                                     " --checkpoint-every-minutes 1");
  EXPECT_EQ(specimen.status, 2) << specimen.output;
  EXPECT_NE(specimen.output.find("no loading stages to checkpoint"), std::string::npos);
  const Result no_shear = run_rubble("run " + kGenerateOnly + " --out " + (d / "g").string() +
                                     " --checkpoint-every-percent 10");
  EXPECT_EQ(no_shear.status, 2) << no_shear.output;
  EXPECT_FALSE(fs::exists(d / "s") || fs::exists(d / "g"));
  fs::remove_all(d);
}

TEST(Reliability, ARunKilledInItsPreparationResumesFromATimedCheckpoint)
{
  // --checkpoint-every-minutes writes in any stage: the reduced biaxial test (no breakage)
  // killed at its first checkpoint, within the first stages, and resumed, writes the curves
  // of the run that was never interrupted.
  const fs::path d = temp_dir("resume_timed");
  const std::vector<std::string> common = {"--set",     "output.plots=false",
                                           "--set",     "particles.count=60",
                                           "--set",     "stage[3].max_axial_strain_percent=1",
                                           "--threads", "1"};
  std::string args = "run " + kReduced + " --out " + (d / "a").string();
  for (const std::string& a : common)
    args += " " + a;
  const Result whole = run_rubble(args);
  ASSERT_EQ(whole.status, 0) << whole.output;

  std::vector<std::string> b = {
      "run", kReduced, "--out", (d / "b").string(), "--checkpoint-every-minutes", "0.0005"};
  b.insert(b.end(), common.begin(), common.end());
  ASSERT_TRUE(killed_after_checkpoint(b, d / "b.checkpoint.h5"))
      << "the run ended before it could be killed";

  // A state this rubble cannot read (its layout tag altered, as another version's would be)
  // is refused as bad input: exit status 2, located at the checkpoint, kept as it was,
  // nothing written, and no advice to resume it again.
  rubble::io::Checkpoint other =
      rubble::io::read_checkpoint((d / "b.checkpoint.h5").string(), RUBBLE_VERSION);
  const std::string tag = "simulation state ";
  auto at = std::search(other.state.begin(), other.state.end(), tag.begin(), tag.end());
  ASSERT_NE(at, other.state.end()) << "the state starts with no layout tag";
  *(at + static_cast<std::ptrdiff_t>(tag.size())) = '~';
  const fs::path refused = d / "c.checkpoint.h5";
  rubble::io::write_checkpoint(refused.string(), other);
  const Result r = run_rubble("resume " + (d / "c").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("'simulation state ~' where"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(refused.string()), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("rubble resume"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(refused));
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_TRUE((e.path().filename() != "c" && e.path().filename().string().rfind("c.", 0) != 0) ||
                e.path() == refused)
        << e.path();

  const Result resumed = run_rubble("resume " + (d / "b").string());
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(resumed.output.find("from stage 4"), std::string::npos)
      << "the checkpoint was not in a preparation stage: " << resumed.output;
  EXPECT_EQ(read(d / "a" / "curves.csv"), read(d / "b" / "curves.csv"));
  EXPECT_EQ(read(d / "a" / "particles_final.csv"), read(d / "b" / "particles_final.csv"));
  fs::remove_all(d);
}

TEST(Reliability, AStageThatMissesItsTargetIsAWarningAndFailsAStrictRun)
{
  const fs::path d = temp_dir("warnings");
  // 100 cycles cannot take the hydrostatic stage to its pressure.
  const std::string args = "run " + kReduced + " --set particles.count=40 " +
                           "--set stage[2].max_cycles=100 " +
                           "--set stage[3].max_axial_strain_percent=0.2 --set output.plots=false";
  const Result r = run_rubble(args + " --out " + (d / "a").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("warning: stage 3 (hydrostatic 3) stopped at its cycle cap"),
            std::string::npos)
      << r.output;
  const std::string summary = read(d / "a" / "summary.json");
  EXPECT_NE(summary.find("\"warnings\": [\n    \"stage 3 (hydrostatic 3) stopped at its cycle cap"),
            std::string::npos)
      << summary;
  const Result strict = run_rubble(args + " --out " + (d / "b").string() + " --set strict=true");
  EXPECT_EQ(strict.status, 4) << strict.output;
  EXPECT_TRUE(fs::exists(d / "b" / "summary.json")); // the results are written all the same

  // A run without warnings has an empty list and passes a strict run.
  const Result clean =
      run_rubble("run " + kGenerateOnly + " --out " + (d / "c").string() +
                 " --set particles.count=20 --set output.plots=false --set strict=true");
  EXPECT_EQ(clean.status, 0) << clean.output;
  EXPECT_NE(read(d / "c" / "summary.json").find("\"warnings\": []"), std::string::npos);
  fs::remove_all(d);
}

TEST(Reliability, AShearAboveTheQuasiStaticLimitIsAWarning)
{
  const fs::path d = temp_dir("inertial");
  // Reduced biaxial: d_mean ~ 46 mm, 2500 kg/m^3, 1 MPa: I = rate x 2.3e-3 s, so 2 /s gives
  // I ~ 5e-3, above the quasi-static 1e-3 and below the refused 0.1.
  const Result r =
      run_rubble("run " + kReduced + " --out " + (d / "a").string() +
                 " --set particles.count=40 --set stage[3].axial_strain_rate_per_s=2 "
                 "--set stage[3].max_axial_strain_percent=0.5 --set output.plots=false "
                 "--set strict=true");
  EXPECT_EQ(r.status, 4) << r.output;
  EXPECT_NE(r.output.find("above the quasi-static limit 1e-03"), std::string::npos) << r.output;
  EXPECT_NE(read(d / "a" / "summary.json").find("above the quasi-static limit"), std::string::npos);
  fs::remove_all(d);
}

TEST(Reliability, EveryPlotScriptsOutcomeIsRecorded)
{
  const fs::path d = temp_dir("plots");
  // Every plot script fails (the "interpreter" exits 1): each failure is recorded by name.
  const Result r =
      run_rubble("run " + kReduced + " --out " + (d / "a").string() +
                 " --set particles.count=40 --set stage[3].max_axial_strain_percent=0.2 "
                 "--set output.plots=true");
  (void)r;
  const std::string cmd = "RUBBLE_PYTHON=/bin/false " + std::string(RUBBLE_EXE) + " run " +
                          kReduced + " --out " + (d / "b").string() +
                          " --set particles.count=40 --set stage[3].max_axial_strain_percent=0.2"
                          " --set output.plots=true > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string summary = read(d / "b" / "summary.json");
  for (const char* script : {"plot_assembly.py", "plot_biaxial.py", "plot_breakage.py"})
  {
    EXPECT_NE(summary.find(std::string("\"") + script + "\": \"/bin/false " + script + " failed"),
              std::string::npos)
        << script << "\n"
        << summary;
  }
  // With a working interpreter each is "ok".
  const std::string ok = read(d / "a" / "summary.json");
  for (const char* script : {"plot_assembly.py", "plot_biaxial.py", "plot_breakage.py"})
    EXPECT_NE(ok.find(std::string("\"") + script + "\": \"ok\""), std::string::npos)
        << script << "\n"
        << ok;
  fs::remove_all(d);
}

namespace
{
/// Runs rubble with `args` and the resource limit `resource` = `limit` (setrlimit in the child);
/// returns its exit status (-1 if it did not exit normally) and its output (through a pipe, which
/// RLIMIT_FSIZE does not limit). SIGXFSZ is ignored, so that a write past RLIMIT_FSIZE fails
/// (EFBIG) instead of killing the process.
Result run_limited(const std::vector<std::string>& args, int resource, rlim_t limit)
{
  int fds[2];
  Result r;
  if (::pipe(fds) != 0)
    return r;
  const pid_t pid = ::fork();
  if (pid == 0)
  {
    ::close(fds[0]);
    if (::dup2(fds[1], STDOUT_FILENO) < 0 || ::dup2(fds[1], STDERR_FILENO) < 0)
      ::_exit(126);
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit l{limit, limit};
    if (::setrlimit(resource, &l) != 0)
      ::_exit(125);
    std::vector<char*> argv{const_cast<char*>(RUBBLE_EXE)};
    for (const std::string& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(RUBBLE_EXE, argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) > 0;)
    r.output.append(buffer, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// The folders and files in `d`, by name.
std::vector<std::string> entries(const fs::path& d)
{
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(d))
    names.push_back(e.path().filename().string());
  return names;
}
} // namespace

TEST(Reliability, AnErrorAfterTheWorkStartedExits3AndKeepsWhatWasWritten)
{
  // The run is valid; its results cannot all be written (files may not grow past 16 KiB:
  // the first to outgrow it is cut short). That is an error after the work started: exit 3,
  // --out is not created, and the staging folder with what was written is kept and named.
  const fs::path d = temp_dir("exit3");
  const fs::path out = d / "out";
  const Result r =
      run_limited({"run", kReduced, "--out", out.string(), "--set", "particles.count=40", "--set",
                   "stage[3].max_axial_strain_percent=0.2", "--set", "output.plots=false"},
                  RLIMIT_FSIZE, 16 * 1024);
  const std::string& output = r.output;
  EXPECT_EQ(r.status, 3) << output;
  EXPECT_FALSE(fs::exists(out)) << output;
  const std::string staging = out.string() + ".partial-";
  const std::size_t at = output.find("what it wrote is kept in " + staging);
  ASSERT_NE(at, std::string::npos) << output;
  std::vector<std::string> kept;
  for (const std::string& name : entries(d))
    if (name.rfind("out.partial-", 0) == 0)
      kept.push_back(name);
  ASSERT_EQ(kept.size(), 1u) << output;
  EXPECT_NE(output.find(kept[0]), std::string::npos) << output;
  EXPECT_FALSE(fs::is_empty(d / kept[0])) << output;
  EXPECT_NE(output.find("error: "), std::string::npos) << output;
  fs::remove_all(d);
}

TEST(Reliability, ATextFileCutShortIsAnErrorNotATruncatedFile)
{
  // Files may not grow past 4 KiB (as on a disk that fills up): the generation-only scene's
  // particles.csv (250 grains, about 90 KB) is cut short. That is an error after the work
  // started, naming the file: exit 3, and --out is not created. (Before, the stream's failure
  // went unchecked: exit 0, with a truncated particles.csv in --out.)
  const fs::path d = temp_dir("text_cut_short");
  const fs::path out = d / "out";
  const Result r =
      run_limited({"run", kGenerateOnly, "--out", out.string(), "--set", "output.plots=false"},
                  RLIMIT_FSIZE, 4 * 1024);
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_FALSE(fs::exists(out)) << r.output;
  EXPECT_NE(r.output.find("could not write all of"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("particles.csv"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ulimit -f"), std::string::npos) << r.output;
  fs::remove_all(d);
}

TEST(Reliability, AnInternalErrorExits70WithTheSceneSeedAndVersion)
{
  // An exception that is not one of rubble's located errors is an internal error: here
  // std::bad_alloc, the address space being limited to what the program itself needs (1 GiB)
  // while the scene asks for ten million particles (their placement alone needs more).
  const Result r = run_limited(
      {"check", kGenerateOnly, "--set", "particles.count=10000000", "--set", "seed=4242"},
      RLIMIT_AS, rlim_t(1) << 30);
  const std::string& output = r.output;
  EXPECT_EQ(r.status, 70) << output;
  EXPECT_NE(output.find("rubble: internal error: "), std::string::npos) << output;
  EXPECT_NE(output.find("scene " + kGenerateOnly + ", seed 4242"), std::string::npos) << output;
  const std::size_t version = output.find("\n  rubble ");
  ASSERT_NE(version, std::string::npos) << output;
  EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(output[version + 10]))) << output;
}

TEST(Reliability, SigintDuringAPlotEndsThePlotAndLeavesNoPartialFolder)
{
  // The "interpreter" of the plot scripts writes its process id and sleeps: the run is
  // interrupted while it plots. rubble must exit 130, remove its staging folder and end the
  // plot process too (before, it blocked SIGINT in the child and left it running).
  const fs::path d = temp_dir("plotsig");
  const fs::path work = d / "work";
  fs::create_directories(work);
  const fs::path fake = d / "slow_python";
  const fs::path pid_file = d / "plot.pid";
  write(fake, "#!/bin/sh\necho $$ > '" + pid_file.string() + "'\nexec sleep 60\n");
  fs::permissions(fake, fs::perms::owner_all);
  ::setenv("RUBBLE_PYTHON", fake.c_str(), 1);
  const pid_t pid = ::fork();
  if (pid == 0)
  {
    const std::string out = (work / "out").string();
    ::execl(RUBBLE_EXE, RUBBLE_EXE, "run", kGenerateOnly.c_str(), "--out", out.c_str(), "--set",
            "particles.count=20", "--set", "output.plots=true", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::unsetenv("RUBBLE_PYTHON");
  // Wait (up to 60 s) for the plot process to start.
  pid_t plot = 0;
  for (int k = 0; k < 6000 && plot == 0; ++k)
  {
    std::istringstream(read(pid_file)) >> plot;
    if (plot == 0)
      ::usleep(10000);
  }
  ASSERT_GT(plot, 0) << "the plot never started";
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 130) << status;
  EXPECT_TRUE(fs::is_empty(work)) << "something was left in " << work;
  // The plot process is gone: no process, or a zombie that nobody has reaped yet (a child of
  // a PID 1 that does not reap), within 5 s.
  auto alive = [&]
  {
    const std::string stat = read("/proc/" + std::to_string(plot) + "/stat");
    const std::size_t paren = stat.rfind(')');
    return !stat.empty() && paren != std::string::npos && paren + 2 < stat.size() &&
           stat[paren + 2] != 'Z';
  };
  for (int k = 0; k < 500 && alive(); ++k)
    ::usleep(10000);
  EXPECT_FALSE(alive()) << "the plot process " << plot << " outlived the run";
  if (alive())
    ::kill(plot, SIGKILL);
  fs::remove_all(d);
}
