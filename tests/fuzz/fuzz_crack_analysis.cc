// Fuzz target: one rock particle's crack analysis through the public CrackSolver interface, for
// random shapes, contact loads and solver options. Any of these is a finding: a crash or
// sanitizer report, an exception other than rubble::Error, a non-finite number in the result,
// a crack path outside the particle, broken pieces whose areas do not add up to the particle's,
// a crack history that shrinks when it is analysed again.
//
// Built two ways: by CMake with GCC and tests/fuzz/replay_main.cc (ctest replays the checked-in
// corpus and a fixed number of deterministic mutations of it, also under ASan + UBSan in CI's
// sanitizer stage), and with libFuzzer where deal.II links (LLVMFuzzerTestOneInput).
//
// Input (missing bytes read as 0):
//   byte 0   points of the shape (3..18), the shape being their convex hull;
//   byte 1   solver options: bits 0-1 the element (q1, p1, q2, p2), bit 2 unstructured mesh,
//            bit 3 the paper's support scheme, bit 4 plane strain, bit 5 the paper's growth
//            rule, bit 6 second failures split, bit 7 the fem_line solver;
//   byte 2   elements per particle, 8 + byte (8..263);
//   byte 3   number of contact loads (1..6);
//   byte 4   force scale, 10^(2 + byte / 32) N (1e2..1e9 N);
//   byte 5   size: the shape spans 10^(-3 + byte / 64) m (1 mm to 40 m);
//   then 2 x 16 bits per point (coordinates in [-1, 1) x size), then per load 7 bytes: where on
//   the boundary (16 bits, fraction of the perimeter), the direction from the inward normal
//   (byte, -90..90 degrees), the magnitude (byte, fraction of the scale), the spread length
//   (byte, fraction of half the perimeter; 0 = a point load), and 2 spare bytes.
#include "fuzz_input.h"
#include "rubble/backend_registry.h"
#include "rubble/crack_solver.h"
#include "rubble/error.h"
#include "rubble/fem/register.h"
#include "rubble/geometry/convex_hull.h"
#include "rubble/geometry/convex_polygon.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace
{
using rubble::Vec2;

/// Relative tolerance of the pieces' area sum and of the path's distance outside the shape
/// (1e-9 of the shape's area and size). Reason: the split is exact to about 1e-12 of the area
/// on ordinary shapes (tests/geometry); the fuzzer's slivers can lose a few more digits; a real
/// defect (a lost piece, a path that leaves the particle) is of the order of the shape itself.
constexpr double kRelativeTolerance = 1e-9;

using rubble::fuzz::Bytes;
using rubble::fuzz::finding;

bool finite(const Vec2& v)
{
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

/// The point at fraction s of the perimeter (counter-clockwise from vertex 0) and the inward
/// normal of its edge.
std::pair<Vec2, Vec2> boundary_point(const rubble::ConvexPolygon& p, double s)
{
  const std::vector<Vec2>& v = p.vertices();
  double left = s * p.perimeter();
  for (std::size_t k = 0; k < v.size(); ++k)
  {
    const Vec2 e = v[(k + 1) % v.size()] - v[k];
    const double l = e.norm();
    if (left <= l || k + 1 == v.size())
    {
      const double t = l > 0.0 ? std::min(1.0, left / l) : 0.0;
      return {v[k] + t * e, l > 0.0 ? Vec2(-e.y() / l, e.x() / l) : Vec2(0.0, 1.0)};
    }
    left -= l;
  }
  return {v[0], Vec2(0.0, 1.0)};
}

void check_result(const rubble::CrackResult& r, const rubble::ConvexPolygon& shape,
                  const rubble::CrackHistory& before)
{
  const double size = shape.length_scale();
  if (r.n_solves < 0 || r.n_growth_steps < 0 || r.n_arrest_steps < 0)
    finding("negative count", r.n_solves, r.n_growth_steps);
  if (!finite(r.start_point))
    finding("start point not finite", r.start_point.x(), r.start_point.y());
  if (r.history.path.size() < before.path.size())
    finding("the crack history shrank", static_cast<double>(before.path.size()),
            static_cast<double>(r.history.path.size()));
  for (const Vec2& p : r.history.path)
  {
    if (!finite(p))
      finding("crack path point not finite", p.x(), p.y());
    // Inside the particle, to the tolerance (the tips of a broken particle lie on its
    // boundary).
    const std::vector<Vec2>& v = shape.vertices();
    for (std::size_t k = 0; k < v.size(); ++k)
    {
      const Vec2 e = v[(k + 1) % v.size()] - v[k];
      const double outside = -rubble::cross(e, p - v[k]) / e.norm();
      if (outside > kRelativeTolerance * size)
        finding("crack path point outside the particle", outside, size);
    }
  }
  if (r.outcome == rubble::CrackOutcome::broken)
  {
    if (!r.piece_a || !r.piece_b)
      finding("broken without two pieces", 0.0, 0.0);
    const double sum = r.piece_a->area() + r.piece_b->area();
    if (!(std::abs(sum - shape.area()) <= kRelativeTolerance * shape.area()))
      finding("the pieces' areas do not add up to the particle's", sum, shape.area());
  }
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  Bytes in{data, size};
  const unsigned n_points = 3 + in.byte() % 16;
  const unsigned options = in.byte();
  const int elements = 8 + static_cast<int>(in.byte());
  const unsigned n_loads = 1 + in.byte() % 6;
  const double force_scale = std::pow(10.0, 2.0 + in.byte() / 32.0);
  const double span = std::pow(10.0, -3.0 + in.byte() / 64.0);

  rubble::CrackDef crack;
  const rubble::ElementType elements_of[] = {rubble::ElementType::q1, rubble::ElementType::p1,
                                             rubble::ElementType::q2, rubble::ElementType::p2};
  crack.element = elements_of[options & 3u];
  crack.mesh = (options & 4u) ? rubble::MeshKind::unstructured : rubble::MeshKind::structured;
  crack.support = (options & 8u) ? rubble::SupportScheme::statically_determinate
                                 : rubble::SupportScheme::inertia_relief;
  crack.plane = (options & 16u) ? rubble::PlaneModel::strain : rubble::PlaneModel::stress;
  crack.growth =
      (options & 32u) ? rubble::CrackGrowth::paper : rubble::CrackGrowth::critical_distance;
  crack.second_failure =
      (options & 64u) ? rubble::SecondFailure::split : rubble::SecondFailure::ignore;
  crack.solver = (options & 128u) ? "fem_line" : "xfem";
  crack.target_elements = elements;

  std::vector<Vec2> points;
  for (unsigned k = 0; k < n_points; ++k)
  {
    const double x = in.coordinate(span);
    const double y = in.coordinate(span);
    points.emplace_back(x, y);
  }
  std::optional<rubble::ConvexPolygon> shape;
  try
  {
    std::vector<std::size_t> hull, order;
    rubble::convex_hull(points, hull, order);
    std::vector<Vec2> v;
    for (std::size_t h : hull)
      v.push_back(points[h]);
    shape = rubble::ConvexPolygon(std::move(v)).centred();
  }
  catch (const rubble::Error&)
  {
    return 0; // not a polygon (collinear, too small): ConvexPolygon's contract, tested there
  }

  const double boundary_length = shape->perimeter();
  rubble::CrackAnalysisInput input;
  input.id = rubble::ParticleId{0, 0};
  input.shape = &*shape;
  const rubble::MaterialDef rock;
  input.material = &rock;
  input.thickness = 1.0;
  for (unsigned k = 0; k < n_loads; ++k)
  {
    const auto [point, inward] = boundary_point(*shape, in.unit());
    const double angle = (static_cast<double>(in.byte()) - 128.0) / 128.0 * 1.5707963267948966;
    const double magnitude = force_scale * (1.0 + in.byte()) / 256.0;
    const double length = 0.5 * boundary_length * in.byte() / 256.0;
    in.byte();
    in.byte();
    const Vec2 direction(std::cos(angle) * inward.x() - std::sin(angle) * inward.y(),
                         std::sin(angle) * inward.x() + std::cos(angle) * inward.y());
    input.loads.push_back({point, magnitude * direction, length});
  }

  try
  {
    rubble::BackendRegistry registry;
    rubble::fem::register_solvers(registry);
    const std::unique_ptr<rubble::CrackSolver> solver = registry.make_crack_solver(crack);
    const rubble::CrackHistory none;
    input.history = &none;
    const rubble::CrackResult first = solver->analyse(input);
    check_result(first, *shape, none);
    // RUBBLE_FUZZ_VERBOSE=1: one line per input, to see what a corpus exercises.
    if (std::getenv("RUBBLE_FUZZ_VERBOSE"))
      std::fprintf(stderr,
                   "input: %s, %d elements, %u loads, outcome %d, %d solves, %d growth, path %zu, "
                   "start %d\n",
                   crack.solver.c_str(), elements, n_loads, static_cast<int>(first.outcome),
                   first.n_solves, first.n_growth_steps, first.history.path.size(),
                   static_cast<int>(first.start));
    // A particle keeps its crack: analyse it again, twice as loaded, from its history.
    if (first.outcome == rubble::CrackOutcome::stopped)
    {
      for (rubble::PointLoad& l : input.loads)
        l.force *= 2.0;
      input.history = &first.history;
      const rubble::CrackResult second = solver->analyse(input);
      check_result(second, *shape, first.history);
    }
  }
  catch (const rubble::Error& e)
  {
    if (std::getenv("RUBBLE_FUZZ_VERBOSE"))
      std::fprintf(stderr, "input refused: %s\n", e.what());
    // A refusal with a message (for example a mesh that cannot be made of a sliver) is the
    // contract; the stability tests pin which shapes must not be refused.
  }
  return 0;
}
