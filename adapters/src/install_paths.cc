#include "rubble/io/install_paths.h"

#include <cstdlib>
#include <dlfcn.h>
#include <filesystem>
#include <link.h>
#include <system_error>

namespace rubble::io
{
namespace fs = std::filesystem;

std::string this_binary_path()
{
  Dl_info info{};
  link_map* map = nullptr;
  if (::dladdr1(reinterpret_cast<void*>(&this_binary_path), &info, reinterpret_cast<void**>(&map),
                RTLD_DL_LINKMAP) != 0 &&
      map && map->l_name && *map->l_name)
    return fs::weakly_canonical(map->l_name).string(); // a shared object
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec); // the program
  return ec ? std::string() : exe.string();
}

std::string plots_dir()
{
  if (const char* env = std::getenv("RUBBLE_PLOTS_DIR"); env && *env)
    return env;
  const std::string self = this_binary_path();
  if (self.empty())
    return {};
  // The binary may be a link (a symlinked program): look beside its target.
  std::error_code ec;
  fs::path dir = fs::canonical(self, ec).parent_path();
  if (ec)
    dir = fs::path(self).parent_path();
  // bin/rubble: 1 parent; build/tests/<group>/test_x: 2; lib/python3/dist-packages/rubble/: 4.
  constexpr int kMaxParents = 4;
  for (int up = 0; up <= kMaxParents && !dir.empty(); ++up)
  {
    const fs::path candidate = dir / RUBBLE_PLOTS_RELDIR;
    if (fs::exists(candidate / "plot_common.py", ec))
      return candidate.string();
    if (dir == dir.parent_path())
      break;
    dir = dir.parent_path();
  }
  return {};
}

} // namespace rubble::io
