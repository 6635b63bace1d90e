#include "rubble/io/checkpoint_file.h"

#include "rubble/error.h"

#include <cstdio>
#include <filesystem>
#include <hdf5.h>
#include <unistd.h>

namespace rubble::io
{
namespace
{
/// The file's format; a change of what the file holds changes it.
constexpr const char* kFormat = "rubble checkpoint 1";

/// Closes an HDF5 handle at the end of a scope.
struct Handle
{
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle()
  {
    if (id >= 0)
      close(id);
  }
};

void put_string(hid_t file, const char* name, const std::string& value)
{
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, value.empty() ? 1 : value.size());
  H5Tset_strpad(type.id, H5T_STR_NULLPAD);
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle a{H5Acreate2(file, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  const std::string v = value.empty() ? std::string(1, '\0') : value;
  if (a.id < 0 || H5Awrite(a.id, type.id, v.data()) < 0)
    throw Error(std::string("could not write the checkpoint's attribute ") + name, "",
                "checkpoint");
}

template <class T>
void put_number(hid_t file, const char* name, T value, hid_t type)
{
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle a{H5Acreate2(file, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, type, &value) < 0)
    throw Error(std::string("could not write the checkpoint's attribute ") + name, "",
                "checkpoint");
}

std::string get_string(hid_t file, const char* name, const std::string& where)
{
  if (H5Aexists(file, name) <= 0)
    throw Error(std::string("the file has no attribute '") + name + "': not a rubble checkpoint",
                "give the checkpoint of a run (OUT.checkpoint.h5)", where);
  Handle a{H5Aopen(file, name, H5P_DEFAULT), H5Aclose};
  Handle type{H5Aget_type(a.id), H5Tclose};
  const std::size_t n = H5Tget_size(type.id);
  std::string v(n, '\0');
  Handle mem{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(mem.id, n);
  H5Tset_strpad(mem.id, H5T_STR_NULLPAD);
  if (H5Aread(a.id, mem.id, v.data()) < 0)
    throw Error(std::string("could not read the checkpoint's attribute ") + name, "", where);
  while (!v.empty() && v.back() == '\0')
    v.pop_back();
  return v;
}

template <class T>
T get_number(hid_t file, const char* name, hid_t type, const std::string& where)
{
  T v{};
  if (H5Aexists(file, name) <= 0)
    throw Error(std::string("the file has no attribute '") + name + "': not a rubble checkpoint",
                "give the checkpoint of a run (OUT.checkpoint.h5)", where);
  Handle a{H5Aopen(file, name, H5P_DEFAULT), H5Aclose};
  if (H5Aread(a.id, type, &v) < 0)
    throw Error(std::string("could not read the checkpoint's attribute ") + name, "", where);
  return v;
}
} // namespace

std::string checkpoint_path(const std::string& out)
{
  std::string o = out;
  while (o.size() > 1 && o.back() == '/')
    o.pop_back();
  return o + ".checkpoint.h5";
}

void write_checkpoint(const std::string& path, const Checkpoint& c)
{
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    Handle file{H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (file.id < 0)
      throw Error("could not create the checkpoint file " + tmp,
                  "check that the folder of --out is writable", "checkpoint");
    put_string(file.id, "format", kFormat);
    put_string(file.id, "rubble_version", c.version);
    put_string(file.id, "scene_path", c.scene_path);
    put_string(file.id, "scene_text", c.scene_text);
    std::string joined;
    for (const std::string& s : c.overrides)
      joined += s + '\n';
    put_string(file.id, "overrides", joined);
    put_number(file.id, "every_percent", c.every_percent, H5T_NATIVE_DOUBLE);
    put_number(file.id, "every_minutes", c.every_minutes, H5T_NATIVE_DOUBLE);
    put_number(file.id, "stage_number", c.stage_number, H5T_NATIVE_INT);
    put_number(file.id, "axial_strain", c.axial_strain, H5T_NATIVE_DOUBLE);
    put_number(file.id, "cycle", static_cast<long long>(c.cycle), H5T_NATIVE_LLONG);
    const hsize_t n = c.state.size();
    Handle space{H5Screate_simple(1, &n, nullptr), H5Sclose};
    Handle d{H5Dcreate2(file.id, "state", H5T_NATIVE_UCHAR, space.id, H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT),
             H5Dclose};
    if (d.id < 0 || (n > 0 && H5Dwrite(d.id, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                       c.state.data()) < 0))
    {
      std::remove(tmp.c_str());
      throw Error("could not write the checkpoint's state to " + tmp,
                  "check the free space where --out is", "checkpoint");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
  {
    std::remove(tmp.c_str());
    throw Error("could not move the checkpoint into place at " + path + ": " + ec.message(), "",
                "checkpoint");
  }
}

Checkpoint read_checkpoint(const std::string& path, const std::string& expected_version)
{
  if (!std::filesystem::is_regular_file(path))
    throw Error("no checkpoint at " + path,
                "resume a run that was started with --checkpoint-every-percent or "
                "--checkpoint-every-minutes and did not finish "
                "(rubble resume OUT, with the run's --out)",
                path);
  // HDF5 prints its own error stack on failures: silence it, the errors below say more.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0)
    throw Error("the file is not an HDF5 file", "give the checkpoint of a run", path);
  if (get_string(file.id, "format", path) != kFormat)
    throw Error("the file is not a rubble checkpoint of this format", "", path);
  Checkpoint c;
  c.version = get_string(file.id, "rubble_version", path);
  if (c.version != expected_version)
    throw Error("the checkpoint was written by rubble " + c.version + ", this is " +
                    expected_version + " (the state's layout is the program's)",
                "resume with rubble " + c.version + ", or run the scene again", path);
  c.scene_path = get_string(file.id, "scene_path", path);
  c.scene_text = get_string(file.id, "scene_text", path);
  const std::string joined = get_string(file.id, "overrides", path);
  for (std::size_t a = 0, b; a < joined.size(); a = b + 1)
  {
    b = joined.find('\n', a);
    if (b == std::string::npos)
      b = joined.size();
    if (b > a)
      c.overrides.push_back(joined.substr(a, b - a));
  }
  c.every_percent = get_number<double>(file.id, "every_percent", H5T_NATIVE_DOUBLE, path);
  c.every_minutes = get_number<double>(file.id, "every_minutes", H5T_NATIVE_DOUBLE, path);
  c.stage_number = get_number<int>(file.id, "stage_number", H5T_NATIVE_INT, path);
  c.axial_strain = get_number<double>(file.id, "axial_strain", H5T_NATIVE_DOUBLE, path);
  c.cycle = get_number<long long>(file.id, "cycle", H5T_NATIVE_LLONG, path);
  Handle d{H5Dopen2(file.id, "state", H5P_DEFAULT), H5Dclose};
  if (d.id < 0)
    throw Error("the checkpoint has no state", "", path);
  Handle space{H5Dget_space(d.id), H5Sclose};
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.id, &n, nullptr);
  c.state.resize(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(d.id, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.state.data()) < 0)
    throw Error("could not read the checkpoint's state", "", path);
  return c;
}

} // namespace rubble::io
