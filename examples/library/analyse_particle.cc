// One angular rock particle squeezed between two contacts, analysed by rubble's XFEM crack
// solver through the public interface: the registry builds the solver from a CrackDef alone.
// Prints the outcome, the crack path and the pieces, with every digit (a test compares the
// output of this program built against an installed rubble with the same source built in-tree).
//
//   analyse_particle [force in N, default 8e5] [solver, default xfem]

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <rubble/backend_registry.h>
#include <rubble/crack_solver.h>
#include <rubble/fem/register.h>
#include <string>

int main(int argc, char** argv)
try
{
  const double force = argc > 1 ? std::strtod(argv[1], nullptr) : 8.0e5; // N
  rubble::CrackDef crack; // defaults: XFEM, Q1, ~120 elements, ...
  crack.solver = argc > 2 ? argv[2] : "xfem";

  rubble::BackendRegistry registry;
  rubble::fem::register_solvers(registry);
  const std::unique_ptr<rubble::CrackSolver> solver = registry.make_crack_solver(crack);

  // A 40 mm angular grain (m), in its body frame: centroid at the origin.
  const rubble::ConvexPolygon shape = rubble::ConvexPolygon({{0.020, 0.000},
                                                             {0.014, 0.015},
                                                             {-0.002, 0.021},
                                                             {-0.017, 0.011},
                                                             {-0.019, -0.006},
                                                             {-0.006, -0.019},
                                                             {0.012, -0.016}})
                                          .centred();
  const rubble::MaterialDef rock; // granite-like defaults: UCS 150 MPa, m_i 25

  // Two contacts pressing the grain between its top and bottom faces.
  rubble::CrackAnalysisInput input;
  input.id = rubble::ParticleId{0, 0};
  input.shape = &shape;
  input.material = &rock;
  input.thickness = 1.0; // m
  const double top = shape.bounding_box().upper.y(), bottom = shape.bounding_box().lower.y();
  input.loads = {{{0.0, top}, {0.0, -force}, 0.002}, {{0.0, bottom}, {0.0, force}, 0.002}};
  const rubble::CrackHistory none;
  input.history = &none;

  const rubble::CrackResult r = solver->analyse(input);
  const char* outcome[] = {"no_crack", "stopped", "broken"};
  const char* start[] = {"none", "tensile", "shear"};
  std::printf("solver %s force_N %.17g particle_area_m2 %.17g\n",
              std::string(solver->name()).c_str(), force, shape.area());
  std::printf("outcome %s start %s solves %d growth_steps %d\n",
              outcome[static_cast<int>(r.outcome)], start[static_cast<int>(r.start)], r.n_solves,
              r.n_growth_steps);
  std::printf("crack_path %zu", r.history.path.size());
  for (const rubble::Vec2& p : r.history.path)
    std::printf(" %.17g %.17g", p.x(), p.y());
  std::printf("\n");
  if (r.piece_a && r.piece_b)
    std::printf("pieces_area_m2 %.17g %.17g sum_over_particle %.17g\n", r.piece_a->area(),
                r.piece_b->area(), (r.piece_a->area() + r.piece_b->area()) / shape.area());
  return 0;
}
catch (const std::exception& e)
{
  std::fprintf(stderr, "analyse_particle: %s\n", e.what());
  return 1;
}
