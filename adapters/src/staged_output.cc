#include "rubble/io/staged_output.h"

#include "rubble/error.h"

#include <filesystem>
#include <system_error>
#include <unistd.h>

namespace fs = std::filesystem;

namespace rubble::io
{

StagedOutput::StagedOutput(std::string out_dir) : out_(std::move(out_dir))
{
  require(!out_.empty(), "the output folder is empty", "pass --out DIR", "--out");
  while (out_.size() > 1 && out_.back() == '/')
    out_.pop_back();
  if (fs::exists(out_) && !fs::is_directory(out_))
    throw Error("'" + out_ + "' exists and is not a folder", "choose another --out", "--out");
  staging_ = out_ + ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec)
    throw Error("cannot create '" + staging_ + "': " + ec.message(),
                "check that the parent of --out exists and is writable", "--out");
}

StagedOutput::~StagedOutput()
{
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string StagedOutput::path(const std::string& file_name) const
{
  return (fs::path(staging_) / file_name).string();
}

void StagedOutput::commit()
{
  std::error_code ec;
  fs::create_directories(out_, ec);
  if (ec)
    throw Error("cannot create the output folder '" + out_ + "': " + ec.message(),
                "check the path given to --out", "--out");
  for (const fs::directory_entry& e : fs::directory_iterator(staging_))
  {
    const fs::path target = fs::path(out_) / e.path().filename();
    fs::remove_all(target, ec);
    fs::rename(e.path(), target, ec);
    if (ec)
      throw Error("cannot move '" + e.path().string() + "' to '" + target.string() +
                      "': " + ec.message(),
                  "check that --out is writable", "--out");
  }
  fs::remove_all(staging_, ec);
  committed_ = true;
}

} // namespace rubble::io
