#pragma once
/// @file
/// All-or-nothing output: files are written into a staging folder next to the output folder
/// and moved into it only by commit(). A run that fails leaves the output folder untouched.

#include <string>

namespace rubble::io
{

class StagedOutput
{
public:
  /// Creates the staging folder "<out_dir>.partial-<pid>". Throws rubble::Error if it cannot.
  explicit StagedOutput(std::string out_dir);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  /// Path of `file_name` inside the staging folder.
  std::string path(const std::string& file_name) const;
  const std::string& staging_dir() const noexcept { return staging_; }

  /// Moves every staged file into the output folder (created if needed; files of the same
  /// name are replaced) and removes the staging folder.
  void commit();

private:
  std::string out_;
  std::string staging_;
  bool committed_ = false;
};

} // namespace rubble::io
