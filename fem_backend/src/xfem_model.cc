// XfemModel: one particle's Heaviside-enriched FE model on deal.II (see xfem_solver.h).
//
// The stages, in the order a solve needs them:
//   build_mesh        structured quads -> dealii::Triangulation, per-cell geometry
//   set_crack         trace the crack polyline onto the cells: cut cells (sub-cell
//                     quadrature), touched cells, node sides H(x_J), enriched nodes
//   setup_system      active FE index per cell, DoFs, constraints, sparsity, assembly,
//                     UMFPACK factorization, stress-recovery matrices
//   solve             loads -> right-hand side, back substitution, element stresses
#include "rubble/error.h"
#include "rubble/fem/structured_mesh.h"
#include "rubble/fem/unstructured_mesh.h"
#include "rubble/fem/xfem_solver.h"

#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/quadrature.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_nothing.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/tria.h>
#include <deal.II/hp/fe_collection.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>
#include <limits>

namespace rubble::fem
{
namespace
{
namespace d2 = dealii;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// A cut whose smaller side has less than this fraction of the reference cell is no cut:
/// the crack runs along an edge or through a node of that cell. Reason: such a sliver carries
/// no stiffness worth integrating; the enrichment test then decides from the cell sides.
constexpr double kCutAreaTolerance = 1e-9;

/// A crack piece shorter than this (x element size) inside a cell does not cut it. Reason:
/// pieces that only graze a cell's corner or edge are ~1e-9 long (the on-boundary band);
/// 1e-6 is far above that and far below any real crossing.
constexpr double kMinChord = 1e-6;

/// Gauss points per boundary face piece of a spread load. Reason: the traction is uniform and
/// the shape functions along a straight face are linear (Q1) or quadratic (Q2): 2 points
/// integrate up to cubics exactly.
constexpr unsigned kLoadGauss = 2;

/// Scalar shape functions per cell at most: FE_Q(2) has 9 (FE_Q(1) 4, FE_SimplexP(1) 3,
/// FE_SimplexP(2) 6).
constexpr unsigned kMaxShape = 9;

/// Local DoFs of an enriched cell at most: kMaxShape nodes x (2 standard + 2 enriched).
constexpr unsigned kMaxLocalDofs = 4 * kMaxShape;

/// Newton iterations at most for the inverse of the bilinear map. Reason: it converges
/// quadratically from the cell centre for convex cells; 20 is far beyond what is needed.
constexpr int kMaxInverseMapIterations = 20;

/// Newton stops below this change of reference coordinates. Reason: 1e-14 is a few ulps of 1.
constexpr double kInverseMapTolerance = 1e-14;

/// Step (x element size) from a tip into the next cell when finding that cell. Reason: far
/// above the rounding of tip positions (1e-15), far below an element (1).
constexpr double kProbeStep = 1e-6;

/// Gauss points per direction on each collapsed sub-triangle of a cut quadrilateral of
/// degree 1 (one more for degree 2). Reason: on a non-affine cell the integrand is rational
/// in real space; 4 x 4 makes the patch test with a crack exact to 2e-11 relative on a
/// distorted mesh (3 x 3: 2e-8). On a triangle (affine) degree + 1 points integrate the
/// polynomial integrand exactly (it has degree 2 (p - 1), times the collapse's linear factor).
constexpr unsigned kSubTriangleGauss = 4;

/// The same for gmsh's recombined quadrilaterals, which are far less affine than the
/// structured ones: the patch test with a crack measured 4e-5 relative at 4 x 4, 7e-7 at
/// 6 x 6, 1e-8 at 8 x 8 and below 1e-9 at 12 x 12. Only cut cells pay for it.
constexpr unsigned kSubTriangleGaussUnstructured = 12;

/// Quadrature points of one cell in one flat array: per point jxw, x, y, then the scalar
/// shape values N_k and their real-space gradients (d/dx for all k, then d/dy), k < nk.
/// One layout for the standard and the cut-cell quadratures; kept flat so that a cached
/// particle of Q1 cells costs what it did with fixed arrays. The standard points' values N_k
/// are those of the reference cell, the same for every cell: they are kept once per model
/// (Impl::ref_N), and only a cut cell's sub-cell points carry their own, after the gradients.
/// Reason: 6 % of a cached 120-cell model.
struct QView
{
  const double* p;
  unsigned nk;
  const double* n; ///< N_k of this point
  double jxw() const { return p[0]; }
  Vec2 x() const { return Vec2(p[1], p[2]); }
  double N(unsigned k) const { return n[k]; }
  Vec2 grad(unsigned k) const { return Vec2(p[3 + k], p[3 + nk + k]); }
};

/// Doubles per point: jxw, x, y, the gradients, and (`with_values`: sub-cell points) N_k.
constexpr unsigned q_stride(unsigned nk, bool with_values)
{
  return 3 + (with_values ? 3 : 2) * nk;
}

struct CellCrack
{
  enum State
  {
    untouched,
    touched, // crack on its boundary (edge or node), not through its interior
    cut
  } state = untouched;
  int side = 1;             // H of the whole cell when not cut
  Vec2 a{0, 0}, b{0, 0};    // chord, in path order
  std::vector<double> quad; // sub-cell quadrature when cut (QView layout)
  std::vector<int> quad_H;  // Heaviside value at each of its points
  double area_plus = 0.0, area_minus = 0.0;
};

/// The state of every cell of a model without a crack (XfemModel::Impl::crack_cells empty).
const CellCrack kUncrackedCell{};

/// A contiguous run of unsigned values, for range-for (C++17 has no std::span).
struct IndexRange
{
  const unsigned* first;
  const unsigned* last;
  const unsigned* begin() const { return first; }
  const unsigned* end() const { return last; }
};

Vec2 to_vec(const d2::Point<2>& p)
{
  return Vec2(p[0], p[1]);
}

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b)
{
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

/// The part of the convex polygon `poly` with sign * dist >= 0, dist(x) = n.(x - p0).
std::vector<Vec2> clip_half_plane(const std::vector<Vec2>& poly, const Vec2& p0, const Vec2& n,
                                  double sign)
{
  std::vector<Vec2> out;
  const std::size_t m = poly.size();
  for (std::size_t i = 0; i < m; ++i)
  {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % m];
    const double dp = sign * n.dot(p - p0), dq = sign * n.dot(q - p0);
    if (dp >= 0.0)
      out.push_back(p);
    if ((dp > 0.0 && dq < 0.0) || (dp < 0.0 && dq > 0.0))
      out.push_back(p + dp / (dp - dq) * (q - p));
  }
  return out;
}

bool is_simplex(ElementType e)
{
  return e == ElementType::p1 || e == ElementType::p2;
}

unsigned element_degree(ElementType e)
{
  return e == ElementType::q2 || e == ElementType::p2 ? 2 : 1;
}

/// The finite elements and mapping of one element type, built once per process and shared
/// (read-only) by every model: constructing FE_Q and the two FESystems cost about a quarter
/// of a first analysis (measured with callgrind on the 120-cell benchmark particle).
/// deal.II's element, mapping and hp::FECollection objects are safe to use from several
/// threads at once for reading (FEValues keeps its own scratch data).
struct SharedElement
{
  std::unique_ptr<d2::Mapping<2>> mapping;  // MappingQ(1) or MappingFE(FE_SimplexP(1))
  std::unique_ptr<d2::FiniteElement<2>> fe; // FE_Q(degree) or FE_SimplexP(degree)
  d2::hp::FECollection<2> fe_collection;    // {FESystem(FE,2,FE_Nothing,2), FESystem(FE,2,FE,2)}
  std::array<std::vector<int>, 2> local_comp, local_k; // per fe index: component, shape index

  SharedElement(bool simplex, unsigned degree)
  {
    if (simplex)
    {
      mapping = std::make_unique<d2::MappingFE<2>>(d2::FE_SimplexP<2>(1));
      fe = std::make_unique<d2::FE_SimplexP<2>>(degree);
    }
    else
    {
      mapping = std::make_unique<d2::MappingQ<2>>(1);
      fe = std::make_unique<d2::FE_Q<2>>(degree);
    }
    const d2::ReferenceCell cell_type =
        simplex ? d2::ReferenceCells::Triangle : d2::ReferenceCells::Quadrilateral;
    fe_collection.push_back(d2::FESystem<2>(*fe, 2, d2::FE_Nothing<2>(cell_type, 1, true), 2));
    fe_collection.push_back(d2::FESystem<2>(*fe, 2, *fe, 2));
    for (unsigned f = 0; f < 2; ++f)
      for (unsigned i = 0; i < fe_collection[f].n_dofs_per_cell(); ++i)
      {
        const auto ci = fe_collection[f].system_to_component_index(i);
        local_comp[f].push_back(static_cast<int>(ci.first));
        local_k[f].push_back(static_cast<int>(ci.second));
      }
  }
};

const SharedElement& shared_element(bool simplex, unsigned degree)
{
  // deal.II's own task parallelism (TBB tasks inside FE construction, distribute_dofs,
  // ...) costs more than it saves on a particle of ~100 cells, and the crack solver already
  // analyses particles on several threads: deal.II runs its tasks inline.
  static const bool serial = []
  {
    d2::MultithreadInfo::set_thread_limit(1);
    return true;
  }();
  (void)serial;
  static const SharedElement q1(false, 1), q2(false, 2), p1(true, 1), p2(true, 2);
  return simplex ? (degree == 1 ? p1 : p2) : (degree == 1 ? q1 : q2);
}

double polygon_area(const std::vector<Vec2>& p)
{
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

} // namespace

struct XfemModel::Impl
{
  // --- definition ---
  ConvexPolygon shape;
  CrackDef def;
  XfemOptions options;
  double thickness;
  Mat3 D; // Pa, Voigt (xx, yy, xy engineering)
  HoekBrown hb;

  // --- element (CrackDef::element) ---
  bool simplex = false; // triangles (p1, p2) or quadrilaterals (q1, q2)
  unsigned degree = 1;
  unsigned nv = 4; // vertices per cell
  unsigned nk = 4; // scalar shape functions per cell
  unsigned n_vertices = 0;

  // --- deal.II objects ---
  // The triangulation and DoF handler are needed only to set a system up (the DoFs of a
  // changed enrichment, a cut cell's sub-quadrature); a cached model drops them between
  // analyses (release_setup_objects) and ensure_setup_objects() makes them again from `nodes`
  // and `cells`, in the same order, so that the DoFs come out the same. Reason: 13 % of a
  // cached model (the 120-cell grain of bench_xfem), re-made only when a crack grows.
  std::unique_ptr<d2::Triangulation<2>> tria;
  const SharedElement& element;
  const d2::Mapping<2>& mapping;         // MappingQ(1) or MappingFE(FE_SimplexP(1))
  const d2::FiniteElement<2>& fe_scalar; // FE_Q(degree) or FE_SimplexP(degree)
  const d2::hp::FECollection<2>& fe_collection;
  std::unique_ptr<d2::DoFHandler<2>> dof_handler;
  const std::array<std::vector<int>, 2>&local_comp, &local_k; // per fe index: component, shape
  d2::AffineConstraints<double> constraints;
  // The assembled matrices live only while the system is set up: once K_cond is factorized
  // and the rows of K_full that give the reactions are copied (reaction_rows), both are
  // released with their sparsity, a quarter of a cached model's memory (issue 16: the
  // 120-cell grain of bench_xfem 352 -> 261 kB). A changed crack or support sets them up again.
  d2::SparsityPattern sparsity;
  d2::SparseMatrix<double> K_full, K_cond;
  /// Per constrained DoF, in the order compute_reactions() visits them (node, component):
  /// its row of K_full, in deal.II's order (diagonal first, then ascending columns), so that
  /// the reactions are summed exactly as from K_full itself.
  struct ReactionRow
  {
    unsigned node;
    int comp;
    unsigned dof;
    unsigned begin, end; // into reaction_column / reaction_value
  };
  std::vector<ReactionRow> reaction_rows;
  std::vector<unsigned> reaction_column;
  std::vector<double> reaction_value;
  // Factorization of the condensed matrix. Eigen's simplicial LDL^T (AMD ordering) rather
  // than deal.II's SparseDirectUMFPACK: measured on the 120-cell benchmark particle, UMFPACK's
  // solve (with its iterative refinement) took ~30 us of a 56 us re-analysis.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::VectorXd solution;
  d2::Vector<double> f_inhom, rhs_full, rhs, u;
  std::array<d2::Vector<double>, 3> f_body; // unit Fx, Fy, Mz inertia-relief loads
  struct CondenseEntry
  {
    unsigned row;
    std::vector<std::pair<unsigned, double>> entries;
  };
  std::vector<CondenseEntry> condense_lines;

  // --- mesh ---
  std::vector<Vec2> nodes;
  // Nodes: the mesh vertices first (their deal.II vertex indices), then for degree 2 one
  // node per edge and (quadrilaterals) one per cell: the support points of fe_scalar.
  std::vector<std::array<unsigned, 4>> cells; // vertices (lexicographic; triangles: 3, ccw)
  std::vector<std::array<unsigned, kMaxShape>> cell_nodes;      // node of each shape function
  std::vector<d2::DoFHandler<2>::active_cell_iterator> cell_it; // while tria exists
  std::vector<unsigned char> cell_fe; // active FE index per cell: 1 enriched (setup_system)
  unsigned n_dofs = 0;                // of the system set up last
  std::vector<Vec2> cell_centroid;
  std::vector<double> cell_area;
  std::vector<double> cell_reach; // largest distance from the centroid to a vertex
  unsigned nq = 0;                // standard quadrature points per cell
  // QGauss(degree + 1) / QGaussSimplex(degree + 1) in every cell, QView layout (fill_cell_points).
  // Released between analyses under a budget and made again on first use (standard_points()):
  // an analysis whose cells all hold by their averages does not read it. Reason: 25 % of a
  // cached 120-cell model.
  mutable std::vector<double> cell_quad;
  std::vector<Vec2> ref_points;    // the reference cell's quadrature points
  std::vector<double> ref_weights; // and weights
  std::vector<double> ref_N;       // N_k at those points (nq x nk), the same in every cell
  std::vector<Vec2> ref_grad;      // reference gradients of N_k there (nq x nk)
  // The cells around each node, in increasing order: node_cell_list[node_cell_offset[n] ..
  // node_cell_offset[n + 1]) (one array rather than a vector per node: 5 -> 2.5 kB of a cached
  // 120-cell model).
  std::vector<unsigned> node_cell_offset, node_cell_list;
  IndexRange node_cells(unsigned n) const
  {
    const unsigned* b = node_cell_list.data();
    return {b + node_cell_offset[n], b + node_cell_offset[n + 1]};
  }
  struct BoundaryFace
  {
    unsigned cell;
    Vec2 p0, p1; // real
    Vec2 u0, u1; // reference
  };
  std::vector<BoundaryFace> boundary_faces;
  Vec2 centroid{0, 0};
  double area = 0.0, polar = 0.0, h = 0.0;

  // --- crack state ---
  std::vector<Vec2> path;
  // Per cell, empty while no cell is touched by a crack (crack_cell() then gives
  // kUncrackedCell). Reason: most cached models have no crack, and the per-cell states were
  // 6 % of a cached 120-cell model.
  std::vector<CellCrack> crack_cells;
  bool crack_set = false; // set_crack() has run
  const CellCrack& crack_cell(unsigned c) const
  {
    return crack_cells.empty() ? kUncrackedCell : crack_cells[c];
  }
  std::vector<int> node_H;
  std::vector<char> node_enriched;
  int removed = 0;

  // --- supports ---
  enum class Support
  {
    inertia_relief,
    statically_determinate,
    prescribed
  } support = Support::inertia_relief;
  std::vector<PrescribedDisplacement> prescribed;
  std::array<unsigned, 2> support_nodes{UINT32_MAX, UINT32_MAX}; // pin, roller
  Vec2 roller_normal{0, 1};

  // --- system ---
  bool dirty = true;
  int n_factorizations = 0;
  std::vector<unsigned> cell_dof_offset;
  std::vector<d2::types::global_dof_index> cell_dofs;
  std::vector<std::array<unsigned, 4>> node_dof; // per node, 4 components, UINT32_MAX if none
  // Per cell, the stress-recovery operator (3 x n_local, row-major), at
  // cell_S[3 * cell_dof_offset[c]]: one array (no vector per cell).
  std::vector<double> cell_S;
  std::vector<ElementResult> results;
  Reactions reactions;

  Impl(const ConvexPolygon& s, const MaterialDef& m, double t, const CrackDef& d,
       const XfemOptions& o)
      : shape(s), def(d), options(o), thickness(t), simplex(is_simplex(d.element)),
        degree(element_degree(d.element)), nv(simplex ? 3 : 4),
        element(shared_element(simplex, degree)), mapping(*element.mapping), fe_scalar(*element.fe),
        fe_collection(element.fe_collection), local_comp(element.local_comp),
        local_k(element.local_k)
  {
    nk = fe_scalar.n_dofs_per_cell();
    require(m.youngs_modulus > 0.0 && std::isfinite(m.youngs_modulus),
            "material '" + m.name + "' needs a positive Young's modulus", "set youngs_modulus");
    require(m.poisson_ratio >= 0.0 && m.poisson_ratio < 0.5,
            "material '" + m.name + "' needs 0 <= Poisson's ratio < 0.5", "set poisson_ratio");
    require(m.ucs > 0.0 && m.hoek_brown_mi > 0.0,
            "material '" + m.name + "' needs positive ucs and hoek_brown_mi",
            "set ucs and hoek_brown_mi");
    require(t > 0.0 && std::isfinite(t), "crack analysis needs a positive thickness",
            "set dem.thickness_m");
    hb.sigma_ci = m.ucs;
    hb.m_i = m.hoek_brown_mi;
    const double E = m.youngs_modulus, nu = m.poisson_ratio;
    D.setZero();
    if (d.plane == PlaneModel::stress)
    {
      const double c = E / (1.0 - nu * nu);
      D << c, c * nu, 0, c * nu, c, 0, 0, 0, c * 0.5 * (1.0 - nu);
    }
    else
    {
      const double c = E / ((1.0 + nu) * (1.0 - 2.0 * nu));
      D << c * (1 - nu), c * nu, 0, c * nu, c * (1 - nu), 0, 0, 0, c * 0.5 * (1.0 - 2.0 * nu);
    }
    support = d.support == SupportScheme::inertia_relief ? Support::inertia_relief
                                                         : Support::statically_determinate;

    build_mesh();
    set_crack({});
  }

  // ---------------------------------------------------------------------------------------
  // Mesh
  // ---------------------------------------------------------------------------------------
  void build_mesh()
  {
    const CellMesh mesh = def.mesh == MeshKind::unstructured
                              ? make_unstructured_mesh(shape, def.target_elements, simplex)
                              : make_structured_mesh(shape, def.target_elements, simplex);
    make_setup_objects(mesh.nodes.data(), mesh.nodes.size(), mesh.cells);
    const auto& tv = tria->get_vertices();
    nodes.clear();
    for (const auto& p : tv)
      nodes.push_back(to_vec(p));
    n_vertices = static_cast<unsigned>(nodes.size());

    const d2::Quadrature<2> gauss = simplex ? d2::Quadrature<2>(d2::QGaussSimplex<2>(degree + 1))
                                            : d2::Quadrature<2>(d2::QGauss<2>(degree + 1));
    nq = gauss.size();
    ref_points.clear();
    ref_weights.clear();
    ref_N.clear();
    ref_grad.clear();
    for (unsigned p = 0; p < nq; ++p)
    {
      ref_points.push_back(to_vec(gauss.point(p)));
      ref_weights.push_back(gauss.weight(p));
      for (unsigned k = 0; k < nk; ++k)
      {
        ref_N.push_back(fe_scalar.shape_value(k, gauss.point(p)));
        ref_grad.push_back(to_vec(d2::Point<2>(fe_scalar.shape_grad(k, gauss.point(p)))));
      }
    }
    const auto& unit_support = fe_scalar.get_unit_support_points();
    // Degree 2: shape function nv + l is the node of line l, nv + n_lines the cell's own.
    std::vector<unsigned> line_node(tria->n_raw_lines(), UINT32_MAX);
    const unsigned stride = q_stride(nk, false);
    for (const auto& cell : dof_handler->active_cell_iterators())
    {
      const unsigned c = static_cast<unsigned>(cell_it.size());
      cell_it.push_back(cell);
      std::array<unsigned, 4> v{UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX};
      for (unsigned k = 0; k < nv; ++k)
        v[k] = cell->vertex_index(k);
      cells.push_back(v);
      std::array<unsigned, kMaxShape> cn{};
      for (unsigned k = 0; k < nk; ++k)
      {
        if (k < nv)
          cn[k] = v[k];
        else if (k < nv + cell->n_lines())
        {
          unsigned& id = line_node[cell->line(k - nv)->index()];
          if (id == UINT32_MAX)
          {
            id = static_cast<unsigned>(nodes.size());
            nodes.push_back(Vec2::Zero());
          }
          cn[k] = id;
        }
        else
        {
          cn[k] = static_cast<unsigned>(nodes.size());
          nodes.push_back(Vec2::Zero());
        }
        if (k >= nv)
          nodes[cn[k]] = from_unit(c, to_vec(unit_support[k]));
      }
      cell_nodes.push_back(cn);
      double a = 0.0;
      Vec2 xc(0, 0);
      const std::size_t base = cell_quad.size();
      cell_quad.resize(base + nq * stride);
      fill_cell_points(c, &cell_quad[base]);
      for (unsigned p = 0; p < nq; ++p)
      {
        const double* q = &cell_quad[base + p * stride];
        a += q[0];
        xc += q[0] * Vec2(q[1], q[2]);
      }
      cell_area.push_back(a);
      cell_centroid.push_back(xc / a);
      double reach = 0.0;
      for (unsigned k = 0; k < nv; ++k)
        reach = std::max(reach, (nodes[v[k]] - xc / a).norm());
      cell_reach.push_back(reach);
      max_reach = std::max(max_reach, reach);
      area += a;
      centroid += xc;
      const d2::ReferenceCell rc = cell->reference_cell();
      for (unsigned f = 0; f < cell->n_faces(); ++f)
        if (cell->face(f)->at_boundary())
        {
          const unsigned i0 = rc.face_to_cell_vertices(f, 0, 1);
          const unsigned i1 = rc.face_to_cell_vertices(f, 1, 1);
          const auto u0 = rc.template vertex<2>(i0);
          const auto u1 = rc.template vertex<2>(i1);
          boundary_faces.push_back({c, nodes[v[i0]], nodes[v[i1]], to_vec(u0), to_vec(u1)});
        }
    }
    cell_fe.assign(cells.size(), 0);
    node_cell_offset.assign(nodes.size() + 1, 0);
    for (unsigned c = 0; c < cells.size(); ++c)
      for (unsigned k = 0; k < nk; ++k)
        ++node_cell_offset[cell_nodes[c][k] + 1];
    for (std::size_t n = 0; n < nodes.size(); ++n)
      node_cell_offset[n + 1] += node_cell_offset[n];
    node_cell_list.resize(node_cell_offset.back());
    {
      std::vector<unsigned> fill(node_cell_offset.begin(), node_cell_offset.end() - 1);
      for (unsigned c = 0; c < cells.size(); ++c)
        for (unsigned k = 0; k < nk; ++k)
          node_cell_list[fill[cell_nodes[c][k]]++] = c;
    }
    centroid /= area;
    for (std::size_t i = 0; i < cell_quad.size(); i += stride)
      polar += cell_quad[i] * (Vec2(cell_quad[i + 1], cell_quad[i + 2]) - centroid).squaredNorm();
    h = std::sqrt(area / static_cast<double>(cells.size()));
  }

  /// Jacobian d x / d u of the (bilinear or affine) map of cell c at reference point u.
  Mat2 jacobian(unsigned c, const Vec2& u) const
  {
    const auto& v = cells[c];
    Mat2 J;
    if (nv == 3)
    {
      J.col(0) = nodes[v[1]] - nodes[v[0]];
      J.col(1) = nodes[v[2]] - nodes[v[0]];
      return J;
    }
    const double s = u.x(), t = u.y();
    J.col(0) = (1 - t) * (nodes[v[1]] - nodes[v[0]]) + t * (nodes[v[3]] - nodes[v[2]]);
    J.col(1) = (1 - s) * (nodes[v[2]] - nodes[v[0]]) + s * (nodes[v[3]] - nodes[v[1]]);
    return J;
  }

  /// Reference coordinates of `x` in cell c (affine map inverted directly, bilinear map by
  /// Newton).
  Vec2 to_unit(unsigned c, const Vec2& x) const
  {
    if (nv == 3)
      return jacobian(c, Vec2::Zero()).inverse() * (x - nodes[cells[c][0]]);
    Vec2 u(0.5, 0.5);
    for (int it = 0; it < kMaxInverseMapIterations; ++it)
    {
      const Vec2 du = jacobian(c, u).partialPivLu().solve(from_unit(c, u) - x);
      u -= du;
      if (du.norm() < kInverseMapTolerance)
        break;
    }
    return u;
  }

  Vec2 from_unit(unsigned c, const Vec2& u) const
  {
    const auto& v = cells[c];
    const double s = u.x(), t = u.y();
    if (nv == 3)
      return (1 - s - t) * nodes[v[0]] + s * nodes[v[1]] + t * nodes[v[2]];
    return (1 - s) * (1 - t) * nodes[v[0]] + s * (1 - t) * nodes[v[1]] + (1 - s) * t * nodes[v[2]] +
           s * t * nodes[v[3]];
  }

  /// Cell corners counter-clockwise (the first nv of them).
  std::array<Vec2, 4> ccw(unsigned c) const
  {
    const auto& v = cells[c];
    if (nv == 3)
      return {nodes[v[0]], nodes[v[1]], nodes[v[2]], nodes[v[2]]};
    return {nodes[v[0]], nodes[v[1]], nodes[v[3]], nodes[v[2]]};
  }

  /// Sub-cell quadrature point p of `fv` in the QView layout at q, with its values N_k.
  void store_point(const d2::FEValues<2>& fv, unsigned p, double* q) const
  {
    q[0] = fv.JxW(p);
    q[1] = fv.quadrature_point(p)[0];
    q[2] = fv.quadrature_point(p)[1];
    for (unsigned k = 0; k < nk; ++k)
    {
      const auto g = fv.shape_grad(k, p);
      q[3 + k] = g[0];
      q[3 + nk + k] = g[1];
      q[3 + 2 * nk + k] = fv.shape_value(k, p);
    }
  }

  /// The standard quadrature points of cell c in the QView layout (no values), from the
  /// cell's map (jacobian(), from_unit()) and the reference cell's gradients: the same
  /// numbers whenever they are made, so that cell_quad can be dropped and made again.
  void fill_cell_points(unsigned c, double* q) const
  {
    const unsigned stride = q_stride(nk, false);
    for (unsigned p = 0; p < nq; ++p, q += stride)
    {
      const Vec2& u = ref_points[p];
      const Mat2 J = jacobian(c, u);
      const Mat2 Jinv_t = J.inverse().transpose();
      const Vec2 x = from_unit(c, u);
      q[0] = ref_weights[p] * J.determinant();
      q[1] = x.x();
      q[2] = x.y();
      for (unsigned k = 0; k < nk; ++k)
      {
        const Vec2 g = Jinv_t * ref_grad[p * nk + k];
        q[3 + k] = g.x();
        q[3 + nk + k] = g.y();
      }
    }
  }

  /// cell_quad, made again if it was released (release_setup_objects).
  const std::vector<double>& standard_points() const
  {
    if (cell_quad.empty())
    {
      const unsigned stride = q_stride(nk, false);
      cell_quad.resize(cells.size() * nq * stride);
      for (unsigned c = 0; c < cells.size(); ++c)
        fill_cell_points(c, &cell_quad[c * nq * stride]);
    }
    return cell_quad;
  }

  /// The points of cell c's quadrature (`use_sub`: its sub-cell points), their count and stride.
  struct CellPoints
  {
    const double* data;
    std::size_t n;
    unsigned stride;
    bool own_values;
  };
  CellPoints cell_points(unsigned c, bool use_sub) const
  {
    if (use_sub)
      return {crack_cell(c).quad.data(), crack_cell(c).quad_H.size(), q_stride(nk, true), true};
    const unsigned stride = q_stride(nk, false);
    return {&standard_points()[c * nq * stride], nq, stride, false};
  }
  QView point(const CellPoints& cp, std::size_t q) const
  {
    const double* p = cp.data + q * cp.stride;
    return QView{p, nk, cp.own_values ? p + 3 + 2 * nk : &ref_N[q * nk]};
  }

  /// Real-space shape values and gradients of cell c at reference point u.
  void shape_at(unsigned c, const Vec2& u, std::array<double, kMaxShape>& N,
                std::array<Vec2, kMaxShape>& grad) const
  {
    const Mat2 Jinv_t = jacobian(c, u).inverse().transpose();
    const d2::Point<2> up(u.x(), u.y());
    for (unsigned k = 0; k < nk; ++k)
    {
      N[k] = fe_scalar.shape_value(k, up);
      grad[k] = Jinv_t * to_vec(d2::Point<2>(fe_scalar.shape_grad(k, up)));
    }
  }

  /// Smallest signed distance (inside positive) from x to the edges of cell c.
  double inside_margin(unsigned c, const Vec2& x) const
  {
    const auto p = ccw(c);
    double m = std::numeric_limits<double>::infinity();
    for (unsigned i = 0; i < nv; ++i)
    {
      const Vec2 e = p[(i + 1) % nv] - p[i];
      m = std::min(m, cross(e, x - p[i]) / e.norm());
    }
    return m;
  }

  int find_cell(const Vec2& x) const
  {
    int best = -1;
    double margin = -kOnBoundaryTolerance * h;
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      const double m = inside_margin(c, x);
      if (m > margin)
      {
        margin = m;
        best = static_cast<int>(c);
      }
    }
    return best;
  }

  /// Parameter range [t0, t1] of the segment a + t (b - a), t in [0, 1], inside cell c
  /// (edges widened by the on-boundary tolerance). False if it misses.
  bool clip_segment(unsigned c, const Vec2& a, const Vec2& b, double& t0, double& t1,
                    double widen) const
  {
    const auto p = ccw(c);
    const Vec2 d = b - a;
    t0 = 0.0;
    t1 = 1.0;
    const double tol = widen * h;
    for (unsigned i = 0; i < nv; ++i)
    {
      const Vec2 e = p[(i + 1) % nv] - p[i];
      const Vec2 n = Vec2(e.y(), -e.x()) / e.norm(); // outward
      const double num = n.dot(a - p[i]) - tol;      // <= 0 inside
      const double den = n.dot(d);
      if (std::abs(den) < 1e-300)
      {
        if (num > 0.0)
          return false;
        continue;
      }
      const double t = -num / den;
      if (den > 0.0)
        t1 = std::min(t1, t);
      else
        t0 = std::max(t0, t);
    }
    return t1 > t0;
  }

  Vec2 exit_point(unsigned c, const Vec2& x, const Vec2& d) const
  {
    const auto p = ccw(c);
    double t_exit = std::numeric_limits<double>::infinity();
    for (unsigned i = 0; i < nv; ++i)
    {
      const Vec2 e = p[(i + 1) % nv] - p[i];
      const Vec2 n = Vec2(e.y(), -e.x()) / e.norm();
      const double den = n.dot(d);
      if (den > 0.0)
        t_exit = std::min(t_exit, std::max(0.0, -n.dot(x - p[i]) / den));
    }
    return std::isfinite(t_exit) ? Vec2(x + t_exit * d) : x;
  }

  bool on_boundary(const Vec2& x) const
  {
    const auto& v = shape.vertices();
    for (std::size_t i = 0; i < v.size(); ++i)
      if (distance_to_segment(x, v[i], v[(i + 1) % v.size()]) < kOnBoundaryTolerance * h)
        return true;
    return false;
  }

  // ---------------------------------------------------------------------------------------
  // Crack
  // ---------------------------------------------------------------------------------------
  /// H(x): +1 on the left of the nearest crack segment (and on it), -1 on its right.
  int side_of(const Vec2& x) const
  {
    if (path.size() < 2)
      return 1;
    double best = std::numeric_limits<double>::infinity();
    int side = 1;
    for (std::size_t s = 0; s + 1 < path.size(); ++s)
    {
      const double dist = distance_to_segment(x, path[s], path[s + 1]);
      if (dist < best - 1e-15 * h)
      {
        best = dist;
        const double c = cross(path[s + 1] - path[s], x - path[s]);
        side = c >= 0.0 ? 1 : -1;
      }
    }
    return side;
  }

  double distance_to_path(const Vec2& x) const
  {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s + 1 < path.size(); ++s)
      best = std::min(best, distance_to_segment(x, path[s], path[s + 1]));
    return best;
  }

  bool on_some_edge(const Vec2& x) const
  {
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      const auto p = ccw(c);
      for (unsigned i = 0; i < nv; ++i)
        if (distance_to_segment(x, p[i], p[(i + 1) % nv]) < kOnBoundaryTolerance * h)
          return true;
    }
    return false;
  }

  /// Nodes that lose their enrichment because a tip is on their edge (or on them).
  void tip_nodes(const Vec2& tip, std::vector<unsigned>& out) const
  {
    for (unsigned n = 0; n < n_vertices; ++n)
      if ((nodes[n] - tip).norm() < kOnBoundaryTolerance * h)
      {
        out.push_back(n);
        return;
      }
    // The edges holding the tip: all their nodes (degree 2: the edge node too).
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      const auto p = ccw(c);
      for (unsigned i = 0; i < nv; ++i)
        if (distance_to_segment(tip, p[i], p[(i + 1) % nv]) < kOnBoundaryTolerance * h)
          for (unsigned k = 0; k < nk; ++k)
            if (distance_to_segment(nodes[cell_nodes[c][k]], p[i], p[(i + 1) % nv]) <
                kOnBoundaryTolerance * h)
              out.push_back(cell_nodes[c][k]);
    }
  }

  void set_crack(const std::vector<Vec2>& new_path)
  {
    if (crack_set && new_path == path)
      return;
    require(new_path.empty() || new_path.size() >= 2,
            "a crack path needs at least two points (or none)", "", "XfemModel::set_crack");
    for (const Vec2& p : new_path)
      require(std::isfinite(p.x()) && std::isfinite(p.y()), "a crack point is not finite", "",
              "XfemModel::set_crack");
    path = new_path;
    // An end inside a cell is extended to that cell's edge.
    for (int end = 0; end < 2 && path.size() >= 2; ++end)
    {
      Vec2& tip = end == 0 ? path.front() : path.back();
      const Vec2& prev = end == 0 ? path[1] : path[path.size() - 2];
      if (on_boundary(tip) || on_some_edge(tip) || (tip - prev).norm() == 0.0)
        continue;
      const int c = find_cell(tip);
      if (c >= 0)
        tip = exit_point(static_cast<unsigned>(c), tip, (tip - prev).normalized());
    }

    crack_cells.assign(cells.size(), CellCrack{});
    // Trace: a cell is touched if the polyline meets it (edges widened by the tolerance);
    // its chord runs from the first to the last point of the polyline strictly inside it.
    std::vector<char> has_chord(cells.size(), 0);
    for (std::size_t s = 0; s + 1 < path.size(); ++s)
      for (unsigned c = 0; c < cells.size(); ++c)
      {
        double t0, t1;
        const Vec2 a = path[s], b = path[s + 1];
        if (!clip_segment(c, a, b, t0, t1, kOnBoundaryTolerance))
          continue;
        CellCrack& cc = crack_cells[c];
        cc.state = CellCrack::touched;
        if (!clip_segment(c, a, b, t0, t1, 0.0) || (t1 - t0) * (b - a).norm() < kMinChord * h)
          continue;
        const Vec2 pa = a + t0 * (b - a), pb = a + t1 * (b - a);
        if (!has_chord[c])
          cc.a = pa;
        cc.b = pb;
        has_chord[c] = 1;
      }
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      CellCrack& cc = crack_cells[c];
      cc.side = side_of(cell_centroid[c]);
      if (!has_chord[c] || (cc.b - cc.a).norm() < kMinChord * h)
        continue;
      // Split the cell (in real space) by the line through the chord.
      const Vec2 dir = cc.b - cc.a;
      const Vec2 n(-dir.y(), dir.x()); // left normal: the + side
      const auto corners = ccw(c);
      const std::vector<Vec2> quad(corners.begin(), corners.begin() + nv);
      const std::vector<Vec2> plus = clip_half_plane(quad, cc.a, n, 1.0);
      const std::vector<Vec2> minus = clip_half_plane(quad, cc.a, n, -1.0);
      const double ap = plus.size() >= 3 ? polygon_area(plus) : 0.0;
      const double am = minus.size() >= 3 ? polygon_area(minus) : 0.0;
      if (std::min(ap, am) < kCutAreaTolerance * cell_area[c])
        continue; // along an edge or through a node: the cell is on one side
      cc.state = CellCrack::cut;
      build_sub_quadrature(c, plus, minus, cc);
    }

    // Node sides and enrichment.
    node_H.assign(nodes.size(), 1);
    for (unsigned n = 0; n < nodes.size(); ++n)
      node_H[n] = side_of(nodes[n]);
    for (unsigned c = 0; c < cells.size(); ++c)
      if (crack_cells[c].state == CellCrack::cut)
      {
        const CellCrack& cc = crack_cells[c];
        for (unsigned k = 0; k < nk; ++k)
        {
          const double s = cross(cc.b - cc.a, nodes[cell_nodes[c][k]] - cc.a);
          if (std::abs(s) > kOnBoundaryTolerance * h * (cc.b - cc.a).norm())
            node_H[cell_nodes[c][k]] = s > 0.0 ? 1 : -1;
        }
      }
    std::vector<char> candidate(nodes.size(), 0);
    for (unsigned c = 0; c < cells.size(); ++c)
      if (crack_cells[c].state == CellCrack::cut)
        for (unsigned k = 0; k < nk; ++k)
          candidate[cell_nodes[c][k]] = 1;
    if (path.size() >= 2)
      for (unsigned n = 0; n < nodes.size(); ++n)
        if (distance_to_path(nodes[n]) < kOnBoundaryTolerance * h)
          candidate[n] = 1;
    std::vector<unsigned> tips;
    if (path.size() >= 2)
      for (const Vec2* tip : {&path.front(), &path.back()})
        if (!on_boundary(*tip))
          tip_nodes(*tip, tips);
    for (unsigned n : tips)
      candidate[n] = 0;
    node_enriched.assign(nodes.size(), 0);
    removed = 0;
    for (unsigned n = 0; n < nodes.size(); ++n)
    {
      if (!candidate[n])
        continue;
      double opposite = 0.0, support = 0.0;
      for (unsigned c : node_cells(n))
      {
        const CellCrack& cc = crack_cells[c];
        support += cell_area[c];
        if (cc.state == CellCrack::cut)
          opposite += node_H[n] > 0 ? cc.area_minus : cc.area_plus;
        else if (cc.side != node_H[n])
          opposite += cell_area[c];
      }
      if (opposite <= kCutAreaTolerance * support)
        continue;
      if (opposite < options.min_enrichment_area_fraction * support)
      {
        removed += 2;
        continue;
      }
      node_enriched[n] = 1;
    }
    crack_set = true;
    if (std::all_of(crack_cells.begin(), crack_cells.end(),
                    [](const CellCrack& cc)
                    { return cc.state == CellCrack::untouched && cc.side == kUncrackedCell.side; }))
      std::vector<CellCrack>().swap(crack_cells); // no crack in any cell: crack_cell() says so
    dirty = true;
  }

  unsigned sub_gauss_quads() const
  {
    return (def.mesh == MeshKind::unstructured ? kSubTriangleGaussUnstructured
                                               : kSubTriangleGauss) +
           degree - 1;
  }

  void build_sub_quadrature(unsigned c, const std::vector<Vec2>& plus,
                            const std::vector<Vec2>& minus, CellCrack& cc)
  {
    const d2::QGauss<1> g(simplex ? degree + 1 : sub_gauss_quads());
    std::vector<d2::Point<2>> points;
    std::vector<double> weights;
    std::vector<int> sides;
    for (int s = 0; s < 2; ++s)
    {
      // Real-space sub-triangles; their Gauss points go to the reference cell with weights
      // divided by the Jacobian there, so that FEValues' JxW are the real-space weights.
      const std::vector<Vec2>& poly = s == 0 ? plus : minus;
      const int H = s == 0 ? 1 : -1;
      for (std::size_t t = 1; t + 1 < poly.size(); ++t)
      {
        const Vec2 v0 = poly[0], v1 = poly[t], v2 = poly[t + 1];
        const double two_area = cross(v1 - v0, v2 - v0);
        if (two_area <= 0.0)
          continue;
        for (unsigned i = 0; i < g.size(); ++i)
          for (unsigned j = 0; j < g.size(); ++j)
          {
            const double a = g.point(i)[0], b = g.point(j)[0];
            const Vec2 x = v0 + a * ((1 - b) * (v1 - v0) + b * (v2 - v0));
            const Vec2 u = to_unit(c, x);
            points.emplace_back(u.x(), u.y());
            weights.push_back(g.weight(i) * g.weight(j) * a * two_area /
                              jacobian(c, u).determinant());
            sides.push_back(H);
          }
      }
    }
    const d2::Quadrature<2> quadrature(points, weights);
    d2::FEValues<2> fv(mapping, fe_scalar, quadrature,
                       d2::update_values | d2::update_gradients | d2::update_JxW_values |
                           d2::update_quadrature_points);
    ensure_setup_objects();
    fv.reinit(typename d2::Triangulation<2>::active_cell_iterator(cell_it[c]));
    const unsigned stride = q_stride(nk, true);
    cc.quad.resize(points.size() * stride);
    cc.quad_H = sides;
    cc.area_plus = cc.area_minus = 0.0;
    for (unsigned p = 0; p < points.size(); ++p)
    {
      double* q = &cc.quad[p * stride];
      store_point(fv, p, q);
      (sides[p] > 0 ? cc.area_plus : cc.area_minus) += q[0];
    }
  }

  bool cell_enriched(unsigned c) const
  {
    for (unsigned k = 0; k < nk; ++k)
      if (node_enriched[cell_nodes[c][k]])
        return true;
    return false;
  }

  // ---------------------------------------------------------------------------------------
  // System
  // ---------------------------------------------------------------------------------------
  unsigned nearest_node(const Vec2& x) const
  {
    unsigned best = 0;
    for (unsigned n = 1; n < nodes.size(); ++n)
      if ((nodes[n] - x).squaredNorm() < (nodes[best] - x).squaredNorm())
        best = n;
    return best;
  }

  void choose_inertia_relief_nodes()
  {
    const unsigned a = nearest_node(centroid);
    unsigned b = a;
    for (unsigned n = 0; n < nodes.size(); ++n)
      if ((nodes[n] - nodes[a]).squaredNorm() > (nodes[b] - nodes[a]).squaredNorm())
        b = n;
    set_pin_roller(a, b);
  }

  void set_pin_roller(unsigned a, unsigned b)
  {
    if (support_nodes[0] != a || support_nodes[1] != b)
      dirty = true;
    support_nodes = {a, b};
    const Vec2 d = (nodes[b] - nodes[a]).normalized();
    roller_normal = Vec2(-d.y(), d.x());
  }

  /// Evaluates the shape functions of the system FE of cell c at a point with scalar
  /// values N, gradients G and Heaviside value H: phi_i = factor_i N_k e_d.
  double factor(unsigned c, int comp, int k, int H) const
  {
    return comp >= 2 ? static_cast<double>(H - node_H[cell_nodes[c][k]]) : 1.0;
  }

  void local_system(unsigned c, unsigned fe_index, d2::FullMatrix<double>& Ke,
                    std::array<d2::Vector<double>, 3>& fb, std::vector<double>& S) const
  {
    const unsigned n = fe_collection[fe_index].n_dofs_per_cell();
    Ke.reinit(n, n);
    for (auto& f : fb)
      f.reinit(n);
    S.assign(3 * n, 0.0);
    const CellCrack& cc = crack_cell(c);
    const bool use_sub = cc.state == CellCrack::cut && fe_index == 1;
    const CellPoints cp = cell_points(c, use_sub);
    const auto& comp = local_comp[fe_index];
    const auto& kk = local_k[fe_index];
    std::array<Vec3, kMaxLocalDofs> B;
    std::array<Vec2, kMaxLocalDofs> phi;
    for (std::size_t q = 0; q < cp.n; ++q)
    {
      const QView qp = point(cp, q);
      const int H = use_sub ? cc.quad_H[q] : cc.side;
      for (unsigned i = 0; i < n; ++i)
      {
        const int k = kk[i], d = comp[i] % 2;
        const double f = factor(c, comp[i], k, H);
        const Vec2 g = f * qp.grad(k);
        B[i] = d == 0 ? Vec3(g.x(), 0.0, g.y()) : Vec3(0.0, g.y(), g.x());
        phi[i] = Vec2::Zero();
        phi[i][d] = f * qp.N(k);
      }
      const double jxw = qp.jxw();
      const Vec2 r = qp.x() - centroid;
      const std::array<Vec2, 3> body{Vec2(-1.0 / area, 0.0), Vec2(0.0, -1.0 / area),
                                     Vec2(r.y(), -r.x()) / polar};
      for (unsigned i = 0; i < n; ++i)
      {
        const Vec3 DB = D * B[i];
        for (unsigned j = 0; j < n; ++j)
          Ke(j, i) += thickness * jxw * B[j].dot(DB);
        for (int m = 0; m < 3; ++m)
          fb[m](i) += jxw * phi[i].dot(body[m]);
        for (int r3 = 0; r3 < 3; ++r3)
          S[r3 * n + i] += jxw * DB[r3] / cell_area[c];
      }
    }
  }

  /// The triangulation of the vertices x[0, n) and the cells (the first nv entries of each
  /// are its vertex indices, in deal.II's order), and its DoF handler.
  template <class Cells>
  void make_setup_objects(const Vec2* x, std::size_t n, const Cells& cell_vertices)
  {
    std::vector<d2::Point<2>> vertices;
    for (std::size_t v = 0; v < n; ++v)
      vertices.emplace_back(x[v].x(), x[v].y());
    std::vector<d2::CellData<2>> cell_data;
    for (const auto& c : cell_vertices)
    {
      d2::CellData<2> cd(nv);
      for (unsigned v = 0; v < nv; ++v)
        cd.vertices[v] = c[v];
      cell_data.push_back(cd);
    }
    tria = std::make_unique<d2::Triangulation<2>>();
    tria->create_triangulation(vertices, cell_data, d2::SubCellData());
    dof_handler = std::make_unique<d2::DoFHandler<2>>(*tria);
  }

  /// Makes the triangulation, DoF handler and cell iterators again if they were released.
  void ensure_setup_objects()
  {
    if (tria)
      return;
    make_setup_objects(nodes.data(), n_vertices, cells);
    cell_it.clear();
    for (const auto& cell : dof_handler->active_cell_iterators())
    {
      const unsigned c = static_cast<unsigned>(cell_it.size());
      for (unsigned k = 0; k < nv; ++k)
        require(c < cells.size() && cell->vertex_index(k) == cells[c][k],
                "the triangulation made again differs from the first one", "report this",
                "XfemModel");
      cell_it.push_back(cell);
    }
  }

  void release_setup_objects()
  {
    // The right-hand sides, the solution and the results of the last solve are remade by the
    // next solve, which a cached model gets before it is read again (XfemSolver::fields).
    d2::Vector<double>().swap(rhs_full);
    d2::Vector<double>().swap(rhs);
    d2::Vector<double>().swap(u);
    Eigen::VectorXd().swap(solution);
    std::vector<ElementResult>().swap(results);
    reactions = Reactions{};
    std::vector<double>().swap(cell_quad);
    cell_it.clear();
    cell_it.shrink_to_fit();
    dof_handler.reset();
    tria.reset();
  }

  void setup_system()
  {
    ensure_setup_objects();
    cell_fe.assign(cells.size(), 0);
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      cell_fe[c] = cell_enriched(c) ? 1 : 0;
      cell_it[c]->set_active_fe_index(cell_fe[c]);
    }
    dof_handler->distribute_dofs(fe_collection);
    const unsigned ndofs = static_cast<unsigned>(dof_handler->n_dofs());
    n_dofs = ndofs;
    cell_dof_offset.assign(cells.size() + 1, 0);
    cell_dofs.clear();
    node_dof.assign(nodes.size(), {UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX});
    std::vector<d2::types::global_dof_index> local;
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      const unsigned f = cell_it[c]->active_fe_index();
      local.resize(fe_collection[f].n_dofs_per_cell());
      cell_it[c]->get_dof_indices(local);
      for (unsigned i = 0; i < local.size(); ++i)
        node_dof[cell_nodes[c][local_k[f][i]]][local_comp[f][i]] = static_cast<unsigned>(local[i]);
      cell_dofs.insert(cell_dofs.end(), local.begin(), local.end());
      cell_dof_offset[c + 1] = static_cast<unsigned>(cell_dofs.size());
    }

    constraints.clear();
    for (unsigned n = 0; n < nodes.size(); ++n)
      if (!node_enriched[n])
        for (int comp = 2; comp < 4; ++comp)
          if (node_dof[n][comp] != UINT32_MAX && !constraints.is_constrained(node_dof[n][comp]))
            constraints.add_line(node_dof[n][comp]);
    if (support == Support::prescribed)
    {
      for (const auto& p : prescribed)
      {
        const unsigned dof = node_dof[nearest_node(p.point)][p.component];
        if (!constraints.is_constrained(dof))
          constraints.add_line(dof);
        constraints.set_inhomogeneity(dof, p.value);
      }
    }
    else
    {
      const unsigned a = support_nodes[0], b = support_nodes[1];
      constraints.add_line(node_dof[a][0]);
      constraints.add_line(node_dof[a][1]);
      // roller: normal . u_b = 0, solved for the larger normal component.
      const Vec2 nn = roller_normal;
      const int big = std::abs(nn.x()) >= std::abs(nn.y()) ? 0 : 1;
      const int other = 1 - big;
      constraints.add_line(node_dof[b][big]);
      constraints.add_entry(node_dof[b][big], node_dof[b][other], -nn[other] / nn[big]);
    }
    constraints.close();

    d2::DynamicSparsityPattern dsp(ndofs, ndofs);
    d2::DoFTools::make_sparsity_pattern(*dof_handler, dsp, constraints, true);
    sparsity.copy_from(dsp);
    K_full.reinit(sparsity);
    K_cond.reinit(sparsity);
    f_inhom.reinit(ndofs);
    rhs_full.reinit(ndofs);
    rhs.reinit(ndofs);
    u.reinit(ndofs);
    for (auto& f : f_body)
      f.reinit(ndofs);

    d2::FullMatrix<double> Ke;
    std::array<d2::Vector<double>, 3> fb;
    d2::Vector<double> zero;
    std::vector<double> S;
    cell_S.clear();
    cell_S.reserve(3 * cell_dofs.size());
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      const unsigned f = cell_it[c]->active_fe_index();
      local_system(c, f, Ke, fb, S);
      cell_S.insert(cell_S.end(), S.begin(), S.end());
      local.assign(cell_dofs.begin() + cell_dof_offset[c],
                   cell_dofs.begin() + cell_dof_offset[c + 1]);
      K_full.add(local, Ke);
      zero.reinit(local.size());
      constraints.distribute_local_to_global(Ke, zero, local, K_cond, f_inhom);
      for (int m = 0; m < 3; ++m)
        for (unsigned i = 0; i < local.size(); ++i)
          f_body[m](local[i]) += fb[m](i);
    }
    {
      // The lower triangle, straight into Eigen's compressed columns: K is symmetric, so
      // row r of deal.II's CSR (diagonal first, then ascending columns) restricted to
      // columns >= r is column r of the lower triangle, already sorted. That is all
      // SimplicialLDLT<Lower> reads.
      Eigen::SparseMatrix<double> A(ndofs, ndofs);
      A.resizeNonZeros(static_cast<Eigen::Index>(K_cond.n_nonzero_elements()));
      int nnz = 0;
      for (unsigned r = 0; r < ndofs; ++r)
      {
        A.outerIndexPtr()[r] = nnz;
        for (auto it = K_cond.begin(r); it != K_cond.end(r); ++it)
          if (it->column() >= r && it->value() != 0.0)
          {
            A.innerIndexPtr()[nnz] = static_cast<int>(it->column());
            A.valuePtr()[nnz] = it->value();
            ++nnz;
          }
      }
      A.outerIndexPtr()[ndofs] = nnz;
      A.resizeNonZeros(nnz);
      ldlt.compute(A);
      require(ldlt.info() == Eigen::Success,
              "the crack analysis of a particle has a singular stiffness matrix",
              "a piece of the particle is not held: check the supports (or report a bug)",
              "XfemModel");
      solution.resize(ndofs);
    }
    ++n_factorizations;

    reaction_rows.clear();
    reaction_column.clear();
    reaction_value.clear();
    for (unsigned n = 0; n < nodes.size(); ++n)
      for (int comp = 0; comp < 2; ++comp)
      {
        const unsigned dof = node_dof[n][comp];
        if (dof == UINT32_MAX || !constraints.is_constrained(dof))
          continue;
        const unsigned begin = static_cast<unsigned>(reaction_column.size());
        for (auto it = K_full.begin(dof); it != K_full.end(dof); ++it)
        {
          reaction_column.push_back(static_cast<unsigned>(it->column()));
          reaction_value.push_back(it->value());
        }
        reaction_rows.push_back(
            {n, comp, dof, begin, static_cast<unsigned>(reaction_column.size())});
      }
    K_full.clear();
    K_cond.clear();
    sparsity.reinit(0, 0, 0);

    condense_lines.clear();
    for (const auto& line : constraints.get_lines())
    {
      CondenseEntry e{static_cast<unsigned>(line.index), {}};
      for (const auto& en : line.entries)
        e.entries.emplace_back(static_cast<unsigned>(en.first), en.second);
      condense_lines.push_back(std::move(e));
    }
    make_results();
    dirty = false;
  }

  /// The per-cell results with what does not depend on the loads (the stresses come from
  /// solve()).
  void make_results()
  {
    results.assign(cells.size(), ElementResult{});
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      results[c].centroid = cell_centroid[c];
      results[c].area = cell_area[c];
      results[c].cut = crack_cell(c).state == CellCrack::cut;
    }
  }

  // ---------------------------------------------------------------------------------------
  // Solve
  // ---------------------------------------------------------------------------------------
  // --- loads (point and spread) ---------------------------------------------------------
  /// Per boundary face: the polygon edge it lies on and the arclength of its two ends along
  /// the polygon's perimeter (counter-clockwise from vertex 0). Built on first use.
  struct FaceArc
  {
    double s0 = 0.0, s1 = 0.0; // m, at p0 and p1
  };
  std::vector<FaceArc> face_arcs;
  double perimeter = 0.0;

  void build_face_arcs()
  {
    const auto& v = shape.vertices();
    std::vector<double> cum(v.size() + 1, 0.0);
    for (std::size_t k = 0; k < v.size(); ++k)
      cum[k + 1] = cum[k] + (v[(k + 1) % v.size()] - v[k]).norm();
    perimeter = cum.back();
    face_arcs.clear();
    for (const BoundaryFace& bf : boundary_faces)
    {
      // Every polygon vertex is a mesh node, so a face lies on one edge: the one nearest
      // to its midpoint.
      const Vec2 mid = 0.5 * (bf.p0 + bf.p1);
      std::size_t edge = 0;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < v.size(); ++k)
      {
        const double d = distance_to_segment(mid, v[k], v[(k + 1) % v.size()]);
        if (d < best)
        {
          best = d;
          edge = k;
        }
      }
      face_arcs.push_back(
          {cum[edge] + (bf.p0 - v[edge]).norm(), cum[edge] + (bf.p1 - v[edge]).norm()});
    }
  }

  /// Adds the consistent nodal forces of `force` (N) applied at parameter `s` in [0, 1] of
  /// boundary face `face` (f_i = N_i(x) force), and its resultant to F and M.
  void add_face_force(std::size_t face, double s, const Vec2& force, Vec2& F, double& M)
  {
    const BoundaryFace& bf = boundary_faces[face];
    const Vec2 uref = bf.u0 + s * (bf.u1 - bf.u0);
    const Vec2 x = bf.p0 + s * (bf.p1 - bf.p0);
    const unsigned c = bf.cell;
    const unsigned f = cell_fe[c];
    const CellCrack& cc = crack_cell(c);
    const int H =
        cc.state == CellCrack::cut ? (cross(cc.b - cc.a, x - cc.a) >= 0.0 ? 1 : -1) : cc.side;
    const d2::Point<2> up(uref.x(), uref.y());
    for (unsigned i = cell_dof_offset[c], li = 0; i < cell_dof_offset[c + 1]; ++i, ++li)
    {
      const int comp = local_comp[f][li], k = local_k[f][li];
      const double phi = factor(c, comp, k, H) * fe_scalar.shape_value(k, up);
      rhs_full(cell_dofs[i]) += phi * force[comp % 2];
    }
    F += force;
    M += cross(x - centroid, force);
  }

  /// A point load at the nearest boundary point, or (length > 0) a uniform traction
  /// force / length along the boundary over `length` centred there, wrapping around polygon
  /// vertices: per boundary face piece, kLoadGauss Gauss points (a piece crossed by the crack
  /// is split there, so that each side gets its exact share). F, M: the applied resultant.
  void add_load(const PointLoad& load, Vec2& F, double& M)
  {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < boundary_faces.size(); ++i)
    {
      const double dd = distance_to_segment(load.point, boundary_faces[i].p0, boundary_faces[i].p1);
      if (dd < best_d)
      {
        best_d = dd;
        best = i;
      }
    }
    const BoundaryFace& bf = boundary_faces[best];
    const Vec2 e = bf.p1 - bf.p0;
    const double s = std::clamp((load.point - bf.p0).dot(e) / e.squaredNorm(), 0.0, 1.0);
    if (!(load.length > 0.0))
    {
      add_face_force(best, s, load.force, F, M);
      return;
    }
    if (face_arcs.empty())
      build_face_arcs();
    require(load.length <= perimeter * (1.0 + 1e-12),
            "a spread load is longer than the particle's perimeter",
            "give PointLoad::length at most the perimeter (a contact covers part of the boundary)",
            "XfemModel::solve");
    const double centre = face_arcs[best].s0 + s * (face_arcs[best].s1 - face_arcs[best].s0);
    const double lo = centre - 0.5 * load.length, hi = centre + 0.5 * load.length;
    const Vec2 traction = load.force / load.length; // N/m
    const d2::QGauss<1> gauss(kLoadGauss);
    for (std::size_t i = 0; i < boundary_faces.size(); ++i)
    {
      const FaceArc& fa = face_arcs[i];
      const double a = std::min(fa.s0, fa.s1), b = std::max(fa.s0, fa.s1);
      for (const double shift : {-perimeter, 0.0, perimeter})
      {
        const double x0 = std::max(a, lo + shift), x1 = std::min(b, hi + shift);
        if (!(x1 > x0))
          continue;
        // Face parameters of the piece; split where the crack crosses the face.
        const double t0 = (x0 - fa.s0) / (fa.s1 - fa.s0), t1 = (x1 - fa.s0) / (fa.s1 - fa.s0);
        std::array<double, 3> cuts{std::min(t0, t1), std::max(t0, t1), 0.0};
        int n_cuts = 2;
        const CellCrack& cc = crack_cell(boundary_faces[i].cell);
        if (cc.state == CellCrack::cut)
        {
          const Vec2 p0 = boundary_faces[i].p0, d = boundary_faces[i].p1 - p0;
          const Vec2 cd = cc.b - cc.a;
          const double den = cross(d, cd);
          if (den != 0.0)
          {
            const double tc = cross(cc.a - p0, cd) / den;
            if (tc > cuts[0] && tc < cuts[1])
            {
              cuts = {cuts[0], tc, cuts[1]};
              n_cuts = 3;
            }
          }
        }
        for (int piece = 0; piece + 1 < n_cuts; ++piece)
        {
          const double ta = cuts[piece], tb = cuts[piece + 1];
          const double piece_length = (tb - ta) * std::abs(fa.s1 - fa.s0);
          for (unsigned q = 0; q < gauss.size(); ++q)
            add_face_force(i, ta + gauss.point(q)[0] * (tb - ta),
                           gauss.weight(q) * piece_length * traction, F, M);
        }
      }
    }
  }

  void solve(const std::vector<PointLoad>& loads)
  {
    if (support == Support::statically_determinate)
    {
      if (loads.size() >= 2)
      {
        std::size_t ia = 0, ib = 1;
        double best = -1.0;
        for (std::size_t i = 0; i < loads.size(); ++i)
          for (std::size_t j = i + 1; j < loads.size(); ++j)
          {
            const double dd = (loads[i].point - loads[j].point).squaredNorm();
            if (dd > best * (1.0 + 1e-12))
            {
              best = dd;
              ia = i;
              ib = j;
            }
          }
        unsigned a = nearest_node(loads[ia].point), b = nearest_node(loads[ib].point);
        if (a == b)
          choose_inertia_relief_nodes();
        else
          set_pin_roller(a, b);
      }
      else
        choose_inertia_relief_nodes();
    }
    else if (support == Support::inertia_relief && support_nodes[0] == UINT32_MAX)
      choose_inertia_relief_nodes();
    if (dirty)
      setup_system();

    if (rhs_full.size() != n_dofs) // released between analyses (release_setup_objects)
    {
      rhs_full.reinit(n_dofs);
      rhs.reinit(n_dofs);
      u.reinit(n_dofs);
      solution.resize(n_dofs);
      make_results();
    }
    rhs_full = 0.0;
    Vec2 F(0, 0);
    double M = 0.0;
    for (const PointLoad& l : loads)
      add_load(l, F, M); // F, M: where the forces are applied (on the boundary)
    if (support == Support::inertia_relief)
    {
      rhs_full.add(F.x(), f_body[0], F.y(), f_body[1]);
      rhs_full.add(M, f_body[2]);
    }
    rhs = rhs_full;
    for (const auto& line : condense_lines)
    {
      const double v = rhs(line.row);
      for (const auto& e : line.entries)
        rhs(e.first) += e.second * v;
      rhs(line.row) = 0.0;
    }
    rhs += f_inhom;
    solution = ldlt.solve(Eigen::Map<const Eigen::VectorXd>(rhs.begin(), rhs.size()));
    std::copy(solution.data(), solution.data() + solution.size(), u.begin());
    constraints.distribute(u);

    for (unsigned c = 0; c < cells.size(); ++c)
    {
      const unsigned n = cell_dof_offset[c + 1] - cell_dof_offset[c];
      const double* S = &cell_S[3 * cell_dof_offset[c]];
      Vec3 s = Vec3::Zero();
      for (unsigned i = 0; i < n; ++i)
      {
        const double ui = u(cell_dofs[cell_dof_offset[c] + i]);
        s[0] += S[i] * ui;
        s[1] += S[n + i] * ui;
        s[2] += S[2 * n + i] * ui;
      }
      ElementResult& r = results[c];
      r.stress = s;
      r.principal = principal_compression(s[0], s[1], s[2]);
      r.safety = safety_factor(hb, r.principal);
    }
    compute_reactions();
  }

  void compute_reactions()
  {
    reactions = Reactions{};
    for (std::size_t k = 0; k < reaction_rows.size();)
    {
      // The rows of one node (one or both components).
      const unsigned n = reaction_rows[k].node;
      Vec2 R(0, 0);
      for (; k < reaction_rows.size() && reaction_rows[k].node == n; ++k)
      {
        const ReactionRow& row = reaction_rows[k];
        double r = -rhs_full(row.dof);
        for (unsigned e = row.begin; e < row.end; ++e)
          r += reaction_value[e] * u(reaction_column[e]);
        R[row.comp] = r;
      }
      reactions.nodal.emplace_back(n, R);
      reactions.force += R;
      reactions.moment += cross(nodes[n] - centroid, R);
    }
  }

  /// Local displacement gradient / displacement at a point of cell c.
  void eval_at(const Vec2& x, int side, Vec2* disp, Vec3* stress) const
  {
    int c = find_cell(x);
    // On a crack along cell edges: the cell on the requested side.
    if (c >= 0 && crack_cell(c).state != CellCrack::cut && path.size() >= 2 &&
        distance_to_path(x) < kOnBoundaryTolerance * h)
      for (unsigned k = 0; k < cells.size(); ++k)
        if (crack_cell(k).side == side && inside_margin(k, x) > -kOnBoundaryTolerance * h)
        {
          c = static_cast<int>(k);
          break;
        }
    require(c >= 0, "probe point lies outside the particle", "", "XfemModel");
    const unsigned cu = static_cast<unsigned>(c);
    std::array<double, kMaxShape> N;
    std::array<Vec2, kMaxShape> dN; // real-space gradients
    shape_at(cu, to_unit(cu, x), N, dN);
    const CellCrack& cc = crack_cell(cu);
    int H = cc.side;
    if (cc.state == CellCrack::cut)
    {
      const double cr = cross(cc.b - cc.a, x - cc.a);
      H = std::abs(cr) < kOnBoundaryTolerance * h * (cc.b - cc.a).norm() ? side : (cr > 0 ? 1 : -1);
    }
    const unsigned f = cell_fe[cu];
    Vec2 uu(0, 0);
    Mat2 G = Mat2::Zero(); // du_i/dx_j
    for (unsigned i = cell_dof_offset[cu], li = 0; i < cell_dof_offset[cu + 1]; ++i, ++li)
    {
      const int comp = local_comp[f][li], k = local_k[f][li];
      const double fac = factor(cu, comp, k, H);
      const double ui = u(cell_dofs[i]);
      uu[comp % 2] += fac * N[k] * ui;
      G.row(comp % 2) += fac * ui * dN[k].transpose();
    }
    if (disp)
      *disp = uu;
    if (stress)
      *stress = D * Vec3(G(0, 0), G(1, 1), G(0, 1) + G(1, 0));
  }

  // ---------------------------------------------------------------------------------------
  // Nonlocal stress: the critical-distance rule (critical_distance.h)
  // ---------------------------------------------------------------------------------------
  /// The averaging weight (r / R) (1 - r^2 / R^2)^2 for r^2 < R^2, else 0 (critical_distance.h).
  static double ring(double r2, double R2)
  {
    const double s = 1.0 - r2 / R2;
    return s > 0.0 ? std::sqrt(r2 / R2) * s * s : 0.0;
  }

  /// A uniform grid of the cell centroids (square buckets of side `bucket`), so that the cells
  /// near a point are found without a loop over all cells. Built on first use for a radius.
  struct CentroidGrid
  {
    double radius = 0.0; ///< the radius it was built for
    double bucket = 0.0; ///< bucket side: the radius, but never below the mean cell size
    Vec2 origin{0, 0};
    int nx = 0, ny = 0;
    std::vector<unsigned> offset, cells;
  };
  mutable CentroidGrid grid;
  double max_reach = 0.0;

  const CentroidGrid& centroid_grid(double R) const
  {
    CentroidGrid& g = grid;
    if (g.radius == R && !g.offset.empty())
      return g;
    const Box2& box = shape.bounding_box();
    // Buckets smaller than a cell hold no more than one centroid each, and at a tiny radius
    // their number (box / R)^2 would exhaust memory.
    const double cell_size = std::sqrt(shape.area() / static_cast<double>(cells.size()));
    g.radius = R;
    g.bucket = std::max(R, cell_size);
    g.origin = box.lower;
    g.nx = std::max(1, static_cast<int>(std::ceil((box.upper.x() - box.lower.x()) / g.bucket)));
    g.ny = std::max(1, static_cast<int>(std::ceil((box.upper.y() - box.lower.y()) / g.bucket)));
    std::vector<unsigned> bucket_of(cells.size());
    g.offset.assign(static_cast<std::size_t>(g.nx) * g.ny + 1, 0);
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      bucket_of[c] = bucket_index(g, cell_centroid[c]);
      ++g.offset[bucket_of[c] + 1];
    }
    for (std::size_t k = 1; k < g.offset.size(); ++k)
      g.offset[k] += g.offset[k - 1];
    g.cells.resize(cells.size());
    std::vector<unsigned> fill(g.offset.begin(), g.offset.end() - 1);
    for (unsigned c = 0; c < cells.size(); ++c)
      g.cells[fill[bucket_of[c]]++] = c;
    return g;
  }

  static unsigned bucket_index(const CentroidGrid& g, const Vec2& x)
  {
    const int i = std::clamp(static_cast<int>((x.x() - g.origin.x()) / g.bucket), 0, g.nx - 1);
    const int j = std::clamp(static_cast<int>((x.y() - g.origin.y()) / g.bucket), 0, g.ny - 1);
    return static_cast<unsigned>(j * g.nx + i);
  }

  /// Calls f(c) for every cell whose centroid is within `reach` of p (and some a little
  /// farther: the buckets that reach touches).
  template <class F>
  void for_cells_near(const Vec2& p, double R, double reach, F&& f) const
  {
    const CentroidGrid& g = centroid_grid(R);
    const int span = static_cast<int>(std::ceil(reach / g.bucket));
    const int i0 = static_cast<int>(std::floor((p.x() - g.origin.x()) / g.bucket));
    const int j0 = static_cast<int>(std::floor((p.y() - g.origin.y()) / g.bucket));
    for (int j = std::max(0, j0 - span); j <= std::min(g.ny - 1, j0 + span); ++j)
      for (int i = std::max(0, i0 - span); i <= std::min(g.nx - 1, i0 + span); ++i)
      {
        const unsigned b = static_cast<unsigned>(j * g.nx + i);
        for (unsigned k = g.offset[b]; k < g.offset[b + 1]; ++k)
          f(g.cells[k]);
      }
  }

  /// Calls f(x, jxw, stress) at every quadrature point of cell c for the last solve (a cut
  /// cell's sub-cell points, each with its side of the crack).
  template <class F>
  void for_each_qp_stress(unsigned c, F&& f) const
  {
    const CellCrack& cc = crack_cell(c);
    const unsigned n = cell_dof_offset[c + 1] - cell_dof_offset[c];
    const unsigned fe = n == 4 * nk ? 1 : 0; // (FE,2,FE,2) or (FE,2,Nothing,2)
    const bool use_sub = cc.state == CellCrack::cut && fe == 1;
    const CellPoints cp = cell_points(c, use_sub);
    const auto& comp = local_comp[fe];
    const auto& kk = local_k[fe];
    const auto* dofs = &cell_dofs[cell_dof_offset[c]];
    for (std::size_t q = 0; q < cp.n; ++q)
    {
      const QView qp = point(cp, q);
      const int H = use_sub ? cc.quad_H[q] : cc.side;
      Vec3 e = Vec3::Zero(); // strain, engineering shear
      for (unsigned i = 0; i < n; ++i)
      {
        const Vec2 g = factor(c, comp[i], kk[i], H) * u(dofs[i]) * qp.grad(kk[i]);
        if (comp[i] % 2 == 0)
        {
          e[0] += g.x();
          e[2] += g.y();
        }
        else
        {
          e[1] += g.y();
          e[2] += g.x();
        }
      }
      f(qp.x(), qp.jxw(), Vec3(D * e));
    }
  }

  /// Weighted average (ring()) of the stress of the last solve over the particle within R of p,
  /// from the stress at every quadrature point (the cut cells' sub-cell points included);
  /// only the points with (x - p) . ahead >= 0 (ahead = 0: the full disk).
  Vec3 nonlocal_stress(const Vec2& p, double R, const Vec2& ahead) const
  {
    const double R2 = R * R;
    Vec3 sum = Vec3::Zero();
    double wsum = 0.0;
    for_cells_near(p, R, R + max_reach,
                   [&](unsigned c)
                   {
                     const double reach = R + cell_reach[c];
                     if ((cell_centroid[c] - p).squaredNorm() >= reach * reach)
                       return;
                     for_each_qp_stress(c,
                                        [&](const Vec2& x, double jxw, const Vec3& sigma)
                                        {
                                          const Vec2 r = x - p;
                                          if (r.dot(ahead) < 0.0)
                                            return;
                                          const double w = ring(r.squaredNorm(), R2) * jxw;
                                          if (w == 0.0)
                                            return;
                                          sum += w * sigma;
                                          wsum += w;
                                        });
                   });
    return wsum > 0.0 ? Vec3(sum / wsum) : Vec3::Zero();
  }

  /// Whether a stress (Pa, tension positive) lies in the convex inner set of Hoek–Brown's
  /// admissible stresses (XfemModel::nonlocal_cell_stresses): inside it, safety_factor() >= 1.
  /// The set is shrunk by kInnerSetMargin sigma_ci: a weighted mean of points on its boundary
  /// can leave it by the rounding of the sum (~1e-15 relative), and must not then fail.
  static bool in_convex_admissible(const HoekBrown& hb, const Vec3& s)
  {
    constexpr double kInnerSetMargin = 1e-12; // relative to sigma_ci; 1000x the rounding
    const double margin = kInnerSetMargin * hb.sigma_ci;
    const double mean = -0.5 * (s[0] + s[1]);
    const double radius = std::hypot(0.5 * (s[0] - s[1]), s[2]);
    const double s1 = mean + radius, s3 = mean - radius; // compression positive
    const double argument = std::max(hb.m_i * s3 / hb.sigma_ci + 1.0, 0.0);
    return s3 >= -hb.tensile_strength() + margin &&
           s1 <= s3 + hb.sigma_ci * std::sqrt(argument) - margin;
  }

  /// The full-disk average at every cell centroid, integrated over the quadrature points of
  /// the cells within R (the stresses at the points are computed once per call). If R spans
  /// no point, the cell's own stress: the paper's element rule.
  /// With `hb`, only the cells within R of a point outside the inner set are averaged
  /// (XfemModel::nonlocal_cell_stresses).
  void nonlocal_cell_stresses(double R, std::vector<Vec3>& out, const HoekBrown* hb = nullptr,
                              std::vector<unsigned char>* can_fail = nullptr) const
  {
    const double R2 = R * R;
    thread_local std::vector<std::size_t> offset;
    thread_local std::vector<Vec2> xq;
    thread_local std::vector<double> wq;
    thread_local std::vector<Vec3> sq;
    offset.assign(1, 0);
    xq.clear();
    wq.clear();
    sq.clear();
    for (unsigned c = 0; c < cells.size(); ++c)
    {
      for_each_qp_stress(c,
                         [&](const Vec2& x, double jxw, const Vec3& sigma)
                         {
                           xq.push_back(x);
                           wq.push_back(jxw);
                           sq.push_back(sigma);
                         });
      offset.push_back(xq.size());
    }
    out.assign(cells.size(), Vec3::Zero());
    if (hb)
    {
      // The cells within R of a point outside the inner set are the only ones to average.
      can_fail->assign(cells.size(), 0);
      for (std::size_t q = 0; q < xq.size(); ++q)
        if (!in_convex_admissible(*hb, sq[q]))
          for_cells_near(xq[q], R, R + max_reach, // a margin, as the averaging's search
                         [&](unsigned c)
                         {
                           if ((cell_centroid[c] - xq[q]).squaredNorm() < R2)
                             (*can_fail)[c] = 1;
                         });
    }
    for (unsigned i = 0; i < cells.size(); ++i)
    {
      const Vec2& p = cell_centroid[i];
      if (hb && !(*can_fail)[i])
      {
        // Skipped only if the average exists: one of the cell's own points has a weight
        // (otherwise R is below the points and the cell's own stress decides, below).
        bool weighted = false;
        for (std::size_t q = offset[i]; q < offset[i + 1] && !weighted; ++q)
          weighted = ring((xq[q] - p).squaredNorm(), R2) > 0.0;
        if (weighted)
        {
          out[i] = results[i].stress;
          continue;
        }
        (*can_fail)[i] = 1;
      }
      Vec3 sum = Vec3::Zero();
      double wsum = 0.0;
      for_cells_near(p, R, R + max_reach,
                     [&](unsigned c)
                     {
                       const double reach = R + cell_reach[c];
                       if ((cell_centroid[c] - p).squaredNorm() >= reach * reach)
                         return;
                       for (std::size_t q = offset[c]; q < offset[c + 1]; ++q)
                       {
                         const double w = ring((xq[q] - p).squaredNorm(), R2) * wq[q];
                         sum += w * sq[q];
                         wsum += w;
                       }
                     });
      out[i] = wsum > 0.0 ? Vec3(sum / wsum) : results[i].stress; // R below the points
    }
  }
};

XfemModel::XfemModel(const ConvexPolygon& shape, const MaterialDef& material, double thickness,
                     const CrackDef& def, const XfemOptions& options)
    : impl_(std::make_unique<Impl>(shape, material, thickness, def, options))
{
}
XfemModel::~XfemModel() = default;

const ConvexPolygon& XfemModel::shape() const
{
  return impl_->shape;
}
std::size_t XfemModel::n_cells() const
{
  return impl_->cells.size();
}
void XfemModel::release_setup_objects()
{
  impl_->release_setup_objects();
}
std::size_t XfemModel::n_dofs() const
{
  return impl_->n_dofs;
}
const std::vector<Vec2>& XfemModel::nodes() const
{
  return impl_->nodes;
}
std::size_t XfemModel::n_vertices() const
{
  return impl_->n_vertices;
}
const std::vector<std::array<unsigned, 4>>& XfemModel::cells() const
{
  return impl_->cells;
}
unsigned XfemModel::vertices_per_cell() const
{
  return impl_->nv;
}
double XfemModel::element_size() const
{
  return impl_->h;
}
void XfemModel::set_crack(const std::vector<Vec2>& path)
{
  impl_->set_crack(path);
}
const std::vector<Vec2>& XfemModel::crack_path() const
{
  return impl_->path;
}
std::vector<unsigned> XfemModel::enriched_nodes() const
{
  std::vector<unsigned> out;
  for (unsigned n = 0; n < impl_->nodes.size(); ++n)
    if (impl_->node_enriched[n])
      out.push_back(n);
  return out;
}
std::vector<unsigned> XfemModel::cut_cells() const
{
  std::vector<unsigned> out;
  for (unsigned c = 0; c < impl_->cells.size(); ++c)
    if (impl_->crack_cell(c).state == CellCrack::cut)
      out.push_back(c);
  return out;
}
int XfemModel::n_enrichments_removed() const
{
  return impl_->removed;
}
bool XfemModel::on_boundary(const Vec2& p) const
{
  return impl_->on_boundary(p);
}
void XfemModel::use_support(SupportScheme scheme)
{
  impl_->support = scheme == SupportScheme::inertia_relief ? Impl::Support::inertia_relief
                                                           : Impl::Support::statically_determinate;
  impl_->support_nodes = {UINT32_MAX, UINT32_MAX};
  impl_->dirty = true;
}
void XfemModel::use_prescribed(std::vector<PrescribedDisplacement> constraints)
{
  for (const auto& p : constraints)
    require(p.component == 0 || p.component == 1, "prescribed component must be 0 or 1", "",
            "XfemModel::use_prescribed");
  impl_->support = Impl::Support::prescribed;
  impl_->prescribed = std::move(constraints);
  impl_->dirty = true;
}
void XfemModel::solve(const std::vector<PointLoad>& loads)
{
  impl_->solve(loads);
}
int XfemModel::n_factorizations() const
{
  return impl_->n_factorizations;
}
std::size_t XfemModel::memory_bytes() const
{
  // Sizes (not capacities), so that the estimate depends on the state only, not on how the
  // model got there.
  const Impl& m = *impl_;
  auto bytes = [](const auto& v) { return v.size() * sizeof(v[0]); };
  std::size_t b = sizeof(Impl) + (m.tria ? m.tria->memory_consumption() : 0) +
                  (m.dof_handler ? m.dof_handler->memory_consumption() : 0) +
                  m.constraints.memory_consumption() + m.sparsity.memory_consumption() +
                  m.K_full.memory_consumption() + m.K_cond.memory_consumption();
  // The LDL^T factor: values and row indices per non-zero, the column starts, the
  // permutation and the diagonal.
  const std::size_t n = m.n_dofs;
  const std::size_t nnz_l =
      m.dirty ? 0 : static_cast<std::size_t>(m.ldlt.matrixL().nestedExpression().nonZeros());
  b += nnz_l * (sizeof(double) + sizeof(int)) + n * (3 * sizeof(int) + 2 * sizeof(double));
  for (const d2::Vector<double>* v :
       {&m.f_inhom, &m.rhs_full, &m.rhs, &m.u, &m.f_body[0], &m.f_body[1], &m.f_body[2]})
    b += v->size() * sizeof(double);
  for (const auto& e : m.condense_lines)
    b += sizeof(e) + bytes(e.entries);
  b += bytes(m.nodes) + bytes(m.cells) + bytes(m.cell_nodes) + bytes(m.cell_it) + bytes(m.cell_fe) +
       bytes(m.cell_centroid) + bytes(m.cell_area) + bytes(m.cell_reach) + bytes(m.cell_quad) +
       bytes(m.ref_N) + bytes(m.ref_points) + bytes(m.ref_weights) + bytes(m.ref_grad) +
       bytes(m.boundary_faces) + bytes(m.path) + bytes(m.node_H) + bytes(m.node_enriched) +
       bytes(m.cell_dof_offset) + bytes(m.cell_dofs) + bytes(m.node_dof) + bytes(m.results) +
       bytes(m.prescribed) + bytes(m.reactions.nodal) + bytes(m.reaction_rows) +
       bytes(m.reaction_column) + bytes(m.reaction_value);
  b += bytes(m.node_cell_offset) + bytes(m.node_cell_list) + bytes(m.cell_S);
  for (const CellCrack& cc : m.crack_cells)
    b += sizeof(cc) + bytes(cc.quad) + bytes(cc.quad_H);
  return b;
}
const std::vector<ElementResult>& XfemModel::elements() const
{
  return impl_->results;
}
const HoekBrown& XfemModel::hoek_brown() const
{
  return impl_->hb;
}
Eigen::Vector3d XfemModel::stress_at(const Vec2& p, int side) const
{
  Vec3 s;
  impl_->eval_at(p, side, nullptr, &s);
  return s;
}
Vec2 XfemModel::displacement_at(const Vec2& p, int side) const
{
  Vec2 d;
  impl_->eval_at(p, side, &d, nullptr);
  return d;
}
Vec2 XfemModel::crack_opening_at(const Vec2& p) const
{
  return displacement_at(p, 1) - displacement_at(p, -1);
}
const Reactions& XfemModel::reactions() const
{
  return impl_->reactions;
}
Eigen::Vector3d XfemModel::average_stress_near(const Vec2& p, double radius) const
{
  const Impl& m = *impl_;
  Vec3 s = Vec3::Zero();
  double a = 0.0;
  std::size_t nearest = 0;
  for (std::size_t c = 0; c < m.cells.size(); ++c)
  {
    if ((m.cell_centroid[c] - p).squaredNorm() < (m.cell_centroid[nearest] - p).squaredNorm())
      nearest = c;
    if (m.crack_cell(c).state == CellCrack::cut || (m.cell_centroid[c] - p).norm() > radius)
      continue;
    s += m.cell_area[c] * m.results[c].stress;
    a += m.cell_area[c];
  }
  return a > 0.0 ? Vec3(s / a) : m.results[nearest].stress;
}
Eigen::Vector3d XfemModel::average_stress_at_tip(const Vec2& tip) const
{
  const Impl& m = *impl_;
  std::vector<unsigned> ring_nodes;
  m.tip_nodes(tip, ring_nodes);
  Vec3 s = Vec3::Zero();
  double a = 0.0;
  std::vector<char> seen(m.cells.size(), 0);
  for (unsigned n : ring_nodes)
    for (unsigned c : m.node_cells(n))
      if (!seen[c] && m.crack_cell(c).state != CellCrack::cut)
      {
        seen[c] = 1;
        s += m.cell_area[c] * m.results[c].stress;
        a += m.cell_area[c];
      }
  return a > 0.0 ? Vec3(s / a) : average_stress_near(tip, 1.5 * m.h);
}

Eigen::Vector3d XfemModel::nonlocal_stress(const Vec2& p, double radius, const Vec2& ahead) const
{
  return impl_->nonlocal_stress(p, radius, ahead);
}
void XfemModel::nonlocal_cell_stresses(double radius, std::vector<Eigen::Vector3d>& out) const
{
  impl_->nonlocal_cell_stresses(radius, out);
}
void XfemModel::nonlocal_cell_stresses(double radius, const HoekBrown& hb,
                                       std::vector<Eigen::Vector3d>& out,
                                       std::vector<unsigned char>& can_fail) const
{
  impl_->nonlocal_cell_stresses(radius, out, &hb, &can_fail);
}

int XfemModel::find_cell(const Vec2& p) const
{
  return impl_->find_cell(p);
}
int XfemModel::cell_ahead(const Vec2& p, const Vec2& d) const
{
  return impl_->find_cell(p + kProbeStep * impl_->h * d.normalized());
}
Vec2 XfemModel::exit_point(int cell, const Vec2& p, const Vec2& d) const
{
  return impl_->exit_point(static_cast<unsigned>(cell), p, d.normalized());
}

} // namespace rubble::fem
