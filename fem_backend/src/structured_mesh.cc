#include "rubble/fem/structured_mesh.h"

#include "rubble/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace rubble::fem
{
namespace
{

/// Corner quality below which a cell counts as folded. Reason: a corner with a 180 degree
/// angle (a triangle's added corner) has quality 0 up to rounding (~1e-15); anything more
/// negative than this is a real fold.
constexpr double kFoldTolerance = 1e-9;

/// Laplacian sweeps at most when repairing folds. Reason: Gauss–Seidel on a ~12 x 12 grid
/// converges to 1e-6 in a few hundred sweeps; folds disappear long before.
constexpr int kMaxSmoothingSweeps = 2000;

/// Candidate corners considered when a polygon has many vertices (the sharpest ones).
/// Reason: keeps the exhaustive 4-corner search at C(16, 4) = 1820 combinations.
constexpr std::size_t kMaxCornerCandidates = 16;

/// Weight of the inscribed-area term in the corner score. Reason: of the order of the other
/// terms (a corner 30 deg off 90 deg costs 0.27), so it decides ties without overruling them.
constexpr double kInscribedAreaWeight = 4.0;

/// Differences below this in a corner's angle (rad), in a corner set's score, or of a node
/// count from a half-integer are ties, broken by the vertex order (and halves rounded up).
/// Reason: the rounding of the vertices (an ulp, ~1e-16 relative) moves angles, scores and
/// arc-length fractions by ~1e-14, and on a regular polygon many choices are equal in exact
/// arithmetic, so without it an ulp of the input decides the mesh (numpy's and libm's cos/sin
/// gave different meshes of the Brazilian 20-gon); a real preference is far larger.
constexpr double kMeshTie = 1e-9;

/// x rounded to the nearest integer; within kMeshTie of a half, up (as std::lround rounds
/// an exact positive half).
int round_ties_up(double x)
{
  const double f = std::floor(x);
  return static_cast<int>(x - f >= 0.5 - kMeshTie ? f + 1.0 : f);
}

double interior_angle(const std::vector<Vec2>& v, std::size_t i)
{
  const std::size_t n = v.size();
  const Vec2 a = v[(i + n - 1) % n] - v[i];
  const Vec2 b = v[(i + 1) % n] - v[i];
  return std::atan2(std::abs(cross(a, b)), a.dot(b));
}

/// Points at `n + 1` parameters along the boundary arc from vertex c0 to vertex c1 (CCW,
/// indices into v), with every polygon vertex strictly between them on a node.
std::vector<Vec2> arc_nodes(const std::vector<Vec2>& v, std::size_t c0, std::size_t c1, int n)
{
  const std::size_t nv = v.size();
  std::vector<std::size_t> ids{c0};
  for (std::size_t i = (c0 + 1) % nv; i != c1; i = (i + 1) % nv)
    ids.push_back(i);
  ids.push_back(c1);
  std::vector<double> s(ids.size(), 0.0);
  for (std::size_t k = 1; k < ids.size(); ++k)
    s[k] = s[k - 1] + (v[ids[k]] - v[ids[k - 1]]).norm();
  const double length = s.back();
  const std::size_t m = ids.size() - 2; // interior vertices
  // Node index of each arc vertex, strictly increasing, 0 and n at the ends.
  std::vector<int> k_of(ids.size());
  k_of.front() = 0;
  k_of.back() = n;
  for (std::size_t k = 1; k <= m; ++k)
    k_of[k] = std::clamp(round_ties_up(s[k] / length * n), 1, n - 1);
  for (std::size_t k = 1; k <= m; ++k)
    k_of[k] = std::max(k_of[k], k_of[k - 1] + 1);
  for (std::size_t k = m; k >= 1; --k)
    k_of[k] = std::min(k_of[k], k_of[k + 1] - 1);
  std::vector<Vec2> nodes(n + 1);
  for (std::size_t k = 0; k + 1 < ids.size(); ++k)
  {
    const int k0 = k_of[k], k1 = k_of[k + 1];
    for (int j = k0; j <= k1; ++j)
    {
      const double w = static_cast<double>(j - k0) / (k1 - k0);
      nodes[j] = (1.0 - w) * v[ids[k]] + w * v[ids[k + 1]];
    }
  }
  return nodes;
}

int interior_vertex_count(std::size_t nv, std::size_t c0, std::size_t c1)
{
  return static_cast<int>((c1 + nv - c0) % nv) - 1;
}

double arc_length(const std::vector<Vec2>& v, std::size_t c0, std::size_t c1)
{
  double l = 0.0;
  for (std::size_t i = c0; i != c1; i = (i + 1) % v.size())
    l += (v[(i + 1) % v.size()] - v[i]).norm();
  return l;
}

double corner_quality(const Vec2& p, const Vec2& a, const Vec2& b, double area)
{
  return cross(a - p, b - p) / area;
}

double cell_area(const QuadMesh& m, const std::array<unsigned, 4>& c)
{
  const Vec2 &p0 = m.nodes[c[0]], &p1 = m.nodes[c[1]], &p2 = m.nodes[c[2]], &p3 = m.nodes[c[3]];
  return 0.5 * cross(p3 - p0, p2 - p1);
}

} // namespace

double min_corner_quality(const QuadMesh& m)
{
  double q = std::numeric_limits<double>::infinity();
  for (const auto& c : m.cells)
  {
    const double area = cell_area(m, c);
    if (!(area > 0.0))
      return -1.0;
    const Vec2 &p0 = m.nodes[c[0]], &p1 = m.nodes[c[1]], &p2 = m.nodes[c[2]], &p3 = m.nodes[c[3]];
    // Counter-clockwise order around the cell: p0, p1, p3, p2.
    q = std::min({q, corner_quality(p0, p1, p2, area), corner_quality(p1, p3, p0, area),
                  corner_quality(p3, p2, p1, area), corner_quality(p2, p0, p3, area)});
  }
  return q;
}

QuadMesh make_structured_quad_mesh(const ConvexPolygon& polygon, int target_cells)
{
  require(target_cells >= 4, "crack mesh needs at least 4 elements per particle",
          "set crack.target_elements to 4 or more (the paper uses about 120)");
  std::vector<Vec2> v = polygon.vertices();
  if (v.size() == 3)
  {
    // Fourth corner at the middle of the longest edge.
    std::size_t longest = 0;
    for (std::size_t i = 1; i < 3; ++i)
      if ((v[(i + 1) % 3] - v[i]).norm() > (v[(longest + 1) % 3] - v[longest]).norm())
        longest = i;
    v.insert(v.begin() + longest + 1, 0.5 * (v[longest] + v[(longest + 1) % 3]));
  }
  const std::size_t nv = v.size();

  // Corner choice: exhaustive over the candidates, score = angle deviation from 90 degrees
  // plus imbalance of opposite sides. Ties (equal within kMeshTie: on a regular polygon the
  // rotations of the best square) go by the vertex order, counted from vertex `tie_origin`,
  // about 0.15 turn after the first: a polygon listed from a loaded vertex, as a Brazilian
  // disk is from its top, then gets its corners off the loads (a corner cell under a point
  // load is distorted: 10 % error in the disk's centre stress).
  const std::size_t tie_origin = (3 * nv + 10) / 20;
  auto tie_rank = [&](std::size_t i) { return (i + nv - tie_origin) % nv; };
  std::vector<std::size_t> candidates(nv);
  std::iota(candidates.begin(), candidates.end(), 0);
  if (nv > kMaxCornerCandidates)
  {
    // Sharpest first; equal angles (an integer key within kMeshTie, so that the order is a
    // strict weak one) in tie order.
    auto key = [&](std::size_t i) { return std::llround(interior_angle(v, i) / kMeshTie); };
    std::sort(candidates.begin(), candidates.end(),
              [&](std::size_t a, std::size_t b)
              { return std::pair(key(a), tie_rank(a)) < std::pair(key(b), tie_rank(b)); });
    candidates.resize(kMaxCornerCandidates);
    std::sort(candidates.begin(), candidates.end());
  }
  // The tie order of a corner set: where its first corner at or after tie_origin is.
  auto set_rank = [&](const std::array<std::size_t, 4>& k) {
    return std::min({tie_rank(k[0]), tie_rank(k[1]), tie_rank(k[2]), tie_rank(k[3])});
  };
  const std::size_t nc = candidates.size();
  double best = std::numeric_limits<double>::infinity();
  std::array<std::size_t, 4> corner{0, 1, 2, 3};
  for (std::size_t a = 0; a < nc; ++a)
    for (std::size_t b = a + 1; b < nc; ++b)
      for (std::size_t c = b + 1; c < nc; ++c)
        for (std::size_t d = c + 1; d < nc; ++d)
        {
          const std::array<std::size_t, 4> k{candidates[a], candidates[b], candidates[c],
                                             candidates[d]};
          double score = 0.0;
          std::array<double, 4> len{};
          for (int i = 0; i < 4; ++i)
          {
            const double dev = interior_angle(v, k[i]) - 0.5 * M_PI;
            score += dev * dev;
            len[i] = arc_length(v, k[i], k[(i + 1) % 4]);
          }
          const double b0 = std::log(len[0] / len[2]), b1 = std::log(len[1] / len[3]);
          score += b0 * b0 + b1 * b1;
          // The largest inscribed quadrilateral: the rectangle of a rectangle-like shape,
          // the square of a regular polygon (breaks the ties of the terms above).
          const double quad_area = 0.5 * std::abs(cross(v[k[2]] - v[k[0]], v[k[3]] - v[k[1]]));
          score += kInscribedAreaWeight * (1.0 - quad_area / polygon.area());
          if (score < best - kMeshTie ||
              (score <= best + kMeshTie && set_rank(k) < set_rank(corner)))
          {
            best = score;
            corner = k;
          }
        }

  // Cell counts.
  const double ls =
      0.5 * (arc_length(v, corner[0], corner[1]) + arc_length(v, corner[2], corner[3]));
  const double lt =
      0.5 * (arc_length(v, corner[1], corner[2]) + arc_length(v, corner[3], corner[0]));
  const int min_s = std::max({kMinCellsPerSide, interior_vertex_count(nv, corner[0], corner[1]) + 1,
                              interior_vertex_count(nv, corner[2], corner[3]) + 1});
  const int min_t = std::max({kMinCellsPerSide, interior_vertex_count(nv, corner[1], corner[2]) + 1,
                              interior_vertex_count(nv, corner[3], corner[0]) + 1});
  int n_t = std::max(min_t, round_ties_up(std::sqrt(target_cells * lt / ls)));
  int n_s = std::max(min_s, round_ties_up(static_cast<double>(target_cells) / n_t));

  const std::vector<Vec2> bottom = arc_nodes(v, corner[0], corner[1], n_s);
  const std::vector<Vec2> right = arc_nodes(v, corner[1], corner[2], n_t);
  const std::vector<Vec2> top_rev = arc_nodes(v, corner[2], corner[3], n_s);
  const std::vector<Vec2> left_rev = arc_nodes(v, corner[3], corner[0], n_t);

  QuadMesh mesh;
  mesh.n_s = n_s;
  mesh.n_t = n_t;
  mesh.nodes.resize(static_cast<std::size_t>((n_s + 1) * (n_t + 1)));
  auto id = [&](int i, int j) { return static_cast<unsigned>(j * (n_s + 1) + i); };
  const Vec2 p00 = bottom.front(), p10 = bottom.back(), p11 = top_rev.front(), p01 = top_rev.back();
  for (int j = 0; j <= n_t; ++j)
    for (int i = 0; i <= n_s; ++i)
    {
      const double xi = static_cast<double>(i) / n_s, eta = static_cast<double>(j) / n_t;
      const Vec2 b = bottom[i], t = top_rev[n_s - i], l = left_rev[n_t - j], r = right[j];
      Vec2 x = (1 - eta) * b + eta * t + (1 - xi) * l + xi * r -
               ((1 - xi) * (1 - eta) * p00 + xi * (1 - eta) * p10 + xi * eta * p11 +
                (1 - xi) * eta * p01);
      if (i == 0)
        x = l;
      else if (i == n_s)
        x = r;
      else if (j == 0)
        x = b;
      else if (j == n_t)
        x = t;
      mesh.nodes[id(i, j)] = x;
    }
  for (int j = 0; j < n_t; ++j)
    for (int i = 0; i < n_s; ++i)
      mesh.cells.push_back({id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)});

  while (min_corner_quality(mesh) < -kFoldTolerance && mesh.smoothing_sweeps < kMaxSmoothingSweeps)
  {
    for (int j = 1; j < n_t; ++j)
      for (int i = 1; i < n_s; ++i)
        mesh.nodes[id(i, j)] = 0.25 * (mesh.nodes[id(i - 1, j)] + mesh.nodes[id(i + 1, j)] +
                                       mesh.nodes[id(i, j - 1)] + mesh.nodes[id(i, j + 1)]);
    ++mesh.smoothing_sweeps;
  }
  require(min_corner_quality(mesh) >= -kFoldTolerance,
          "could not build a valid structured crack mesh for a particle",
          "this is a bug for a convex polygon; report the polygon's vertices",
          "make_structured_quad_mesh");
  return mesh;
}

CellMesh make_structured_mesh(const ConvexPolygon& polygon, int target_cells, bool triangles)
{
  CellMesh out;
  out.triangles = triangles;
  QuadMesh quads = make_structured_quad_mesh(
      polygon, triangles ? std::max(4, (target_cells + 1) / 2) : target_cells);
  out.nodes = std::move(quads.nodes);
  for (std::size_t k = 0; k < quads.cells.size(); ++k)
  {
    const auto& c = quads.cells[k];
    if (!triangles)
    {
      out.cells.push_back({c[0], c[1], c[2], c[3]});
      continue;
    }
    // Counter-clockwise corners p0 p1 p3 p2; diagonal 0-3 or 1-2.
    const Vec2 &p0 = out.nodes[c[0]], &p1 = out.nodes[c[1]], &p2 = out.nodes[c[2]],
               &p3 = out.nodes[c[3]];
    const double d03 = std::min(cross(p1 - p0, p3 - p0), cross(p3 - p0, p2 - p0));
    const double d12 = std::min(cross(p1 - p0, p2 - p0), cross(p3 - p1, p2 - p1));
    // Equal within kMeshTie (relative; a symmetric cell): alternating with the cell's
    // parity, so that a symmetric region gets criss-crossed diagonals, not all one way (a
    // one-way triangulation is anisotropic: -39 % in the Brazilian disk's centre sigma_x at 50
    // p1 triangles, against -9 % criss-crossed).
    const double tie = kMeshTie * (std::abs(d03) + std::abs(d12));
    const std::size_t i = k % static_cast<std::size_t>(quads.n_s),
                      j = k / static_cast<std::size_t>(quads.n_s);
    const bool take_03 = std::abs(d03 - d12) <= tie ? (i + j) % 2 == 0 : d03 > d12;
    if (take_03)
    {
      out.cells.push_back({c[0], c[1], c[3]});
      out.cells.push_back({c[0], c[3], c[2]});
    }
    else
    {
      out.cells.push_back({c[0], c[1], c[2]});
      out.cells.push_back({c[1], c[3], c[2]});
    }
  }
  return out;
}

} // namespace rubble::fem
