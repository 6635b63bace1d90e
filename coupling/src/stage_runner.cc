#include "rubble/stage_runner.h"

#include "rubble/error.h"
#include "rubble/state_io.h"
#include "state_fields.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>

namespace rubble
{
namespace
{
/// The assembly's affine (Voigt) stiffness against a uniaxial strain, Pa: for contacts of
/// stiffness k_n with branch vectors along their normals and an isotropic fabric,
/// C_xxxx = k_n Z <n_x^4> d^2 N / (2 A t) = 3 Z k_n / (4 pi (1 + e) t). It overestimates the
/// real stiffness (grains also move non-affinely), which keeps the servo on the slow side.
double affine_stiffness(double normal_stiffness, double thickness, double coordination,
                        double void_ratio)
{
  const double z = std::max(coordination, kServoMinCoordination);
  return 3.0 * z * normal_stiffness / (4.0 * M_PI * (1.0 + std::max(void_ratio, 0.0)) * thickness);
}

/// The time a compression wave needs to cross the sample's larger side, s, for an assembly
/// of affine stiffness `stiffness` (Pa) at void ratio `void_ratio`.
double transit_time(double stiffness, double void_ratio, double density,
                    const BoundaryState& boundary)
{
  const double wave_speed = std::sqrt(stiffness * (1.0 + std::max(void_ratio, 0.0)) / density);
  return std::max(boundary.width, boundary.height) / wave_speed;
}

} // namespace

/// A proportional-integral servo that drives a stress to its target by the boundary's strain
/// rate (extension positive). The stress error is turned into a strain error by the
/// assembly's stiffness, and the proportional term corrects it over the response time; the
/// integral term supplies the steady rate a dilating sample needs, without a standing error.
/// @param stiffness Pa, the assembly's stiffness against this strain
/// @param response s, the servo's response time; @param dt s, the time since the last call
double StageRunner::Servo::rate(double sigma, double stiffness, double response, double dt)
{
  const double strain_error = (target - sigma) / stiffness; // > 0: compress
  integral =
      std::clamp(integral + strain_error * dt / (response * kServoIntegralResponses * response),
                 -max_rate, max_rate);
  return -std::clamp(strain_error / response + integral, -max_rate, max_rate);
}

StageRunner::StageRunner(DemEngine& engine, const SceneDef& scene) : engine_(engine), scene_(scene)
{
  require(engine.boundary_state().type != BoundaryType::none, "loading stages need a boundary",
          "add [boundary] type = \"rubber_ring\"", "stage");
  std::vector<ParticleState> states;
  engine.particle_states(states);
  double sum = 0.0;
  int n = 0;
  for (const ParticleState& s : states)
    n_fixed_ += s.fixed ? 1 : 0;
  for (const ParticleState& s : states)
    if (!s.fixed)
    {
      sum += engine.shape(s.id).equivalent_diameter();
      ++n;
    }
  mean_diameter_ = n > 0 ? sum / n : 0.0;
}

StageSample StageRunner::measure(int stage, const Vec2& log_stretch, double area0,
                                 BoundaryState& b) const
{
  b = engine_.boundary_state();
  const AssemblyStress s = engine_.assembly_stress();
  const DemDiagnostics d = engine_.diagnostics();
  StageSample x;
  x.stage = stage;
  x.cycle = d.cycles;
  x.time = time_; // summed step by step: the time step shrinks as fragments appear
  // The axial strain from the boundary's own motion: it moves with the velocity gradient,
  // so H / H0 = exp(integral of L_yy dt), the imposed strain (as a platen's displacement).
  // The height of the boundary polygon jumps when the ring's membership changes (a grain
  // leaving the top of the ring shortens it at once).
  x.axial_strain = -std::expm1(log_stretch.y());
  // The volumetric strain from the boundary polygon's area, the sample's own: the ring's
  // grains do not follow the velocity field exactly (the compliant ring's are held by
  // springs, and grains pushed out between them join it where they are), so the area the
  // field integrates, A0 exp(integral of tr L dt), drifts from the sample's (measured on
  // BD 2 MPa: by 0.3-0.8 % of the area over 18 % of shear, towards contraction). Unlike the
  // height, the area barely jumps when the membership changes: a grain leaves the ring when
  // it has moved inside the chord of its neighbours.
  x.volumetric_strain = area0 > 0.0 ? 1.0 - b.area / area0 : 0.0;
  x.sigma_1 = s.tensor(1, 1);
  x.sigma_2 = s.tensor(0, 0);
  x.deviatoric = x.sigma_1 - x.sigma_2;
  const double sum = x.sigma_1 + x.sigma_2;
  x.friction_angle = sum > 0.0 ? std::asin(std::clamp(x.deviatoric / sum, -1.0, 1.0)) : 0.0;
  x.void_ratio = b.void_ratio();
  x.coordination = d.coordination_number;
  x.unbalanced = d.unbalanced_force_ratio;
  x.kinetic_energy = d.kinetic_energy;
  x.mean_overlap = d.mean_overlap;
  x.n_particles = static_cast<int>(engine_.n_particles()) - n_fixed_; // fixed ones never break
  if (coupler_)
  {
    x.n_cracked = coupler_->n_cracked();
    x.n_broken = coupler_->totals().broken;
  }
  return x;
}

StageReport StageRunner::run(int index, std::vector<StageSample>& samples, const Progress& progress,
                             const std::function<void(const StageSample&)>& on_sample,
                             const std::function<void()>& at_check)
{
  const StageDef& st = scene_.stages[static_cast<std::size_t>(index)];
  Loop l;
  l.index = index;
  StageReport& r = l.report;
  r.name = st.name;
  r.type = st.type;
  const BoundaryState start = engine_.boundary_state();
  l.first = engine_.diagnostics().cycles;
  l.e0 = start.void_ratio();

  // A stage may change the friction (lowered to compact densely, raised to keep a sample
  // loose: the standard ways to prepare a void ratio); it is restored after the stage.
  l.own_friction = st.friction >= 0.0 && scene_.effects.friction;
  if (l.own_friction)
    engine_.set_friction_coefficient(st.friction);

  const double density = scene_.materials.front().density;
  if (st.type == StageType::biaxial_shear && mean_diameter_ > 0.0)
  {
    r.inertial_number =
        st.axial_strain_rate * mean_diameter_ * std::sqrt(density / st.confining_pressure);
  }

  // log_stretch: the integral of (L_xx, L_yy) dt over the stage; boundary: as measured with
  // the last sample.
  l.area0 = start.area;
  l.x = measure(index, l.log_stretch, l.area0, l.boundary);
  samples.push_back(l.x);
  if (on_sample)
    on_sample(l.x);
  const double confining = st.type == StageType::hydrostatic ? st.pressure : st.confining_pressure;
  const double lateral_max = st.type == StageType::hydrostatic
                                 ? st.max_strain_rate
                                 : kLateralRateFactor * st.axial_strain_rate;
  if (st.type == StageType::biaxial_shear)
  {
    const double stiffness = affine_stiffness(scene_.dem.normal_stiffness, scene_.dem.thickness,
                                              l.x.coordination, l.x.void_ratio);
    r.transit_stress_ratio = stiffness * st.axial_strain_rate *
                             transit_time(stiffness, l.x.void_ratio, density, l.boundary) /
                             st.confining_pressure;
  }
  l.servo_x = Servo{confining, lateral_max};
  l.servo_y = Servo{confining, st.max_strain_rate}; // used by the hydrostatic stage only
  l.dt_check = kCheckInterval * engine_.time_step();
  // Breakage rounds (biaxial shear with a coupler).
  l.breakage = coupler_ && st.type == StageType::biaxial_shear;
  // The interval is the paper's percentage of the shear's DEM cycles, held as simulated
  // time: the time step shrinks as fragments appear (dt ~ sqrt(m_min)), and a fixed number
  // of cycles would then mean rounds ever closer in strain. At a constant time step the
  // two are the same.
  if (l.breakage)
  {
    const double shear_time = -std::log1p(-st.max_axial_strain) / st.axial_strain_rate;
    r.breakage_interval_seconds = scene_.effects.breakage->interval_percent / 100.0 * shear_time;
    r.breakage_interval =
        Coupler::interval_cycles(scene_.effects.breakage->interval_percent,
                                 static_cast<std::int64_t>(shear_time / engine_.time_step()));
  }
  return loop(l, samples, progress, on_sample, at_check);
}

StageReport StageRunner::resume(std::vector<StageSample>& samples, const Progress& progress,
                                const std::function<void(const StageSample&)>& on_sample,
                                const std::function<void()>& at_check)
{
  require(restored_.has_value(), "no stage in progress to resume",
          "resume from a checkpoint written during a stage", "stage");
  Loop l = std::move(*restored_);
  restored_.reset();
  if (l.own_friction) // the engine's state holds the stage's friction already; set it again
    engine_.set_friction_coefficient(scene_.stages[static_cast<std::size_t>(l.index)].friction);
  return loop(l, samples, progress, on_sample, at_check);
}

StageReport StageRunner::loop(Loop& l, std::vector<StageSample>& samples, const Progress& progress,
                              const std::function<void(const StageSample&)>& on_sample,
                              const std::function<void()>& at_check)
{
  const StageDef& st = scene_.stages[static_cast<std::size_t>(l.index)];
  StageReport& r = l.report;
  StageSample& x = l.x;
  const double density = scene_.materials.front().density;
  current_ = &l;
  struct Clear // current_ is only valid while the loop runs, also when it throws
  {
    const Loop*& p;
    ~Clear() { p = nullptr; }
  } clear{current_};
  // The stage's wall time, added up at every check so that a checkpoint holds it so far.
  auto clock = std::chrono::steady_clock::now();
  auto add_wall_time = [&]
  {
    const auto now = std::chrono::steady_clock::now();
    r.wall_seconds += std::chrono::duration<double>(now - clock).count();
    clock = now;
  };
  while (engine_.diagnostics().cycles - l.first < st.max_cycles)
  {
    // Boundary velocity gradient for this interval (extension positive).
    Mat2 g = Mat2::Zero();
    // The servo's response time: kServoResponseTransits times the time a compression wave
    // needs to cross the sample, so that the interior follows what the boundary does.
    const double stiffness = affine_stiffness(scene_.dem.normal_stiffness, scene_.dem.thickness,
                                              x.coordination, x.void_ratio);
    const double response = std::max(kServoResponseTransits *
                                         transit_time(stiffness, x.void_ratio, density, l.boundary),
                                     l.dt_check);
    switch (st.type)
    {
    case StageType::isotropic_compaction:
      g = -st.strain_rate * Mat2::Identity();
      break;
    case StageType::relax:
      break;
    case StageType::hydrostatic:
      g(0, 0) = l.servo_x.rate(x.sigma_2, stiffness, response, l.dt_check);
      g(1, 1) = l.servo_y.rate(x.sigma_1, stiffness, response, l.dt_check);
      break;
    case StageType::biaxial_shear:
      g(0, 0) = l.servo_x.rate(x.sigma_2, stiffness, response, l.dt_check);
      g(1, 1) = -st.axial_strain_rate;
      break;
    }
    engine_.set_boundary_velocity_gradient(g);
    const std::int64_t left = st.max_cycles - (engine_.diagnostics().cycles - l.first);
    const int n = static_cast<int>(std::min<std::int64_t>(kCheckInterval, left));
    engine_.step(n);
    time_ += n * engine_.time_step();
    l.log_stretch += Vec2(g(0, 0), g(1, 1)) * (n * engine_.time_step());
    l.since_round += n * engine_.time_step();
    if (l.breakage && l.since_round >= r.breakage_interval_seconds * (1.0 - kRoundTimeSlack))
    {
      l.since_round = 0.0;
      RoundLog log;
      log.axial_strain = x.axial_strain;
      log.kinetic_energy_before = x.kinetic_energy;
      log.round = coupler_->round();
      ++r.breakage_rounds;
      r.breakage_seconds += log.round.wall_seconds;
      r.rounds.push_back(log);
      l.watch = kKineticWatchChecks;
    }
    x = measure(l.index, l.log_stretch, l.area0, l.boundary);
    if (l.watch > 0)
    {
      --l.watch;
      RoundLog& last = r.rounds.back();
      last.kinetic_energy_after_max = std::max(last.kinetic_energy_after_max, x.kinetic_energy);
    }
    samples.push_back(x);
    if (on_sample)
      on_sample(x);

    double fraction = 0.0;
    bool done = false;
    switch (st.type)
    {
    case StageType::isotropic_compaction:
      done = x.void_ratio <= st.target_void_ratio;
      fraction =
          l.e0 > st.target_void_ratio ? (l.e0 - x.void_ratio) / (l.e0 - st.target_void_ratio) : 1;
      break;
    case StageType::relax:
      done = x.unbalanced < st.unbalanced_force_ratio;
      fraction =
          done ? 1.0 : std::min(1.0, st.unbalanced_force_ratio / std::max(x.unbalanced, 1e-300));
      break;
    case StageType::hydrostatic:
    {
      const double err =
          std::max(std::abs(x.sigma_1 - st.pressure), std::abs(x.sigma_2 - st.pressure)) /
          st.pressure;
      const bool within = err < st.stress_tolerance;
      if (st.area_rate_inertial_number <= 0.0)
      {
        done = within && x.unbalanced < st.unbalanced_force_ratio;
      }
      else
      {
        // The area's rate over windows of kConstantAreaWindow inertial times, the first one
        // starting when the stress first came within tolerance (the loading before it
        // changes the area by design).
        const double inertial_time = mean_diameter_ * std::sqrt(density / st.pressure);
        const double window = kConstantAreaWindow * inertial_time;
        if (l.area_window_time < 0.0)
        {
          if (within)
          {
            l.area_window_time = x.time;
            l.area_window_strain = x.volumetric_strain;
          }
        }
        else if (x.time - l.area_window_time >= window * (1.0 - kRoundTimeSlack))
        {
          const double rate = std::log((1.0 - x.volumetric_strain) / (1.0 - l.area_window_strain)) /
                              (x.time - l.area_window_time);
          r.area_rate_inertial_number_end = std::abs(rate) * inertial_time;
          done = within && r.area_rate_inertial_number_end < st.area_rate_inertial_number;
          l.area_window_time = x.time;
          l.area_window_strain = x.volumetric_strain;
        }
      }
      fraction = std::clamp(1.0 - err, 0.0, 1.0);
      break;
    }
    case StageType::biaxial_shear:
      done = x.axial_strain >= st.max_axial_strain;
      fraction = x.axial_strain / st.max_axial_strain;
      break;
    }
    if (progress)
      progress(st.name, std::clamp(fraction, 0.0, 1.0));
    if (!std::isfinite(x.sigma_1) || !std::isfinite(x.void_ratio))
      throw Error("stage '" + st.name + "' became numerically unstable (non-finite stress)",
                  "lower dem.time_step_safety or the stage's strain rate", "stage");
    if (done)
    {
      r.reached = true;
      break;
    }
    add_wall_time();
    if (at_check)
      at_check();
  }
  add_wall_time();
  engine_.set_boundary_velocity_gradient(Mat2::Zero());
  if (l.own_friction)
    engine_.set_friction_coefficient(scene_.effects.friction->coefficient);
  r.cycles = engine_.diagnostics().cycles - l.first;
  r.void_ratio_end = x.void_ratio;
  r.sigma_1_end = x.sigma_1;
  r.sigma_2_end = x.sigma_2;
  return r;
}

// ---------------------------------------------------------------------------------------
// Checkpoints

namespace
{
/// The layout of StageRunner's state; a change of what save_state() writes changes it.
constexpr std::string_view kRunnerStateTag = "stage runner state 4";
} // namespace

template <class Io, class L>
void StageRunner::loop_fields(Io&& io, L& l)
{
  io(l.index);
  state_fields::report_with_rounds(io, l.report);
  io(l.first);
  io(l.e0);
  io(l.own_friction);
  io(l.log_stretch);
  io(l.area0);
  state_fields::boundary_fields(io, l.boundary);
  state_fields::sample_fields(io, l.x);
  for (auto* v : {&l.servo_x, &l.servo_y})
  {
    io(v->target);
    io(v->max_rate);
    io(v->integral);
  }
  io(l.dt_check);
  io(l.breakage);
  io(l.since_round);
  io(l.watch);
  io(l.area_window_time);
  io(l.area_window_strain);
}

void StageRunner::save_state(StateWriter& out) const
{
  out.tag(kRunnerStateTag);
  out.put(mean_diameter_);
  out.put(n_fixed_);
  out.put(time_);
  out.put(current_ != nullptr);
  if (current_)
    loop_fields([&](const auto& v) { out.put(v); }, *current_);
}

void StageRunner::restore_state(StateReader& in)
{
  in.expect(kRunnerStateTag);
  in.get(mean_diameter_);
  in.get(n_fixed_);
  in.get(time_);
  bool in_stage = false;
  in.get(in_stage);
  restored_.reset();
  if (!in_stage)
    return;
  Loop l;
  loop_fields([&](auto& v) { in.get(v); }, l);
  require(l.index >= 0 && static_cast<std::size_t>(l.index) < scene_.stages.size(),
          "the checkpoint's stage is not one of the scene's stages",
          "resume with the scene the checkpoint was written with", "checkpoint");
  restored_ = std::move(l);
}

namespace
{
/// Reason: the boundary stresses of a dense, stiff assembly oscillate from sample to sample
/// (elastic waves and slip events of a few cycles; at kappa = 1000 one sample of 1194 grains
/// can read a mobilized angle 15 degrees above its neighbours'), so the peak of the raw
/// samples measures that noise, not the sample's strength. The peak measures are taken on
/// the curves averaged over this much axial strain, centred on each sample; between 0.25 %
/// and 1 % the peak angle of the paper's BD tests moves by at most 1.2 degrees
/// (docs/studies/dem_stiffness/smoothing.md), and a peak is wider than that.
constexpr double kPeakWindow = 0.005;

/// The mean of y over the samples within kPeakWindow / 2 of each sample's axial strain (the
/// strain is non-decreasing in a shear stage); prefix sums, O(n).
void window_means(const std::vector<const StageSample*>& s, double StageSample::*y,
                  std::vector<double>& out)
{
  const std::size_t n = s.size();
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    prefix[i + 1] = prefix[i] + s[i]->*y;
  out.assign(n, 0.0);
  std::size_t a = 0, b = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double e = s[i]->axial_strain;
    while (a < i && s[a]->axial_strain < e - 0.5 * kPeakWindow)
      ++a;
    if (b < i + 1)
      b = i + 1;
    while (b < n && s[b]->axial_strain <= e + 0.5 * kPeakWindow)
      ++b;
    out[i] = (prefix[b] - prefix[a]) / static_cast<double>(b - a);
  }
}
} // namespace

ShearSummary summarize_shear(const std::vector<StageSample>& samples, int stage)
{
  std::vector<const StageSample*> s;
  for (const StageSample& x : samples)
    if (x.stage == stage)
      s.push_back(&x);
  require(!s.empty(), "no samples for the shear stage", "", "stage");
  ShearSummary out;
  out.void_ratio_start = s.front()->void_ratio;
  std::vector<double> s1, s2, ev;
  window_means(s, &StageSample::sigma_1, s1);
  window_means(s, &StageSample::sigma_2, s2);
  window_means(s, &StageSample::volumetric_strain, ev);
  for (std::size_t i = 0; i < s.size(); ++i)
  {
    const double q = s1[i] - s2[i];
    if (q > out.peak_deviatoric)
    {
      out.peak_deviatoric = q;
      out.axial_strain_at_peak = s[i]->axial_strain;
    }
    if (s1[i] + s2[i] > 0.0)
      out.max_friction_angle =
          std::max(out.max_friction_angle, std::asin(std::clamp(q / (s1[i] + s2[i]), -1.0, 1.0)));
    if (s2[i] > 0.0)
      out.max_stress_ratio = std::max(out.max_stress_ratio, s1[i] / s2[i]);
    out.max_volumetric_strain = std::max(out.max_volumetric_strain, ev[i]);
  }
  out.final_volumetric_strain = s.back()->volumetric_strain;
  const double from = 0.9 * s.back()->axial_strain;
  double q = 0.0, phi = 0.0;
  int n = 0;
  for (const StageSample* x : s)
    if (x->axial_strain >= from)
    {
      q += x->deviatoric;
      phi += x->friction_angle;
      ++n;
    }
  out.residual_deviatoric = n ? q / n : 0.0;
  out.residual_friction_angle = n ? phi / n : 0.0;
  return out;
}

} // namespace rubble
