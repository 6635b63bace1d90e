#pragma once
/// @file
/// Writers of a run's results: summary.json, particles.csv, particles.vtk (ParaView),
/// grading.csv, and PNG plots made by the scripts in adapters/plots with matplotlib.

#include "rubble/io/staged_output.h"
#include "rubble/scene_def.h"
#include "rubble/simulation.h"

#include <string>
#include <vector>

namespace rubble::io
{

struct RunInfo
{
  std::string scene_path;
  std::vector<std::string> overrides;
};

/// Writes every result file of `report` into `out` (not yet committed). Plot failures are
/// reported on stderr and in summary.json, and do not fail the run.
void write_results(const SceneDef& scene, const RunReport& report, const RunInfo& info,
                   StagedOutput& out);

/// Runs the plot script `script` (in adapters/plots) on the folder `dir` with Debian's
/// python3 (or $RUBBLE_PYTHON). Returns an empty string on success, otherwise the reason.
std::string run_plot_script(const std::string& script, const std::string& dir);

} // namespace rubble::io
