#include "rubble/io/staged_output.h"

#include "rubble/error.h"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <pthread.h>
#include <spawn.h>
#include <sys/wait.h>
#include <system_error>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace fs = std::filesystem;

namespace rubble::io
{
namespace
{
/// The staging folder a signal must remove ("" if none), and the lock that makes a commit
/// and a signal's clean-up exclusive.
std::mutex g_signal_mutex;
std::string g_staging;
/// The child that run_child waits for (0: none), which a signal must end.
pid_t g_child = 0;

/// Ends `pid` (SIGTERM; SIGKILL if it is still there after 2 s) and reaps it.
void end_child(pid_t pid)
{
  ::kill(pid, SIGTERM);
  for (int k = 0; k < 200; ++k)
  {
    const pid_t r = ::waitpid(pid, nullptr, WNOHANG);
    if (r == pid || (r < 0 && errno == ECHILD))
      return;
    ::usleep(10000);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

/// True if `a` is `b` or one of its parents (both canonical).
bool contains(const fs::path& a, const fs::path& b)
{
  auto ia = a.begin(), ib = b.begin();
  for (; ia != a.end() && !ia->empty(); ++ia, ++ib)
    if (ib == b.end() || *ia != *ib)
      return false;
  return true;
}

fs::path canonical_or_weak(const fs::path& p)
{
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec)
    return fs::absolute(p).lexically_normal();
  // weakly_canonical keeps a trailing separator as an empty last element: drop it.
  return c.has_filename() ? c : c.parent_path();
}
} // namespace

void check_output_folder(const std::string& out_dir, const std::string& scene_file, bool force)
{
  require(!out_dir.empty(), "the output folder is empty", "pass --out DIR", "--out");
  const std::string fix = "choose a new folder for --out, e.g. --out out/run1";
  const fs::path out = canonical_or_weak(out_dir);
  std::error_code ec;
  if (out == out.root_path())
    throw Error("--out '" + out_dir + "' is the root folder", fix, "--out");
  if (contains(out, canonical_or_weak(fs::current_path(ec))))
    throw Error("--out '" + out_dir + "' is the working folder or one of its parents", fix,
                "--out");
  if (const char* home = std::getenv("HOME"); home && *home && out == canonical_or_weak(home))
    throw Error("--out '" + out_dir + "' is the home folder", fix, "--out");
  if (!scene_file.empty() && contains(out, canonical_or_weak(scene_file)))
    throw Error("--out '" + out_dir + "' holds the scene file '" + scene_file + "'", fix, "--out");
  if (!fs::exists(out, ec))
    return;
  if (!fs::is_directory(out, ec))
    throw Error("'" + out_dir + "' exists and is not a folder", fix, "--out");
  if (fs::exists(out / ".git", ec))
    throw Error("--out '" + out_dir + "' holds a git repository", fix, "--out");
  if (!force && !fs::is_empty(out, ec))
    throw Error("--out '" + out_dir +
                    "' is not empty: a run never mixes its files with "
                    "another's",
                "choose a new folder, or add --force to replace this one as a whole", "--out");
}

StagedOutput::StagedOutput(std::string out_dir, const std::string& scene_file, bool force)
    : out_(std::move(out_dir))
{
  check_output_folder(out_, scene_file, force);
  while (out_.size() > 1 && out_.back() == '/')
    out_.pop_back();
  staging_ = out_ + ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(staging_, ec);
  {
    const std::lock_guard<std::mutex> lock(g_signal_mutex);
    fs::create_directories(staging_, ec);
    if (!ec)
      g_staging = staging_;
  }
  if (ec)
    throw Error("cannot create '" + staging_ + "': " + ec.message(),
                "check that the parent of --out exists and is writable", "--out");
}

StagedOutput::~StagedOutput()
{
  const std::lock_guard<std::mutex> lock(g_signal_mutex);
  if (g_staging == staging_)
    g_staging.clear();
  std::error_code ec;
  if (!kept_)
    fs::remove_all(staging_, ec);
}

std::string StagedOutput::path(const std::string& file_name) const
{
  return (fs::path(staging_) / file_name).string();
}

std::string StagedOutput::keep()
{
  std::error_code ec;
  if (fs::is_empty(staging_, ec) || ec)
    return {};
  kept_ = true;
  return staging_;
}

void StagedOutput::commit()
{
  const std::lock_guard<std::mutex> lock(g_signal_mutex);
  std::error_code ec;
  const fs::path parent = fs::path(out_).parent_path();
  if (!parent.empty())
    fs::create_directories(parent, ec);
  const std::string old = out_ + ".old-" + std::to_string(::getpid());
  const bool replace = fs::exists(out_, ec);
  if (replace)
  {
    fs::remove_all(old, ec);
    fs::rename(out_, old, ec);
    if (ec)
      throw Error("cannot move the old '" + out_ + "' aside to '" + old + "': " + ec.message(),
                  "check that --out and its parent are writable", "--out");
  }
  fs::rename(staging_, out_, ec);
  if (ec)
  {
    std::error_code back;
    if (replace)
      fs::rename(old, out_, back);
    throw Error("cannot move '" + staging_ + "' to '" + out_ + "': " + ec.message(),
                "check that the parent of --out is writable", "--out");
  }
  g_staging.clear();
  committed_ = true;
  if (replace)
    fs::remove_all(old, ec);
}

void handle_termination_signals()
{
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread(
      [set]
      {
        int sig = 0;
        while (sigwait(&set, &sig) != 0)
        {
        }
        const std::lock_guard<std::mutex> lock(g_signal_mutex);
        const char* name = sig == SIGINT ? "SIGINT" : "SIGTERM";
        if (!g_staging.empty())
        {
          std::error_code ec;
          // The run may still be writing into it: retry until it is gone.
          for (int k = 0; k < 100 && fs::exists(g_staging, ec); ++k)
            fs::remove_all(g_staging, ec);
          std::fprintf(stderr,
                       "\nrubble: interrupted (%s): removed the staging folder %s; nothing was "
                       "written under --out\n",
                       name, g_staging.c_str());
        }
        else
          std::fprintf(stderr, "\nrubble: interrupted (%s)\n", name);
        if (g_child > 0)
          end_child(g_child);
        std::fflush(stderr);
        std::_Exit(128 + sig);
      })
      .detach();
}

int run_child(const std::vector<std::string>& argv, std::string& output)
{
  output.clear();
  int fds[2];
  if (::pipe(fds) != 0)
  {
    output = std::string("cannot create a pipe: ") + std::strerror(errno);
    return -1;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> args;
  for (const std::string& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  int spawned = 0;
  {
    // Started and registered under the signal lock: a signal's clean-up sees the child.
    const std::lock_guard<std::mutex> lock(g_signal_mutex);
    spawned = ::posix_spawnp(&pid, args[0], &actions, &attr, args.data(), environ);
    if (spawned == 0)
      g_child = pid;
  }
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(fds[1]);
  if (spawned != 0)
  {
    ::close(fds[0]);
    output = "cannot start " + argv[0] + ": " + std::strerror(spawned);
    return -1;
  }
  char buffer[512];
  for (;;)
  {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n > 0)
      output.append(buffer, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR)
      break;
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR)
  {
  }
  const std::lock_guard<std::mutex> lock(g_signal_mutex);
  g_child = 0;
  return status;
}

} // namespace rubble::io
