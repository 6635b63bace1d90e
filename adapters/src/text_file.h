#pragma once
/// @file
/// Text outputs (CSV, JSON, XDMF, VTK), opened with full double precision and closed with a
/// check: a disk that fills up, or a file size limit, is an error of the run (exit 3, the
/// staging folder kept), never a truncated file in a run that says it succeeded.

#include "rubble/error.h"

#include <fstream>
#include <string>

namespace rubble::io
{

/// Opens `path` for writing; throws rubble::Error if it cannot be created.
inline std::ofstream open_text(const std::string& path)
{
  std::ofstream f(path);
  if (!f)
    throw Error("cannot write '" + path + "'", "check that --out is writable", "--out");
  f.precision(17);
  return f;
}

/// Flushes and closes `f`; throws rubble::Error if any of what was written to it was lost.
inline void close_text(std::ofstream& f, const std::string& path)
{
  f.close();
  if (f.fail())
    throw Error("could not write all of '" + path +
                    "' (the disk is full, or a file size limit was reached)",
                "free space where --out is (or lift the limit, ulimit -f), then run again",
                "--out");
}

} // namespace rubble::io
