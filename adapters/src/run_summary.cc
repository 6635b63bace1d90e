#include "rubble/io/run_summary.h"

#include "rubble/breakage_measures.h"

#include <cstdarg>
#include <cstdio>
#include <sys/resource.h>

namespace rubble::io
{
namespace
{
constexpr double kDeg = 180.0 / 3.14159265358979323846;

std::string line(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string line(const char* format, ...)
{
  char b[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(b, sizeof b, format, args);
  va_end(args);
  return b;
}

std::string specimen_results(const SceneDef& scene, const SpecimenReport& s)
{
  std::string t;
  if (s.first_crack_load > 0.0)
    t += line("  first crack  %.4g kN (%s)\n", s.first_crack_load * 1e-3, s.failure_mode.c_str());
  else
    t += "  first crack  none\n";
  if (s.broken)
  {
    t += line("  broken at    %.4g kN\n", s.failure_load * 1e-3);
    if (scene.specimen->test == SpecimenTest::brazilian)
      t += line("  BTS          %.4g MPa (2 P / (pi D t))\n", s.bts * 1e-6);
    else
      t += line("  failure      %.4g MPa (P / (width t))\n",
                s.failure_load / (scene.specimen->width * scene.specimen->thickness) * 1e-6);
  }
  else
    t += line("  not broken up to %.4g kN\n", s.steps.empty() ? 0.0 : s.steps.back().load * 1e-3);
  return t;
}
} // namespace

std::string key_results(const SceneDef& scene, const RunReport& r, const std::string& out_dir)
{
  std::string t;
  if (r.specimen)
    t += "rubble: specimen " + std::string(r.specimen->broken ? "broken" : "not broken") + "\n" +
         specimen_results(scene, *r.specimen);
  else
  {
    t += line("rubble: %zu particles", r.particles.shapes.size());
    if (r.dem_built)
      t += line(", %lld DEM cycles", static_cast<long long>(r.dem_cycles));
    t += "\n";
    for (std::size_t k = 0; k < r.stages.size(); ++k)
    {
      const StageReport& st = r.stages[k];
      if (st.type != StageType::biaxial_shear)
        continue;
      const ShearSummary sh = summarize_shear(r.samples, static_cast<int>(k));
      t += line("  %s: phi_max %.1f deg, q_peak %.3g MPa at %.1f %% axial strain, e at the "
                "start of shear %.3f\n",
                st.name.c_str(), sh.max_friction_angle * kDeg, sh.peak_deviatoric * 1e-6,
                sh.axial_strain_at_peak * 100.0, sh.void_ratio_start);
    }
    if (r.crack_solver_built && !r.particles.shapes.empty())
    {
      const double n0 = static_cast<double>(r.particles.shapes.size());
      const int grains = grains_broken(r.particles.shapes.size(), r.final_fragment);
      t += line("  breakage: %d of %zu grains broken (%.1f %%), %d breakage events, %d cracked",
                grains, r.particles.shapes.size(), 100.0 * grains / n0, r.breakage.broken,
                r.n_cracked);
      if (!scene.output.sieve_sizes.empty() && !r.final_shapes.empty())
        t += line(", Marsal's Bg %.2f %%",
                  sieve_analysis(sieved_grains(r.particles.shapes), sieved_grains(r.final_shapes),
                                 scene.output.sieve_sizes)
                      .marsal_bg);
      t += "\n";
    }
    for (const StageReport& st : r.stages)
      if (!st.reached)
        t += "  warning: stage '" + st.name + "' stopped at its max_cycles before its target\n";
  }
  t += line("  %.1f s; results in %s\n", r.wall_seconds, out_dir.c_str());
  return t;
}

double peak_rss_mb()
{
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0)
    return 0.0;
  return static_cast<double>(u.ru_maxrss) / 1024.0; // Linux: ru_maxrss in KiB
}

} // namespace rubble::io
