#pragma once
/// @file
/// Where rubble's data files are, found relative to the binary that runs (the `rubble`
/// program, a program linking the library, or the Python module), never through a path
/// compiled in: an installed tree can be moved as a whole.

#include <string>

namespace rubble::io
{

/// The folder of the plot scripts (plot_*.py). In order: $RUBBLE_PLOTS_DIR if set; else the
/// first of `<d>/share/rubble/plots` for d = the folder of the binary holding this code and
/// up to four of its parents (bin/ -> <prefix>/share/rubble/plots when installed;
/// build/share/rubble/plots in the build tree, a link to adapters/plots). Empty if none.
std::string plots_dir();

/// The file (executable or shared object) that holds this code: /proc/self/exe for a
/// program, the module's path for a shared object (the Python module). Empty if unknown.
std::string this_binary_path();

} // namespace rubble::io
