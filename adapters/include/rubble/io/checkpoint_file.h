#pragma once
/// @file
/// The restart file of `rubble run --checkpoint-every-percent` and `rubble resume` (HDF5):
/// the run's state (Simulation::write_state) as one byte dataset `state`, with what is needed
/// to continue it as attributes: the scene's text, its path and overrides, the version of
/// rubble that wrote it (a resume by another version is refused: the state's layout is the
/// program's), the checkpoint interval, and where the run was (stage, axial strain, cycle).
/// Written to a temporary name and renamed into place, so that a run killed while writing
/// leaves the previous checkpoint whole.

#include <cstdint>
#include <string>
#include <vector>

namespace rubble::io
{

struct Checkpoint
{
  std::string version;                ///< rubble's, RUBBLE_VERSION
  std::string scene_path;             ///< as given to `rubble run`
  std::string scene_text;             ///< the scene file's content when the run started
  std::vector<std::string> overrides; ///< --set, in order
  double every_percent = 0.0;         ///< --checkpoint-every-percent (0: none)
  double every_minutes = 0.0;         ///< --checkpoint-every-minutes (0: none)
  int stage_number = 0;               ///< from 1, the stage in progress
  double axial_strain = 0.0;          ///< 1, of that stage
  std::int64_t cycle = 0;             ///< DEM cycles so far
  std::vector<unsigned char> state;   ///< Simulation::write_state's bytes
};

/// Where the checkpoint of a run with output folder `out` lives: beside it, `OUT.checkpoint.h5`
/// (not inside: the folder appears only when the run ends).
std::string checkpoint_path(const std::string& out);

/// Writes `c` to `path` atomically (a temporary file in the same folder, then a rename).
/// Throws rubble::Error if it cannot.
void write_checkpoint(const std::string& path, const Checkpoint& c);

/// Reads the checkpoint at `path`; throws rubble::Error (located at the path) if it is
/// missing, not a rubble checkpoint, or written by another version.
Checkpoint read_checkpoint(const std::string& path, const std::string& expected_version);

} // namespace rubble::io
