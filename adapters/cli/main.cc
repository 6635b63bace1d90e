/// The `rubble` command line.
///
///   rubble check SCENE [--set key.path=value]...
///   rubble run SCENE --out DIR [--force] [--set key.path=value]... [--threads N]
///   rubble help [scene [TABLE]]
///   rubble --version
///
/// Exit status: 0 success; 2 bad input (scene, options), refused before any work; 3 an error
/// after the work started; 4 a `strict = true` run with warnings (results written); 70 an
/// internal error; 130 / 143 interrupted by SIGINT / SIGTERM.

#include "rubble/dem/register.h"
#include "rubble/error.h"
#include "rubble/fem/register.h"
#include "rubble/io/install_paths.h"
#include "rubble/io/progress.h"
#include "rubble/io/result_writer.h"
#include "rubble/io/run_summary.h"
#include "rubble/io/scene_reader.h"
#include "rubble/io/specimen_writer.h"
#include "rubble/io/staged_output.h"
#include "rubble/simulation.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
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
                                                    run a scene, results into DIR
  rubble help [scene [TABLE]]                       this text, or the scene keys (of TABLE)
  rubble --version                                  versions of rubble and its backends

--set overrides any scene key, e.g. --set dem.engine=box2d, --set seed=7,
      --set stage[2].confining_pressure_mpa=2 (arrays count from 0). The value is TOML;
      a bare word is a string.
--threads N: worker threads of the breakage rounds (default: all cores). The results
      do not depend on it.
--force: replace a non-empty DIR as a whole (without it, run refuses one). DIR may not be
      /, the working folder or a parent of it, a folder holding the scene or a git repository.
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
  std::string table;  ///< rubble help scene TABLE
  int threads = 0;    ///< 0: all hardware threads
  bool force = false; ///< --force: replace a non-empty --out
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
  const rubble::BackendRegistry registry = builtin_backends();
  rubble::Simulation simulation(scene, registry, o.threads);
  simulation.check();

  // Everything is written to a staging folder and put in the place of --out only at the end.
  rubble::io::StagedOutput out(o.out, o.scene, o.force);
  g_started = true;
  std::vector<std::string> warnings;
  try
  {
    rubble::io::ProgressBar bar(scene);
    const rubble::RunReport report =
        simulation.run([&](const rubble::RunProgress& p) { bar.update(p); });
    bar.finish();
    for (const std::string& w : report.warnings)
      std::fprintf(stderr, "rubble: warning: %s\n", w.c_str());
    if (report.specimen)
      warnings = rubble::io::write_specimen_results(scene, report, {o.scene, o.overrides}, out);
    else
      warnings = rubble::io::write_results(scene, report, {o.scene, o.overrides}, out);
    out.commit();
    std::fputs(rubble::io::key_results(scene, report, o.out).c_str(), stdout);
  }
  catch (const rubble::Error& e)
  {
    const std::string kept = out.keep();
    std::fprintf(stderr, "%s\nrubble: the run failed after it started; %s\n", e.what(),
                 kept.empty() ? ("nothing was written under " + o.out).c_str()
                              : ("what it wrote is kept in " + kept).c_str());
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
                        "the commands are check, run, help; see `rubble help`", "rubble");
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
