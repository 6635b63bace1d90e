#pragma once
/// @file
/// Measures of a biaxial run with breakage (the paper's Fig. 15-18, 20): sieve analysis and
/// Marsal's breakage factor, the average stress in sub-circles of the sample, and particle
/// trajectories. Geometry and arithmetic only: they read shapes, states and loads, never an
/// engine.
///
/// Sieving in 2D. A particle's "mass" is its area (every particle has the same density and
/// thickness), and its sieve size is its equivalent-circle diameter sqrt(4 A / pi), the size
/// the generator's grading curve uses. A real sieve passes a grain by its intermediate
/// dimension, smaller than the equivalent diameter for an elongated grain; the choice keeps
/// the analysis consistent with the grading the sample was generated from, and Bg compares a
/// sample with itself, so a common bias of the size largely cancels.
///
/// Marsal's breakage factor (Marsal 1967): with W_k the percentage of the mass retained on
/// sieve k (between sieve k and the next larger one; a pan below the smallest sieve is a
/// class too), Bg = sum over k of max(0, W_k,before - W_k,after), in percent. As masses are
/// conserved, the sum of the decreases equals the sum of the increases.

#include "rubble/dem_engine.h"
#include "rubble/geometry/convex_polygon.h"

#include <vector>

namespace rubble
{

/// A grain as a sieve sees it.
struct SievedGrain
{
  double size = 0.0; ///< m, equivalent-circle diameter
  double mass = 0.0; ///< m^2, area (mass per density and thickness)
};

/// Size and area of each shape.
std::vector<SievedGrain> sieved_grains(const std::vector<ConvexPolygon>& shapes);

/// The result of sieving a sample before and after a run through one sieve set.
struct SieveAnalysis
{
  /// m, the sieve apertures, largest first (duplicates removed).
  std::vector<double> sizes;
  /// %, of the mass retained on each sieve (size >= aperture, smaller than the next larger
  /// aperture), then the pan (below the smallest aperture) as the last entry: sizes.size() + 1.
  std::vector<double> retained_before, retained_after;
  /// %, of the mass passing each sieve (size < aperture): sizes.size().
  std::vector<double> passing_before, passing_after;
  double marsal_bg = 0.0; ///< %, sum of the positive differences retained_before - retained_after
};

/// Percent of the mass retained on each of `sizes` (sorted largest first), then the pan.
/// @pre the total mass is positive.
std::vector<double> percent_retained(const std::vector<SievedGrain>& grains,
                                     const std::vector<double>& sizes);

/// Marsal's Bg from two retained-percentage tables of the same sieve set.
double marsal_breakage_factor(const std::vector<double>& retained_before,
                              const std::vector<double>& retained_after);

/// Sieves `before` and `after` through `sizes` (any order; m). @pre sizes not empty, masses
/// positive.
SieveAnalysis sieve_analysis(const std::vector<SievedGrain>& before,
                             const std::vector<SievedGrain>& after, std::vector<double> sizes);

/// For every state (in increasing id order) the sum over its contact loads of
/// (point - centroid) (x) force, N m: a particle's stress times its area, tension positive.
/// `loads` grouped by particle in increasing id order (DemEngine::contact_loads); O(N + C).
void contact_moments(const std::vector<ParticleState>& states,
                     const std::vector<ContactLoad>& loads, std::vector<Mat2>& moments);

/// The average stress (Love-Weber), compression positive, Pa, of the particles whose
/// centroid lies in the circle of radius `radius` about `centre`:
///   sigma = -(solid_fraction / (t sum of A_p)) sum over p of sym(moment_p),
/// that is the area-weighted mean particle stress times the solid fraction of the sample
/// (solid area / enclosed area), which turns a mean over the solid into a mean over the
/// circle; t is the thickness the forces act on (DemDef::thickness). A uniform particle
/// stress gives the same stress in every circle. A circle with no centroid in it gives zero.
/// Particles on a rubber ring are loaded by the ring at their centroids, so their contact
/// moments are those of their inner contacts only: a circle that takes them in (radius near
/// the sample's) is not the boundary's stress. `centroids`, `areas` (m^2) and `moments`
/// (N m) are parallel arrays.
Mat2 sub_circle_stress(const std::vector<Vec2>& centroids, const std::vector<double>& areas,
                       const std::vector<Mat2>& moments, const Vec2& centre, double radius,
                       double solid_fraction, double thickness, int* count = nullptr);

/// The stresses in the sub-circles of one sample (biaxial shear).
struct SubCircleSample
{
  int stage = 0;
  double axial_strain = 0.0;    ///< 1, of the stage
  std::vector<Mat2> stress;     ///< Pa, compression positive, one per sub-circle
  std::vector<int> n_particles; ///< centroids inside each sub-circle
};

/// The centroids of the free particles at one axial strain.
struct TrajectoryFrame
{
  int stage = 0;
  double axial_strain = 0.0; ///< 1, of the stage
  std::vector<ParticleId> ids;
  std::vector<Vec2> positions; ///< m
};

/// What became of a particle seen in some trajectory frame.
enum class TrajectoryFate
{
  intact,   ///< in the first and the last frame
  broke,    ///< in the first frame, gone by the last (split into fragments)
  fragment, ///< born after the first frame (a piece of a broken particle)
};

/// One particle's path through the frames of a stage.
struct Trajectory
{
  ParticleId id;
  TrajectoryFate fate = TrajectoryFate::intact;
  std::vector<double> axial_strain; ///< 1
  std::vector<Vec2> position;       ///< m
};

/// The paths of every particle through `frames` (one stage's, in strain order), in the
/// order of first appearance, then of id. A fragment that itself broke is a fragment.
std::vector<Trajectory> trajectories(const std::vector<TrajectoryFrame>& frames);

/// The original grains that broke at least once: `n_initial` less the final particles that
/// are not fragments (`final_fragment`[i] = 1 for a piece of a broken grain). A count of
/// grains, not of breakage events: a fragment that breaks again is one more event, no more
/// grains.
int grains_broken(std::size_t n_initial, const std::vector<char>& final_fragment);

} // namespace rubble
