#pragma once
/// @file
/// All-or-nothing output: files are written into a staging folder next to the output folder
/// and moved into it only by commit(). A run that fails leaves the output folder untouched,
/// and an output folder never mixes the files of two runs.

#include <string>
#include <vector>

namespace rubble::io
{

/// Throws rubble::Error (at "--out") if `out_dir` must not be written or replaced by a run:
/// "/", the working folder or one of its parents, the home folder, a folder that holds the
/// scene file (at any depth) or a git repository (a .git entry), a path that is not a folder;
/// and, without `force`, a folder that is not empty.
void check_output_folder(const std::string& out_dir, const std::string& scene_file, bool force);

class StagedOutput
{
public:
  /// Creates the staging folder "<out_dir>.partial-<pid>". Throws rubble::Error if it cannot,
  /// or if check_output_folder refuses `out_dir`.
  explicit StagedOutput(std::string out_dir, const std::string& scene_file = {},
                        bool force = false);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  /// Path of `file_name` inside the staging folder.
  std::string path(const std::string& file_name) const;
  const std::string& staging_dir() const noexcept { return staging_; }

  /// Puts the staging folder in the place of the output folder, as a whole: renamed to
  /// `out_dir` if there is none; else the old folder is renamed aside, the new one renamed
  /// in, then the old one deleted. Holds the signal lock (hold_signals) throughout.
  void commit();

  /// Keeps the staging folder after a failure (the destructor then leaves it) and returns
  /// its path; if it holds nothing it is removed and "" is returned.
  std::string keep();

private:
  std::string out_;
  std::string staging_;
  bool committed_ = false;
  bool kept_ = false;
};

/// SIGINT and SIGTERM: blocks them in every thread (call first in main, before any thread
/// starts) and handles them in a thread of their own, which removes the current staging
/// folder, prints what it did and exits with 128 + the signal (130, 143).
void handle_termination_signals();

/// Runs the program `argv[0]` (searched in PATH) with arguments `argv`, its standard output
/// and error into one string, and returns its wait status (as waitpid's; -1 if it could not be
/// started, with the reason in `output`). The child runs with SIGINT and SIGTERM unblocked
/// and at their default action (handle_termination_signals blocks them in rubble), and while
/// it runs, a termination signal of rubble ends it too (SIGTERM, then SIGKILL after 2 s),
/// before rubble exits: no child outlives an interrupted run.
int run_child(const std::vector<std::string>& argv, std::string& output);

} // namespace rubble::io
