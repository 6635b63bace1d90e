#include "rubble/fem/unstructured_mesh.h"

#include "rubble/error.h"

#include <algorithm>
#include <cmath>
#include <gmsh.h>
#include <mutex>
#include <unordered_map>

namespace rubble::fem
{
namespace
{

/// gmsh element type numbers (gmsh's MSH format): 3-node triangle, 4-node quadrilateral.
constexpr int kGmshTriangle = 2;
constexpr int kGmshQuadrangle = 3;

/// Remeshings at most to bring the cell count near the target. Reason: each costs a gmsh
/// run (~1 ms); the count converges in one or two where the boundary allows it.
constexpr int kMaxCountCorrections = 3;

/// A cell whose signed area is below this fraction of the mean cell area is invalid.
/// Reason: gmsh's cells of a convex polygon are far from degenerate (quality > 0.1); a
/// cell this flat would be a meshing failure and would make the stiffness singular.
constexpr double kMinCellAreaFraction = 1e-6;

std::mutex& gmsh_mutex()
{
  static std::mutex m;
  return m;
}

void ensure_initialized()
{
  static bool done = false;
  if (done)
    return;
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.Verbosity", 0);
  gmsh::option::setNumber("General.NumThreads", 1);
  done = true;
}

double signed_area(const std::vector<Vec2>& nodes, const std::vector<unsigned>& ccw)
{
  double a = 0.0;
  for (std::size_t i = 0; i < ccw.size(); ++i)
    a += cross(nodes[ccw[i]], nodes[ccw[(i + 1) % ccw.size()]]);
  return 0.5 * a;
}

CellMesh mesh_once(const std::vector<Vec2>& v, double lc, bool triangles)
{
  gmsh::model::add("rubble_particle");
  std::vector<int> points, lines;
  for (const Vec2& p : v)
    points.push_back(gmsh::model::geo::addPoint(p.x(), p.y(), 0.0, lc));
  for (std::size_t i = 0; i < v.size(); ++i)
    lines.push_back(gmsh::model::geo::addLine(points[i], points[(i + 1) % v.size()]));
  const int loop = gmsh::model::geo::addCurveLoop(lines);
  const int surface = gmsh::model::geo::addPlaneSurface({loop});
  gmsh::model::geo::synchronize();
  // Frontal-Delaunay for both (gmsh 4.8's algorithm 8, "Frontal-Delaunay for quads",
  // crashed on a regular hexagon).
  gmsh::option::setNumber("Mesh.Algorithm", 6);
  gmsh::option::setNumber("Mesh.RecombineAll", triangles ? 0 : 1);
  gmsh::option::setNumber("Mesh.RecombinationAlgorithm", 3); // Blossom full-quad
  gmsh::option::setNumber("Mesh.ElementOrder", 1);
  if (!triangles)
    gmsh::model::mesh::setRecombine(2, surface);
  gmsh::model::mesh::generate(2);

  std::vector<std::size_t> tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, true, false);
  std::unordered_map<std::size_t, unsigned> index;
  CellMesh out;
  out.triangles = triangles;
  for (std::size_t i = 0; i < tags.size(); ++i)
  {
    index.emplace(tags[i], static_cast<unsigned>(out.nodes.size()));
    out.nodes.emplace_back(coord[3 * i], coord[3 * i + 1]);
  }
  std::vector<std::size_t> element_tags, node_tags;
  gmsh::model::mesh::getElementsByType(triangles ? kGmshTriangle : kGmshQuadrangle, element_tags,
                                       node_tags, surface);
  // Quadrilaterals only: a triangle left over would mean the full-quad recombination failed.
  std::vector<std::size_t> other_tags, other_nodes;
  gmsh::model::mesh::getElementsByType(triangles ? kGmshQuadrangle : kGmshTriangle, other_tags,
                                       other_nodes, surface);
  gmsh::model::remove();
  require(other_tags.empty(), "gmsh returned a mixed mesh for a particle",
          "use crack.mesh = \"structured\" (or report the polygon)", "make_unstructured_mesh");
  const std::size_t nv = triangles ? 3 : 4;
  for (std::size_t e = 0; e < element_tags.size(); ++e)
  {
    std::vector<unsigned> ccw(nv);
    for (std::size_t k = 0; k < nv; ++k)
      ccw[k] = index.at(node_tags[nv * e + k]);
    if (signed_area(out.nodes, ccw) < 0.0)
      std::reverse(ccw.begin(), ccw.end());
    out.cells.push_back(triangles ? ccw : std::vector<unsigned>{ccw[0], ccw[1], ccw[3], ccw[2]});
  }
  // Drop nodes no cell uses (none expected; gmsh keeps only mesh nodes of the surface).
  std::vector<int> used(out.nodes.size(), -1);
  std::vector<Vec2> kept;
  for (auto& c : out.cells)
    for (unsigned& n : c)
    {
      if (used[n] < 0)
      {
        used[n] = static_cast<int>(kept.size());
        kept.push_back(out.nodes[n]);
      }
      n = static_cast<unsigned>(used[n]);
    }
  out.nodes = std::move(kept);
  return out;
}

} // namespace

CellMesh make_unstructured_mesh(const ConvexPolygon& polygon, int target_cells, bool triangles)
{
  require(target_cells >= 4, "crack mesh needs at least 4 elements per particle",
          "set crack.target_elements to 4 or more (the paper uses about 120)");
  const double area = polygon.area();
  const double per_cell = area / target_cells;
  // gmsh's triangles come out at about half the equilateral area of lc, and full-quad
  // recombination gives about 1.5 quadrilaterals per lc^2 (measured on regular polygons);
  // the count correction below absorbs the rest.
  double lc = triangles ? std::sqrt(8.0 * per_cell / std::sqrt(3.0)) : std::sqrt(1.5 * per_cell);
  CellMesh mesh;
  {
    std::lock_guard<std::mutex> lock(gmsh_mutex());
    ensure_initialized();
    mesh = mesh_once(polygon.vertices(), lc, triangles);
    // gmsh's count is a step function of lc (boundary edges are divided into whole
    // segments): up to kMaxCountCorrections corrections, keeping the closest count.
    for (int i = 0; i < kMaxCountCorrections && !mesh.cells.empty(); ++i)
    {
      const double ratio = static_cast<double>(mesh.cells.size()) / target_cells;
      if (std::abs(ratio - 1.0) <= kUnstructuredCountTolerance)
        break;
      lc *= std::sqrt(ratio);
      CellMesh other = mesh_once(polygon.vertices(), lc, triangles);
      if (std::abs(static_cast<double>(other.cells.size()) - target_cells) <
          std::abs(static_cast<double>(mesh.cells.size()) - target_cells))
        mesh = std::move(other);
    }
  }
  require(!mesh.cells.empty(), "gmsh returned no cells for a particle",
          "use crack.mesh = \"structured\" (or report the polygon)", "make_unstructured_mesh");
  for (const auto& c : mesh.cells)
  {
    const std::vector<unsigned> ccw = triangles ? c : std::vector<unsigned>{c[0], c[1], c[3], c[2]};
    require(signed_area(mesh.nodes, ccw) > kMinCellAreaFraction * area / mesh.cells.size(),
            "gmsh returned a degenerate cell for a particle",
            "use crack.mesh = \"structured\" (or report the polygon)", "make_unstructured_mesh");
  }
  return mesh;
}

} // namespace rubble::fem
