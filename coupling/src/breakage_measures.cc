#include "rubble/breakage_measures.h"

#include "rubble/error.h"

#include <algorithm>
#include <functional>
#include <map>

namespace rubble
{

std::vector<SievedGrain> sieved_grains(const std::vector<ConvexPolygon>& shapes)
{
  std::vector<SievedGrain> g;
  g.reserve(shapes.size());
  for (const ConvexPolygon& p : shapes)
    g.push_back({p.equivalent_diameter(), p.area()});
  return g;
}

std::vector<double> percent_retained(const std::vector<SievedGrain>& grains,
                                     const std::vector<double>& sizes)
{
  std::vector<double> retained(sizes.size() + 1, 0.0);
  double total = 0.0;
  for (const SievedGrain& g : grains)
  {
    // The first (largest) aperture the grain does not pass; the pan if it passes them all.
    const auto it = std::find_if(sizes.begin(), sizes.end(), [&](double s) { return g.size >= s; });
    retained[static_cast<std::size_t>(it - sizes.begin())] += g.mass;
    total += g.mass;
  }
  require(total > 0.0, "a sieve analysis of no mass", "", "sieve analysis");
  for (double& r : retained)
    r *= 100.0 / total;
  return retained;
}

double marsal_breakage_factor(const std::vector<double>& retained_before,
                              const std::vector<double>& retained_after)
{
  require(retained_before.size() == retained_after.size(),
          "Marsal's Bg compares two sievings of the same sieve set", "", "sieve analysis");
  double bg = 0.0;
  for (std::size_t k = 0; k < retained_before.size(); ++k)
    bg += std::max(0.0, retained_before[k] - retained_after[k]);
  return bg;
}

SieveAnalysis sieve_analysis(const std::vector<SievedGrain>& before,
                             const std::vector<SievedGrain>& after, std::vector<double> sizes)
{
  require(!sizes.empty(), "a sieve analysis needs at least one sieve", "give output.sieve_sizes_mm",
          "sieve analysis");
  std::sort(sizes.begin(), sizes.end(), std::greater<>());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  SieveAnalysis a;
  a.sizes = sizes;
  a.retained_before = percent_retained(before, sizes);
  a.retained_after = percent_retained(after, sizes);
  auto passing = [&](const std::vector<double>& retained)
  {
    // Passing sieve k: everything retained on the smaller sieves and in the pan.
    std::vector<double> p(sizes.size(), 0.0);
    double below = retained.back();
    for (std::size_t k = sizes.size(); k-- > 0;)
    {
      p[k] = below;
      below += retained[k];
    }
    return p;
  };
  a.passing_before = passing(a.retained_before);
  a.passing_after = passing(a.retained_after);
  a.marsal_bg = marsal_breakage_factor(a.retained_before, a.retained_after);
  return a;
}

void contact_moments(const std::vector<ParticleState>& states,
                     const std::vector<ContactLoad>& loads, std::vector<Mat2>& moments)
{
  moments.assign(states.size(), Mat2::Zero());
  std::size_t i = 0;
  for (const ContactLoad& l : loads)
  {
    while (i < states.size() && states[i].id < l.particle)
      ++i;
    if (i == states.size())
      break;
    if (states[i].id == l.particle)
      moments[i] += (l.point - states[i].position) * l.force.transpose();
  }
}

Mat2 sub_circle_stress(const std::vector<Vec2>& centroids, const std::vector<double>& areas,
                       const std::vector<Mat2>& moments, const Vec2& centre, double radius,
                       double solid_fraction, double thickness, int* count)
{
  Mat2 sum = Mat2::Zero();
  double area = 0.0;
  int n = 0;
  const double r2 = radius * radius;
  for (std::size_t k = 0; k < centroids.size(); ++k)
    if ((centroids[k] - centre).squaredNorm() <= r2)
    {
      sum += moments[k];
      area += areas[k];
      ++n;
    }
  if (count)
    *count = n;
  if (area <= 0.0)
    return Mat2::Zero();
  // Compression positive; the symmetric part (a particle in equilibrium has a symmetric
  // moment; the antisymmetric rest is its unbalanced torque).
  return -0.5 * (sum + sum.transpose()) * (solid_fraction / (area * thickness));
}

std::vector<Trajectory> trajectories(const std::vector<TrajectoryFrame>& frames)
{
  std::vector<Trajectory> out;
  std::map<ParticleId, std::size_t> index;
  for (std::size_t f = 0; f < frames.size(); ++f)
  {
    const TrajectoryFrame& fr = frames[f];
    for (std::size_t k = 0; k < fr.ids.size(); ++k)
    {
      auto [it, fresh] = index.try_emplace(fr.ids[k], out.size());
      if (fresh)
      {
        out.emplace_back();
        out.back().id = fr.ids[k];
        out.back().fate = f == 0 ? TrajectoryFate::intact : TrajectoryFate::fragment;
      }
      Trajectory& t = out[it->second];
      t.axial_strain.push_back(fr.axial_strain);
      t.position.push_back(fr.positions[k]);
    }
  }
  if (!frames.empty())
  {
    const double last = frames.back().axial_strain;
    for (Trajectory& t : out)
      if (t.fate == TrajectoryFate::intact && t.axial_strain.back() < last)
        t.fate = TrajectoryFate::broke;
  }
  return out;
}

int grains_broken(std::size_t n_initial, const std::vector<char>& final_fragment)
{
  std::size_t whole = 0;
  for (const char f : final_fragment)
    whole += f ? 0 : 1;
  return static_cast<int>(n_initial - std::min(whole, n_initial));
}

} // namespace rubble
