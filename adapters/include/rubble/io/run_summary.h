#pragma once
/// @file
/// The key results of a run in a few lines, as `rubble run` prints them at its end (the
/// full set is in summary.json).
///   biaxial shear: phi_max, q_peak (and the axial strain there), e at the start of shear;
///                  with breakage the broken percentage and Marsal's Bg;
///   specimen:      the first-crack and breaking loads, BTS (Brazilian), failure mode;
///   always:        the wall time and the output folder.

#include "rubble/scene_def.h"
#include "rubble/simulation.h"

#include <string>

namespace rubble::io
{

/// The lines (each ending in '\n') for `report` of `scene`, with results in `out_dir`.
std::string key_results(const SceneDef& scene, const RunReport& report, const std::string& out_dir);

/// MB (2^20 bytes): the peak resident memory of this process so far (getrusage ru_maxrss),
/// for summary.json's peak_rss_mb.
double peak_rss_mb();

} // namespace rubble::io
