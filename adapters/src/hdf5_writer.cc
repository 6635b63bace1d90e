#include "rubble/io/hdf5_writer.h"

#include "rubble/error.h"

#include <cstdio>
#include <fstream>
#include <hdf5.h>

namespace rubble::io
{
namespace
{
constexpr const char* kWhere = "results.h5";

void check(herr_t status, const std::string& what)
{
  if (status < 0)
    throw Error("HDF5 could not write " + what, "check that --out is writable", kWhere);
}

template <class T>
void write(hid_t group, const char* name, hid_t type, const std::vector<T>& data, hsize_t rows,
           hsize_t cols)
{
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  const hid_t set = H5Dcreate2(group, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0)
    throw Error(std::string("HDF5 could not create dataset ") + name, "", kWhere);
  if (rows * cols > 0)
    check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), name);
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

std::string frame_name(std::size_t k, const char* prefix = "frame")
{
  char b[48];
  std::snprintf(b, sizeof b, "%s_%03zu", prefix, k);
  return b;
}

/// An XDMF attribute that refers to a dataset of `h` (the group path with its trailing '/').
void xdmf_attribute(std::ostream& x, const std::string& h, const char* name, const char* centre,
                    std::size_t n)
{
  x << "<Attribute Name=\"" << name << "\" Center=\"" << centre << "\"><DataItem Dimensions=\"" << n
    << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h << name
    << "</DataItem></Attribute>\n";
}
hid_t create_h5(const std::string& path)
{
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0)
    throw Error("cannot create '" + path + "'", "check that --out is writable", kWhere);
  return file;
}

std::ofstream create_xdmf(const std::string& path)
{
  std::ofstream x(path);
  if (!x)
    throw Error("cannot create '" + path + "'", "check that --out is writable", kWhere);
  return x;
}
} // namespace

void write_hdf5_results(const RunReport& report, const std::string& h5_path,
                        const std::string& h5_name, const std::string& xdmf_path)
{
  const hid_t file = create_h5(h5_path);
  std::ofstream x = create_xdmf(xdmf_path);
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < report.networks.size(); ++k)
  {
    const NetworkSnapshot& s = report.networks[k];
    const std::string name = frame_name(k);
    const hid_t g = H5Gcreate2(file, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attribute(g, "axial_strain", s.axial_strain);
    attribute(g, "time_s", s.time);

    std::vector<double> vertices, diameter, speed, angle;
    std::vector<long long> topology;
    for (std::size_t i = 0; i < s.shapes.size(); ++i)
    {
      const ConvexPolygon& p = s.shapes[i];
      topology.push_back(3); // XDMF polygon
      topology.push_back(static_cast<long long>(p.n_vertices()));
      for (const Vec2& v : p.vertices())
      {
        topology.push_back(static_cast<long long>(vertices.size() / 2));
        vertices.push_back(v.x());
        vertices.push_back(v.y());
      }
      diameter.push_back(p.equivalent_diameter() * 1e3);
      speed.push_back(s.velocity[i].norm());
      angle.push_back(s.angle[i]);
    }
    std::vector<double> points, force;
    std::vector<long long> lines;
    for (const NetworkEdge& e : s.edges)
    {
      lines.push_back(static_cast<long long>(points.size() / 2));
      points.push_back(e.a.x());
      points.push_back(e.a.y());
      lines.push_back(static_cast<long long>(points.size() / 2));
      points.push_back(e.b.x());
      points.push_back(e.b.y());
      force.push_back(e.normal_force * 1e-3);
    }
    const hsize_t nv = vertices.size() / 2, np = s.shapes.size(), ne = s.edges.size();
    write(g, "vertices", H5T_NATIVE_DOUBLE, vertices, nv, 2);
    write(g, "topology", H5T_NATIVE_LLONG, topology, topology.size(), 1);
    write(g, "diameter_mm", H5T_NATIVE_DOUBLE, diameter, np, 1);
    write(g, "speed_m_s", H5T_NATIVE_DOUBLE, speed, np, 1);
    write(g, "angle_rad", H5T_NATIVE_DOUBLE, angle, np, 1);
    write(g, "contact_points", H5T_NATIVE_DOUBLE, points, 2 * ne, 2);
    write(g, "contact_lines", H5T_NATIVE_LLONG, lines, ne, 2);
    write(g, "normal_force_kn", H5T_NATIVE_DOUBLE, force, ne, 1);
    H5Gclose(g);

    const std::string h = h5_name + ":/" + name + "/";
    x << "<Grid Name=\"" << name << "\" GridType=\"Tree\">\n"
      << "<Time Value=\"" << s.axial_strain * 100.0 << "\"/>\n"
      << "<Grid Name=\"particles\" GridType=\"Uniform\">\n"
      << "<Topology TopologyType=\"Mixed\" NumberOfElements=\"" << np << "\">\n"
      << "<DataItem Dimensions=\"" << topology.size()
      << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << h << "topology</DataItem>\n"
      << "</Topology>\n<Geometry GeometryType=\"XY\">\n<DataItem Dimensions=\"" << nv
      << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h
      << "vertices</DataItem>\n</Geometry>\n";
    for (const char* a : {"diameter_mm", "speed_m_s", "angle_rad"})
      x << "<Attribute Name=\"" << a << "\" Center=\"Cell\"><DataItem Dimensions=\"" << np
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h << a
        << "</DataItem></Attribute>\n";
    x << "</Grid>\n<Grid Name=\"contacts\" GridType=\"Uniform\">\n"
      << "<Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" << ne
      << "\">\n<DataItem Dimensions=\"" << ne << " 2\" NumberType=\"Int\" Precision=\"8\" "
      << "Format=\"HDF\">" << h << "contact_lines</DataItem>\n</Topology>\n"
      << "<Geometry GeometryType=\"XY\">\n<DataItem Dimensions=\"" << 2 * ne
      << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h
      << "contact_points</DataItem>\n</Geometry>\n"
      << "<Attribute Name=\"normal_force_kn\" Center=\"Cell\"><DataItem Dimensions=\"" << ne
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h
      << "normal_force_kn</DataItem></Attribute>\n</Grid>\n</Grid>\n";
  }
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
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
    return;
  }
  // The mesh is the same at every step.
  const CrackFields& mesh = report.steps.front().fields;
  std::vector<double> nodes;
  for (const Vec2& p : mesh.nodes)
  {
    nodes.push_back(p.x());
    nodes.push_back(p.y());
  }
  std::vector<long long> topology;
  for (const auto& c : mesh.cells)
  {
    topology.push_back(3); // XDMF polygon
    topology.push_back(static_cast<long long>(c.size()));
    for (unsigned n : c)
      topology.push_back(n);
  }
  const hsize_t nn = mesh.nodes.size(), nc = mesh.cells.size();
  {
    const hid_t g = H5Gcreate2(file, "mesh", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    write(g, "nodes", H5T_NATIVE_DOUBLE, nodes, nn, 2);
    write(g, "topology", H5T_NATIVE_LLONG, topology, topology.size(), 1);
    H5Gclose(g);
  }
  const std::string m = h5_name + ":/mesh/";
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"specimen\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < report.steps.size(); ++k)
  {
    const SpecimenStep& st = report.steps[k];
    const CrackFields& f = st.fields;
    const std::string name = frame_name(k, "step");
    const hid_t g = H5Gcreate2(file, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attribute(g, "load_kn", st.load * 1e-3);
    attribute(g, "cracked", st.fields_cracked ? 1.0 : 0.0);
    std::vector<double> sxx, syy, sxy, s3, sf, mode, cut, enriched(nn, 0.0), points;
    for (std::size_t c = 0; c < f.cell_stress.size(); ++c)
    {
      sxx.push_back(f.cell_stress[c].x() * 1e-6);
      syy.push_back(f.cell_stress[c].y() * 1e-6);
      sxy.push_back(f.cell_stress[c].z() * 1e-6);
      s3.push_back(f.cell_sigma_3[c] * 1e-6);
      sf.push_back(f.cell_safety[c]);
      mode.push_back(f.cell_mode[c]);
      cut.push_back(f.cell_cut[c]);
    }
    for (unsigned n : f.enriched_nodes)
      enriched[n] = 1.0;
    std::vector<long long> lines;
    for (std::size_t i = 0; i < st.crack.size(); ++i)
    {
      points.push_back(st.crack[i].x());
      points.push_back(st.crack[i].y());
      if (i > 0)
      {
        lines.push_back(static_cast<long long>(i - 1));
        lines.push_back(static_cast<long long>(i));
      }
    }
    const std::vector<std::pair<const char*, const std::vector<double>*>> cell_data{
        {"sxx_mpa", &sxx},      {"syy_mpa", &syy},       {"sxy_mpa", &sxy}, {"sigma_3_mpa", &s3},
        {"safety_factor", &sf}, {"failure_mode", &mode}, {"cut", &cut}};
    for (const auto& [n, v] : cell_data)
      write(g, n, H5T_NATIVE_DOUBLE, *v, nc, 1);
    write(g, "enriched", H5T_NATIVE_DOUBLE, enriched, nn, 1);
    const hsize_t np = st.crack.size(), nl = lines.size() / 2;
    write(g, "crack_points", H5T_NATIVE_DOUBLE, points, np, 2);
    write(g, "crack_lines", H5T_NATIVE_LLONG, lines, nl, 2);
    H5Gclose(g);

    const std::string h = h5_name + ":/" + name + "/";
    x << "<Grid Name=\"" << name << "\" GridType=\"Tree\">\n"
      << "<Time Value=\"" << st.load * 1e-3 << "\"/>\n"
      << "<Grid Name=\"mesh\" GridType=\"Uniform\">\n"
      << "<Topology TopologyType=\"Mixed\" NumberOfElements=\"" << nc << "\">\n"
      << "<DataItem Dimensions=\"" << topology.size()
      << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << m << "topology</DataItem>\n"
      << "</Topology>\n<Geometry GeometryType=\"XY\">\n<DataItem Dimensions=\"" << nn
      << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << m
      << "nodes</DataItem>\n</Geometry>\n";
    for (const auto& [n, v] : cell_data)
      xdmf_attribute(x, h, n, "Cell", nc);
    xdmf_attribute(x, h, "enriched", "Node", nn);
    x << "</Grid>\n";
    if (nl > 0)
      x << "<Grid Name=\"crack\" GridType=\"Uniform\">\n"
        << "<Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" << nl
        << "\">\n<DataItem Dimensions=\"" << nl << " 2\" NumberType=\"Int\" Precision=\"8\" "
        << "Format=\"HDF\">" << h << "crack_lines</DataItem>\n</Topology>\n"
        << "<Geometry GeometryType=\"XY\">\n<DataItem Dimensions=\"" << np
        << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h
        << "crack_points</DataItem>\n</Geometry>\n</Grid>\n";
    x << "</Grid>\n";
  }
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
  check(H5Fclose(file), "the file");
}

} // namespace rubble::io
