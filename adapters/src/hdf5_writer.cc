#include "rubble/io/hdf5_writer.h"

#include "rubble/error.h"
#include "text_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <hdf5.h>

namespace rubble::io
{
namespace
{
constexpr const char* kWhere = "results.h5";

/// A crack segment crosses a mesh cell when the part of it inside the cell is longer than
/// this fraction of the cell's size (1). Reason: a crack that ends on a cell's edge or passes
/// through its corner clips to a length of rounding error (about 1e-16 of the size); 1e-9 is
/// far above that and far below any real crossing.
constexpr double kCrossingFraction = 1e-9;

void check(herr_t status, const std::string& what)
{
  if (status < 0)
    throw Error("HDF5 could not write " + what, "check that --out is writable", kWhere);
}

template <class T>
hid_t h5_type();
template <>
hid_t h5_type<double>()
{
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t h5_type<long long>()
{
  return H5T_NATIVE_LLONG;
}
template <>
hid_t h5_type<int>()
{
  return H5T_NATIVE_INT;
}

template <class T>
void write(hid_t group, const char* name, const std::vector<T>& data, hsize_t rows, hsize_t cols)
{
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  const hid_t set =
      H5Dcreate2(group, name, h5_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0)
    throw Error(std::string("HDF5 could not create dataset ") + name, "", kWhere);
  if (rows * cols > 0)
    check(H5Dwrite(set, h5_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), name);
  H5Dclose(set);
  H5Sclose(space);
}

void attribute(hid_t group, const char* name, double value)
{
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(group, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), name);
  H5Aclose(a);
  H5Sclose(space);
}

std::string group_name(const char* prefix, std::size_t k)
{
  char b[48];
  std::snprintf(b, sizeof b, "%s_%03zu", prefix, k);
  return b;
}

hid_t create_h5(const std::string& path)
{
  // HDF5 1.10 closes the files still open at exit (H5_term_library, an atexit handler), and
  // crashes (SIGSEGV in H5F__close_cb) on a file whose H5Fclose failed, as one does when a write
  // fails (a full disk, a file size limit): the run's exit status 3 became 139. Every file is
  // closed here explicitly, so that handler is not needed (must come before HDF5 is first used;
  // later it is a harmless no-op).
  static const bool no_atexit = (H5dont_atexit(), true);
  (void)no_atexit;
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0)
    throw Error("cannot create '" + path + "'", "check that --out is writable", kWhere);
  return file;
}

hid_t create_group(hid_t file, const std::string& name)
{
  const hid_t g = H5Gcreate2(file, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0)
    throw Error("HDF5 could not create group " + name, "check that --out is writable", kWhere);
  return g;
}

std::ofstream create_xdmf(const std::string& path)
{
  return open_text(path);
}

// ---------------------------------------------------------------------------------------
// XDMF 3 elements. `h` is the HDF5 group path with its trailing '/', as "results.h5:/g/".

/// A DataItem referring to the dataset `h + name`.
void data_item(std::ostream& x, const std::string& dims, const char* number_type, int precision,
               const std::string& h, const std::string& name)
{
  x << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << number_type << "\" Precision=\""
    << precision << "\" Format=\"HDF\">" << h << name << "</DataItem>\n";
}

/// Field data of a grid (ParaView's "field data"): one value written in the XML.
void field(std::ostream& x, const char* name, double value)
{
  x << "<Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Grid\">"
    << "<DataItem Dimensions=\"1\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << value
    << "</DataItem></Attribute>\n";
}

/// The opening of a uniform grid of polygons (mixed topology) with XY vertices.
void polygons(std::ostream& x, const char* name, std::size_t n_cells, const std::string& topology,
              std::size_t topology_size, const std::string& vertices, std::size_t n_vertices)
{
  x << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << "<Topology TopologyType=\"Mixed\" NumberOfElements=\"" << n_cells << "\">\n";
  data_item(x, std::to_string(topology_size), "Int", 8, topology, "");
  x << "</Topology>\n<Geometry GeometryType=\"XY\">\n";
  data_item(x, std::to_string(n_vertices) + " 2", "Float", 8, vertices, "");
  x << "</Geometry>\n";
}

/// The opening of a uniform grid of two-node lines with XY points.
void lines(std::ostream& x, const char* name, std::size_t n_lines, const std::string& connectivity,
           std::size_t n_points, const std::string& points)
{
  x << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << "<Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" << n_lines
    << "\">\n";
  data_item(x, std::to_string(n_lines) + " 2", "Int", 8, connectivity, "");
  x << "</Topology>\n<Geometry GeometryType=\"XY\">\n";
  data_item(x, std::to_string(n_points) + " 2", "Float", 8, points, "");
  x << "</Geometry>\n";
}

/// One block (uniform grid) of a snapshot, and the per-cell or per-node arrays it has.
struct Block
{
  struct Array
  {
    std::string name;
    bool cell = true;     ///< per cell, else per node
    bool integer = false; ///< int32, else double
  };
  std::string name;
  int id = 0;           ///< the `block` number: fixed per kind of block
  bool polygons = true; ///< mixed polygon topology, else two-node lines
  std::size_t n_cells = 0, n_points = 0, topology_size = 0;
  std::string topology, geometry; ///< HDF5 paths
  std::vector<Array> arrays;      ///< in the group of the snapshot, under their names
};

bool has_array(const std::vector<Block::Array>& arrays, const std::string& name)
{
  return std::any_of(arrays.begin(), arrays.end(),
                     [&](const Block::Array& a) { return a.name == name; });
}

/// Writes the blocks of one snapshot (group `g`, XDMF path `h`) as a spatial collection.
/// ParaView's default reader merges a spatial collection's blocks into one data set and
/// keeps only the arrays every block has, so each block gets every array of the snapshot:
/// those it lacks filled with NaN (double) or -1 (int), written once per block and kind,
/// and `block` (Block::id) to tell them apart (Threshold on it).
void snapshot(std::ostream& x, hid_t g, const std::string& h, const std::string& name, double time,
              const std::vector<Block>& blocks,
              const std::vector<std::pair<const char*, double>>& fields)
{
  std::vector<Block::Array> all{{"block", true, true}};
  for (const Block& b : blocks)
    for (const Block::Array& a : b.arrays)
      if (!has_array(all, a.name))
        all.push_back(a);
  x << "<Grid Name=\"" << name << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
    << "<Time Value=\"" << time << "\"/>\n";
  for (std::size_t k = 0; k < blocks.size(); ++k)
  {
    const Block& b = blocks[k];
    if (b.polygons)
      polygons(x, b.name.c_str(), b.n_cells, b.topology, b.topology_size, b.geometry, b.n_points);
    else
      lines(x, b.name.c_str(), b.n_cells, b.topology, b.n_points, b.geometry);
    for (const Block::Array& a : all)
    {
      const std::size_t n = a.cell ? b.n_cells : b.n_points;
      std::string dataset = a.name;
      if (a.name == "block")
      {
        dataset = b.name + "_block";
        write(g, dataset.c_str(), std::vector<int>(n, b.id), n, 1);
      }
      else if (!has_array(b.arrays, a.name))
      {
        dataset = b.name + (a.integer ? "_none_" : "_nan_") + (a.cell ? "cells" : "nodes");
        if (H5Lexists(g, dataset.c_str(), H5P_DEFAULT) <= 0)
        {
          if (a.integer)
            write(g, dataset.c_str(), std::vector<int>(n, -1), n, 1);
          else
            write(g, dataset.c_str(), std::vector<double>(n, std::nan("")), n, 1);
        }
      }
      x << "<Attribute Name=\"" << a.name << "\" AttributeType=\"Scalar\" Center=\""
        << (a.cell ? "Cell" : "Node") << "\">\n";
      data_item(x, std::to_string(n), a.integer ? "Int" : "Float", a.integer ? 4 : 8, h, dataset);
      x << "</Attribute>\n";
    }
    for (const auto& [field_name, value] : fields)
      field(x, field_name, value);
    x << "</Grid>\n";
  }
  x << "</Grid>\n";
}

void begin_file(std::ostream& x, const char* collection, const char* time_meaning)
{
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"" << collection << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n"
    << "<Information Name=\"time\" Value=\"" << time_meaning << "\"/>\n";
}

void end_file(std::ostream& x)
{
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
}

void append_xy(std::vector<double>& xy, const Vec2& p)
{
  xy.push_back(p.x());
  xy.push_back(p.y());
}

/// The length of the part of segment ab inside the convex, counter-clockwise `cell`
/// (Cyrus-Beck clipping).
double length_inside(const std::vector<Vec2>& cell, const Vec2& a, const Vec2& b)
{
  double t0 = 0.0, t1 = 1.0;
  const Vec2 d = b - a;
  for (std::size_t i = 0; i < cell.size(); ++i)
  {
    const Vec2 p = cell[i], q = cell[(i + 1) % cell.size()];
    const Vec2 inward(-(q - p).y(), (q - p).x()); // left of p->q is inside
    const double num = inward.dot(a - p), den = inward.dot(d);
    if (den == 0.0)
    {
      if (num < 0.0)
        return 0.0;
      continue;
    }
    const double t = -num / den;
    if (den > 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 >= t1)
      return 0.0;
  }
  return (t1 - t0) * d.norm();
}

/// The cells the crack path crosses, and their nodes (the Heaviside-enriched set of a crack
/// that crosses them all): for the step that broke the specimen, whose fields are those of
/// the uncracked specimen.
void crossed_cells(const CrackFields& mesh, const std::vector<Vec2>& path, std::vector<int>& cut,
                   std::vector<int>& enriched)
{
  std::vector<Vec2> cell;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
  {
    cell.clear();
    for (unsigned n : mesh.cells[c])
      cell.push_back(mesh.nodes[n]);
    double size = 0.0;
    for (const Vec2& p : cell)
      size = std::max(size, (p - cell.front()).norm());
    for (std::size_t i = 1; i < path.size() && !cut[c]; ++i)
      cut[c] = length_inside(cell, path[i - 1], path[i]) > kCrossingFraction * size;
    if (cut[c])
      for (unsigned n : mesh.cells[c])
        enriched[n] = 1;
  }
}
} // namespace

void write_hdf5_results(const RunReport& report, const std::string& h5_path,
                        const std::string& h5_name, const std::string& xdmf_path)
{
  const hid_t file = create_h5(h5_path);
  std::ofstream x = create_xdmf(xdmf_path);
  begin_file(x, "run",
             "axial strain of the biaxial shear stage in percent (axial_strain_percent); "
             "the simulated time is the field time_s");
  for (std::size_t k = 0; k < report.networks.size(); ++k)
  {
    const NetworkSnapshot& s = report.networks[k];
    const std::string name = group_name("frame", k);
    const hid_t g = create_group(file, name);
    const double strain_percent = s.axial_strain * 100.0 + 0.0; // + 0.0: never "-0"
    attribute(g, "axial_strain_percent", strain_percent);
    attribute(g, "time_s", s.time);

    std::vector<double> vertices, diameter, speed, angle, crack_points;
    std::vector<long long> topology, crack_lines;
    std::vector<int> fate, cracked, crack_particle;
    for (std::size_t i = 0; i < s.shapes.size(); ++i)
    {
      const ConvexPolygon& p = s.shapes[i];
      topology.push_back(3); // XDMF polygon
      topology.push_back(static_cast<long long>(p.n_vertices()));
      for (const Vec2& v : p.vertices())
      {
        topology.push_back(static_cast<long long>(vertices.size() / 2));
        append_xy(vertices, v);
      }
      diameter.push_back(p.equivalent_diameter() * 1e3);
      speed.push_back(s.velocity[i].norm());
      angle.push_back(s.angle[i]);
      fate.push_back(i < s.fate.size() ? static_cast<int>(s.fate[i]) : 0);
      const std::vector<Vec2> none;
      const std::vector<Vec2>& crack = i < s.cracks.size() ? s.cracks[i] : none;
      cracked.push_back(crack.empty() ? 0 : 1);
      for (std::size_t j = 0; j < crack.size(); ++j)
      {
        if (j > 0)
        {
          crack_lines.push_back(static_cast<long long>(crack_points.size() / 2) - 1);
          crack_lines.push_back(static_cast<long long>(crack_points.size() / 2));
          crack_particle.push_back(static_cast<int>(i));
        }
        append_xy(crack_points, crack[j]);
      }
    }
    std::vector<double> points, force;
    std::vector<long long> contact_lines;
    for (const NetworkEdge& e : s.edges)
    {
      contact_lines.push_back(static_cast<long long>(points.size() / 2));
      append_xy(points, e.a);
      contact_lines.push_back(static_cast<long long>(points.size() / 2));
      append_xy(points, e.b);
      force.push_back(e.normal_force * 1e-3);
    }
    const std::size_t nv = vertices.size() / 2, np = s.shapes.size(), ne = s.edges.size();
    const std::size_t nk = crack_points.size() / 2, nl = crack_particle.size();
    write(g, "vertices", vertices, nv, 2);
    write(g, "topology", topology, topology.size(), 1);
    write(g, "diameter_mm", diameter, np, 1);
    write(g, "speed_m_s", speed, np, 1);
    write(g, "angle_rad", angle, np, 1);
    write(g, "fate", fate, np, 1);
    write(g, "cracked", cracked, np, 1);
    write(g, "contact_points", points, 2 * ne, 2);
    write(g, "contact_lines", contact_lines, ne, 2);
    write(g, "normal_force_kn", force, ne, 1);
    write(g, "crack_points", crack_points, nk, 2);
    write(g, "crack_lines", crack_lines, nl, 2);
    write(g, "crack_particle", crack_particle, nl, 1);
    const std::string h = h5_name + ":/" + name + "/";
    std::vector<Block> blocks{{"particles",
                               0,
                               true,
                               np,
                               nv,
                               topology.size(),
                               h + "topology",
                               h + "vertices",
                               {{"diameter_mm"},
                                {"speed_m_s"},
                                {"angle_rad"},
                                {"fate", true, true},
                                {"cracked", true, true}}}};
    if (ne > 0)
      blocks.push_back({"contacts",
                        1,
                        false,
                        ne,
                        2 * ne,
                        0,
                        h + "contact_lines",
                        h + "contact_points",
                        {{"normal_force_kn"}}});
    if (nl > 0)
      blocks.push_back({"cracks",
                        2,
                        false,
                        nl,
                        nk,
                        0,
                        h + "crack_lines",
                        h + "crack_points",
                        {{"crack_particle", true, true}}});
    snapshot(x, g, h, name, strain_percent, blocks,
             {{"axial_strain_percent", strain_percent}, {"time_s", s.time}});
    H5Gclose(g);
  }
  end_file(x);
  close_text(x, xdmf_path);
  check(H5Fclose(file), "the file");
}

void write_hdf5_specimen(const SpecimenReport& report, const std::string& h5_path,
                         const std::string& h5_name, const std::string& xdmf_path)
{
  const hid_t file = create_h5(h5_path);
  std::ofstream x = create_xdmf(xdmf_path);
  if (report.steps.empty())
  {
    check(H5Fclose(file), "the file");
    x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain/>\n</Xdmf>\n";
    close_text(x, xdmf_path);
    return;
  }
  // The mesh is the same at every step.
  const CrackFields& mesh = report.steps.front().fields;
  std::vector<double> nodes;
  for (const Vec2& p : mesh.nodes)
    append_xy(nodes, p);
  std::vector<long long> topology;
  for (const auto& c : mesh.cells)
  {
    topology.push_back(3); // XDMF polygon
    topology.push_back(static_cast<long long>(c.size()));
    for (unsigned n : c)
      topology.push_back(n);
  }
  const std::size_t nn = mesh.nodes.size(), nc = mesh.cells.size();
  {
    const hid_t g = create_group(file, "mesh");
    write(g, "nodes", nodes, nn, 2);
    write(g, "topology", topology, topology.size(), 1);
    H5Gclose(g);
  }
  const std::string m = h5_name + ":/mesh/";
  begin_file(x, "specimen", "load P in kN (load_kn)");
  for (std::size_t k = 0; k < report.steps.size(); ++k)
  {
    const SpecimenStep& st = report.steps[k];
    const CrackFields& f = st.fields;
    const std::string name = group_name("step", k);
    const hid_t g = create_group(file, name);
    attribute(g, "load_kn", st.load * 1e-3);
    attribute(g, "cracked", st.fields_cracked ? 1.0 : 0.0);
    std::vector<double> sxx, syy, sxy, s3, sf, mode, points;
    std::vector<int> cut(nc, 0), enriched(nn, 0);
    for (std::size_t c = 0; c < f.cell_stress.size(); ++c)
    {
      sxx.push_back(f.cell_stress[c].x() * 1e-6);
      syy.push_back(f.cell_stress[c].y() * 1e-6);
      sxy.push_back(f.cell_stress[c].z() * 1e-6);
      s3.push_back(f.cell_sigma_3[c] * 1e-6);
      sf.push_back(f.cell_safety[c]);
      mode.push_back(f.cell_mode[c]);
    }
    if (st.fields_cracked)
    {
      for (std::size_t c = 0; c < f.cell_cut.size(); ++c)
        cut[c] = f.cell_cut[c];
      for (unsigned n : f.enriched_nodes)
        enriched[n] = 1;
    }
    else
      crossed_cells(mesh, st.crack, cut, enriched);
    std::vector<long long> crack_lines;
    for (std::size_t i = 0; i < st.crack.size(); ++i)
    {
      append_xy(points, st.crack[i]);
      if (i > 0)
      {
        crack_lines.push_back(static_cast<long long>(i - 1));
        crack_lines.push_back(static_cast<long long>(i));
      }
    }
    const std::vector<std::pair<const char*, const std::vector<double>*>> cell_data{
        {"sxx_mpa", &sxx},    {"syy_mpa", &syy},      {"sxy_mpa", &sxy},
        {"sigma_3_mpa", &s3}, {"safety_factor", &sf}, {"failure_mode", &mode}};
    for (const auto& [n, v] : cell_data)
      write(g, n, *v, nc, 1);
    write(g, "cut", cut, nc, 1);
    write(g, "enriched", enriched, nn, 1);
    const std::size_t np = st.crack.size(), nl = crack_lines.size() / 2;
    write(g, "crack_points", points, np, 2);
    write(g, "crack_lines", crack_lines, nl, 2);
    const std::string h = h5_name + ":/" + name + "/";
    std::vector<Block> blocks{
        {"mesh", 0, true, nc, nn, topology.size(), m + "topology", m + "nodes", {}}};
    for (const auto& [n, v] : cell_data)
      blocks[0].arrays.push_back({n});
    blocks[0].arrays.push_back({"cut", true, true});
    blocks[0].arrays.push_back({"enriched", false, true});
    if (nl > 0)
      blocks.push_back({"crack", 1, false, nl, np, 0, h + "crack_lines", h + "crack_points", {}});
    snapshot(x, g, h, name, st.load * 1e-3, blocks,
             {{"load_kn", st.load * 1e-3}, {"cracked_fields", st.fields_cracked ? 1.0 : 0.0}});
    H5Gclose(g);
  }
  end_file(x);
  close_text(x, xdmf_path);
  check(H5Fclose(file), "the file");
}

} // namespace rubble::io
