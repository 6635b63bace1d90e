/// The `rubble` command line.
///
///   rubble check SCENE [--set key.path=value]...
///   rubble run SCENE --out DIR [--force] [--set key.path=value]... [--threads N]
///              [--checkpoint-every-percent X] [--checkpoint-every-minutes M]
///   rubble resume DIR [--threads N]
///   rubble help [scene [TABLE]]
///   rubble --version
///
/// Exit status: 0 success; 2 bad input (scene, options), refused before any work; 3 an error
/// after the work started; 4 a `strict = true` run with warnings (results written); 70 an
/// internal error; 130 / 143 interrupted by SIGINT / SIGTERM.

#include "rubble/dem/register.h"
#include "rubble/error.h"
#include "rubble/fem/register.h"
#include "rubble/io/checkpoint_file.h"
#include "rubble/io/install_paths.h"
#include "rubble/io/progress.h"
#include "rubble/io/result_writer.h"
#include "rubble/io/run_summary.h"
#include "rubble/io/scene_reader.h"
#include "rubble/io/specimen_writer.h"
#include "rubble/io/staged_output.h"
#include "rubble/simulation.h"
#include "rubble/state_io.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <sys/ioctl.h>
#include <unistd.h>
#include <vector>

namespace
{
const char* kUsage = R"(rubble - breakage of angular rock particles in 2D (DEM + XFEM)

usage:
  rubble check SCENE [--set key.path=value]...      validate a scene, write nothing
  rubble run SCENE --out DIR [--force] [--set key.path=value]... [--threads N]
             [--checkpoint-every-percent X] [--checkpoint-every-minutes M]
                                                    run a scene, results into DIR
  rubble resume DIR [--threads N]                   finish a run from its last checkpoint
  rubble help [scene [TABLE]]                       this text, or the scene keys (of TABLE)
  rubble --version                                  versions of rubble and its backends

--set overrides any scene key, e.g. --set dem.engine=box2d, --set seed=7,
      --set stage[2].confining_pressure_mpa=2 (arrays count from 0). The value is TOML;
      a bare word is a string.
--threads N: worker threads of the breakage rounds and of DEM stepping (default: all
      cores; stepping falls back to one thread while that is faster, e.g. on busy cores).
      The results do not depend on it.
--force: replace a non-empty DIR as a whole (without it, run refuses one). DIR may not be
      /, the working folder or a parent of it, a folder holding the scene or a git repository.
--checkpoint-every-percent X: during each biaxial shear, write the run's state to
      DIR.checkpoint.h5 every X % of its axial strain (replaced each time, removed when the
      run ends well). If the run is killed, `rubble resume DIR` finishes it from there, with
      the results of an uninterrupted run.
--checkpoint-every-minutes M: the same every M minutes of wall time, in any stage.
Exit status: 0 success; 2 bad input, refused before any work; 3 an error after the work
      started; 4 a strict = true run with warnings (results written); 70 internal error;
      130 / 143 interrupted (SIGINT / SIGTERM; nothing is written under DIR).
)";

struct Options
{
  std::string command;
  std::string scene;
  std::string out;
  std::vector<std::string> overrides;
  std::string topic;
  std::string table;               ///< rubble help scene TABLE
  int threads = 0;                 ///< 0: all hardware threads
  bool force = false;              ///< --force: replace a non-empty --out
  double checkpoint_percent = 0.0; ///< --checkpoint-every-percent; 0: none
  double checkpoint_minutes = 0.0; ///< --checkpoint-every-minutes; 0: none
};

/// Set once a run has started work (after every check): errors then exit with 3.
bool g_started = false;
/// For an internal error's report.
std::string g_scene_file;
std::uint64_t g_seed = 0;
bool g_seed_known = false;

Options parse(int argc, char** argv)
{
  using rubble::Error;
  Options o;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty())
    throw Error("no command given", "run `rubble help`", "rubble");
  o.command = args[0];
  for (std::size_t i = 1; i < args.size(); ++i)
  {
    const std::string& a = args[i];
    auto value = [&](const std::string& flag)
    {
      if (i + 1 >= args.size())
        throw Error(flag + " needs a value", "write " + flag + " VALUE", "rubble " + o.command);
      return args[++i];
    };
    // A checkpoint interval: a number in (0, max].
    auto interval = [&](const std::string& flag, double max, const char* range, const char* hint)
    {
      const std::string v = value(flag);
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(x > 0.0 && x <= max))
        throw Error(flag + " must be a number " + range + ", not '" + v + "'", hint,
                    "rubble " + o.command);
      return x;
    };
    if (a == "--set")
      o.overrides.push_back(value("--set"));
    else if (a.rfind("--set=", 0) == 0)
      o.overrides.push_back(a.substr(6));
    else if (a == "--out")
      o.out = value("--out");
    else if (a.rfind("--out=", 0) == 0)
      o.out = a.substr(6);
    else if (a == "--force")
      o.force = true;
    else if (a == "--threads")
    {
      const std::string v = value("--threads");
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n < 1 || n > 1024)
        throw Error("--threads must be a whole number from 1 to 1024, not '" + v + "'",
                    "write --threads 2, or leave it out to use every core", "rubble " + o.command);
      o.threads = static_cast<int>(n);
    }
    else if (a == "--checkpoint-every-percent")
      o.checkpoint_percent = interval(a, 100.0, "in (0, 100]",
                                      "write --checkpoint-every-percent 10 for a checkpoint every "
                                      "10 % of the shear");
    else if (a == "--checkpoint-every-minutes")
      o.checkpoint_minutes = interval(a, 1e6, "above 0",
                                      "write --checkpoint-every-minutes 30 for a checkpoint every "
                                      "half hour");
    else if (!a.empty() && a[0] == '-')
      throw Error("unknown option '" + a + "'", "see `rubble help`", "rubble " + o.command);
    else if (o.command == "help" && o.topic.empty())
      o.topic = a;
    else if (o.command == "help" && o.topic == "scene" && o.table.empty())
      o.table = a;
    else if (o.scene.empty() && o.command != "help")
      o.scene = a;
    else
      throw Error("unexpected argument '" + a + "'", "see `rubble help`", "rubble " + o.command);
  }
  return o;
}

/// Columns for `rubble help scene`: the terminal's, $COLUMNS, or 80.
int help_width()
{
  winsize w{};
  if (::isatty(STDOUT_FILENO) == 1 && ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0)
    return w.ws_col;
  const char* columns = std::getenv("COLUMNS");
  return columns && std::atoi(columns) > 0 ? std::atoi(columns) : 80;
}

rubble::BackendRegistry builtin_backends()
{
  rubble::BackendRegistry registry;
  rubble::dem::register_engines(registry);
  rubble::fem::register_solvers(registry);
  return registry;
}

int check(const Options& o)
{
  rubble::require(!o.scene.empty(), "no scene file given", "write rubble check SCENE.toml",
                  "rubble check");
  g_scene_file = o.scene;
  const rubble::SceneDef scene = rubble::io::read_scene_file(o.scene, o.overrides);
  g_seed = scene.seed;
  g_seed_known = true;
  const rubble::BackendRegistry registry = builtin_backends();
  rubble::Simulation(scene, registry).check();
  if (scene.specimen)
  {
    std::printf("%s: ok (specimen test, crack solver %s)\n", o.scene.c_str(),
                scene.crack.solver.c_str());
    return 0;
  }
  std::printf(
      "%s: ok (%zu material(s), %s, %zu stage(s))\n", o.scene.c_str(), scene.materials.size(),
      scene.particles.source == rubble::ParticleSource::generator
          ? (std::to_string(scene.particles.count) + " generated particles").c_str()
          : (std::to_string(scene.particles.explicit_particles.size()) + " explicit particles")
                .c_str(),
      scene.stages.size());
  return 0;
}

/// The text of the scene file (kept in a checkpoint, so that a resume reads the same scene).
std::string file_text(const std::string& path)
{
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// What run and resume share: the stages (from the scene or from a checkpoint's state), the
/// writers, the exit status. `resume_from`: a checkpoint, or null.
int run_simulation(const Options& o, const std::string& scene_path, const std::string& scene_text,
                   const rubble::SceneDef& scene, const rubble::io::Checkpoint* resume_from)
{
  const rubble::BackendRegistry registry = builtin_backends();
  rubble::Simulation simulation(scene, registry, o.threads);
  simulation.check();
  const std::string checkpoint = rubble::io::checkpoint_path(o.out);
  const double every = resume_from ? resume_from->every_percent : o.checkpoint_percent;
  const double minutes = resume_from ? resume_from->every_minutes : o.checkpoint_minutes;
  if (every > 0.0 || minutes > 0.0)
  {
    // Every `every` % of each shear's axial strain, counted from the stage's start, and
    // every `minutes` of wall time in any stage.
    auto next = std::make_shared<std::pair<int, double>>(0, 0.0); // stage, next fraction
    if (resume_from && every > 0.0)
    {
      // As the interrupted run had it: the first multiple of the interval past the
      // checkpoint's strain.
      const double f =
          resume_from->axial_strain /
          scene.stages[static_cast<std::size_t>(resume_from->stage_number - 1)].max_axial_strain;
      *next = {resume_from->stage_number, every / 100.0};
      while (next->second <= f)
        next->second += every / 100.0;
    }
    auto last =
        std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    simulation.set_check_hook(
        [&, next, last](const rubble::RunProgress& p)
        {
          if (!p.sample)
            return;
          const rubble::StageDef& st = scene.stages[static_cast<std::size_t>(p.stage_number - 1)];
          bool now = false;
          if (every > 0.0 && st.type == rubble::StageType::biaxial_shear)
          {
            if (next->first != p.stage_number)
              *next = {p.stage_number, every / 100.0};
            const double f = p.sample->axial_strain / st.max_axial_strain;
            if (f >= next->second)
            {
              now = true;
              while (next->second <= f)
                next->second += every / 100.0;
            }
          }
          const auto t = std::chrono::steady_clock::now();
          if (minutes > 0.0 && std::chrono::duration<double>(t - *last).count() >= 60.0 * minutes)
            now = true;
          if (!now)
            return;
          *last = t;
          rubble::StateWriter w;
          simulation.write_state(w);
          rubble::io::Checkpoint c;
          c.version = RUBBLE_VERSION;
          c.scene_path = scene_path;
          c.scene_text = scene_text;
          c.overrides = resume_from ? resume_from->overrides : o.overrides;
          c.every_percent = every;
          c.every_minutes = minutes;
          c.stage_number = p.stage_number;
          c.axial_strain = p.sample->axial_strain;
          c.cycle = p.sample->cycle;
          c.state = w.bytes();
          rubble::io::write_checkpoint(checkpoint, c);
        });
  }

  // Everything is written to a staging folder and put in the place of --out only at the end.
  rubble::io::StagedOutput out(o.out, scene_path, o.force);
  g_started = true;
  std::vector<std::string> warnings;
  bool restored = false; // resume: the checkpoint's state has been read
  try
  {
    rubble::io::ProgressBar bar(scene);
    auto progress = [&](const rubble::RunProgress& p) { bar.update(p); };
    rubble::RunReport report;
    if (resume_from)
    {
      rubble::StateReader in(resume_from->state);
      simulation.start_from(in, progress);
      restored = true;
      while (!simulation.stages_done())
        simulation.run_stage(progress);
      report = simulation.finish();
    }
    else
      report = simulation.run(progress);
    bar.finish();
    for (const std::string& w : report.warnings)
      std::fprintf(stderr, "rubble: warning: %s\n", w.c_str());
    const std::vector<std::string>& overrides = resume_from ? resume_from->overrides : o.overrides;
    if (report.specimen)
      warnings = rubble::io::write_specimen_results(scene, report, {scene_path, overrides}, out);
    else
      warnings = rubble::io::write_results(scene, report, {scene_path, overrides}, out);
    out.commit();
    std::error_code ec;
    std::filesystem::remove(checkpoint, ec); // the run is complete: its results replace it
    std::fputs(rubble::io::key_results(scene, report, o.out).c_str(), stdout);
  }
  catch (const rubble::Error& e)
  {
    // A state this rubble cannot read is bad input, as a checkpoint of another version is:
    // resuming again would refuse again.
    if (resume_from && !restored)
      throw e.where() == "checkpoint" ? e.located_at(checkpoint) : e;
    const std::string kept = out.keep();
    std::fprintf(
        stderr, "%s\nrubble: the run failed after it started; %s%s\n", e.what(),
        kept.empty() ? ("nothing was written under " + o.out).c_str()
                     : ("what it wrote is kept in " + kept).c_str(),
        std::filesystem::exists(checkpoint)
            ? ("; its last checkpoint is " + checkpoint + " (rubble resume " + o.out + ")").c_str()
            : "");
    return 3;
  }
  if (scene.strict && !warnings.empty())
  {
    std::fprintf(stderr,
                 "rubble: strict = true and the run has %zu warning(s) (summary.json "
                 "\"warnings\"): exit status 4\n",
                 warnings.size());
    return 4;
  }
  return 0;
}

int run(const Options& o)
{
  rubble::require(!o.scene.empty(), "no scene file given", "write rubble run SCENE.toml --out DIR",
                  "rubble run");
  rubble::require(!o.out.empty(), "no output folder given", "add --out DIR", "rubble run");
  g_scene_file = o.scene;
  rubble::io::check_output_folder(o.out, o.scene, o.force);
  const rubble::SceneDef scene = rubble::io::read_scene_file(o.scene, o.overrides);
  g_seed = scene.seed;
  g_seed_known = true;
  if (o.checkpoint_percent > 0.0 || o.checkpoint_minutes > 0.0)
    rubble::require(scene.dem.engine == "polygon",
                    "checkpoints need the polygon DEM engine (Box2D's contact state cannot be "
                    "written)",
                    "leave dem.engine at \"polygon\", or run without checkpoints",
                    o.checkpoint_percent > 0.0 ? "--checkpoint-every-percent"
                                               : "--checkpoint-every-minutes");
  rubble::require(!(scene.specimen && (o.checkpoint_percent > 0.0 || o.checkpoint_minutes > 0.0)),
                  "a specimen scene has no loading stages to checkpoint",
                  "run it without --checkpoint-every-...", "rubble run");
  const bool shears =
      std::any_of(scene.stages.begin(), scene.stages.end(),
                  [](const auto& st) { return st.type == rubble::StageType::biaxial_shear; });
  rubble::require(o.checkpoint_percent == 0.0 || shears,
                  "--checkpoint-every-percent counts in a biaxial shear's axial strain, and the "
                  "scene has no biaxial_shear stage",
                  "use --checkpoint-every-minutes M instead", "--checkpoint-every-percent");
  return run_simulation(o, o.scene, file_text(o.scene), scene, nullptr);
}

int resume(Options o)
{
  rubble::require(!o.scene.empty(), "no run folder given",
                  "write rubble resume DIR (the run's --out)", "rubble resume");
  rubble::require(o.overrides.empty() && o.checkpoint_percent == 0.0 &&
                      o.checkpoint_minutes == 0.0 && !o.force,
                  "resume takes no --set, --force or --checkpoint-every-...: the run goes on as "
                  "it was started",
                  "write rubble resume DIR [--threads N]", "rubble resume");
  o.out = o.scene;
  const rubble::io::Checkpoint c =
      rubble::io::read_checkpoint(rubble::io::checkpoint_path(o.out), RUBBLE_VERSION);
  g_scene_file = c.scene_path;
  rubble::io::check_output_folder(o.out, c.scene_path, false);
  const rubble::SceneDef scene =
      rubble::io::read_scene_string(c.scene_text, c.scene_path, c.overrides);
  g_seed = scene.seed;
  g_seed_known = true;
  // A run killed with SIGKILL could not remove its staging folder, OUT.partial-PID: those of
  // processes that no longer exist go now (a live one is another run's, and stays).
  {
    namespace fs = std::filesystem;
    const fs::path out_path = fs::absolute(fs::path(o.out)).lexically_normal();
    const std::string prefix = out_path.filename().string() + ".partial-";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out_path.parent_path(), ec))
    {
      const std::string name = e.path().filename().string();
      if (name.rfind(prefix, 0) != 0 || !e.is_directory())
        continue;
      const std::string digits = name.substr(prefix.size());
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
        continue;
      const long pid = std::strtol(digits.c_str(), nullptr, 10);
      if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      {
        fs::remove_all(e.path(), ec);
        std::fprintf(stderr, "rubble: removed %s, the staging folder of the killed run\n",
                     e.path().c_str());
      }
    }
  }
  std::fprintf(stderr, "rubble: resuming %s from stage %d at %.3g %% axial strain (cycle %lld)\n",
               c.scene_path.c_str(), c.stage_number, 100.0 * c.axial_strain,
               static_cast<long long>(c.cycle));
  return run_simulation(o, c.scene_path, c.scene_text, scene, &c);
}
} // namespace

int main(int argc, char** argv)
{
  rubble::io::handle_termination_signals();
  try
  {
    const Options o = parse(argc, argv);
    if (o.command == "check")
      return check(o);
    if (o.command == "run")
      return run(o);
    if (o.command == "resume")
      return resume(o);
    if (o.command == "help" || o.command == "--help" || o.command == "-h")
    {
      if (o.topic == "scene")
        std::cout << rubble::io::scene_reference(help_width(), o.table);
      else if (o.topic.empty())
        std::cout << kUsage;
      else
        throw rubble::Error("no help on '" + o.topic + "'", "try `rubble help scene`",
                            "rubble help");
      return 0;
    }
    if (o.command == "--version" || o.command == "version")
    {
      std::printf("rubble %s (deal.II %s, Box2D %s)\n", RUBBLE_VERSION,
                  rubble::fem::deal_ii_version().c_str(), rubble::dem::box2d_version().c_str());
      const std::string plots = rubble::io::plots_dir();
      std::printf("plot scripts: %s\n", plots.empty() ? "not found" : plots.c_str());
      return 0;
    }
    throw rubble::Error("unknown command '" + o.command + "'",
                        "the commands are check, run, resume, help; see `rubble help`", "rubble");
  }
  catch (const rubble::Error& e)
  {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr,
                 "rubble: internal error: %s\n  rubble %s, scene %s, seed %s\n  please report "
                 "it with the scene and these lines\n",
                 e.what(), RUBBLE_VERSION, g_scene_file.empty() ? "(none)" : g_scene_file.c_str(),
                 g_seed_known ? std::to_string(g_seed).c_str() : "(not read)");
    return 70;
  }
}
