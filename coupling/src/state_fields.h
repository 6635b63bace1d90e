#pragma once
/// @file
/// Field lists of the coupling's report structs for checkpoints (state_io.h), shared by the
/// stage runner and the simulation: each calls io(x) for every field, in one order, so that
/// the same list writes (io = StateWriter::put) and reads (io = StateReader::get).

#include "rubble/coupler.h"
#include "rubble/dem_engine.h"
#include "rubble/error.h"
#include "rubble/stage_runner.h"

#include <cstdint>
#include <type_traits>

namespace rubble::state_fields
{

template <class Io, class T>
void sample_fields(Io&& io, T& x)
{
  io(x.stage);
  io(x.cycle);
  io(x.time);
  io(x.axial_strain);
  io(x.volumetric_strain);
  io(x.sigma_1);
  io(x.sigma_2);
  io(x.deviatoric);
  io(x.friction_angle);
  io(x.void_ratio);
  io(x.coordination);
  io(x.unbalanced);
  io(x.kinetic_energy);
  io(x.n_particles);
  io(x.n_cracked);
  io(x.n_broken);
  io(x.mean_overlap);
}

template <class Io, class T>
void round_fields(Io&& io, T& b)
{
  io(b.analysed);
  io(b.skipped_boundary);
  io(b.skipped_unloaded);
  io(b.skipped_small);
  io(b.newly_cracked);
  io(b.broken);
  io(b.rejected_slivers);
  io(b.solves);
  io(b.enrichments_removed);
  io(b.started_tensile);
  io(b.started_shear);
  io(b.growth_steps);
  io(b.arrest_steps);
  io(b.failing_elsewhere);
  io(b.second_failure_splits);
  io(b.chips_dropped);
  io(b.failed_analyses);
  io(b.wall_seconds);
}

template <class Io, class T>
void report_fields(Io&& io, T& r)
{
  io(r.name);
  io(r.type);
  io(r.cycles);
  io(r.reached);
  io(r.void_ratio_end);
  io(r.sigma_1_end);
  io(r.sigma_2_end);
  io(r.inertial_number);
  io(r.area_rate_inertial_number_end);
  io(r.transit_stress_ratio);
  io(r.breakage_rounds);
  io(r.breakage_interval);
  io(r.breakage_interval_seconds);
  io(r.breakage_seconds);
  io(r.wall_seconds);
}

template <class Io, class T>
void boundary_fields(Io&& io, T& b)
{
  io(b.type);
  io(b.polygon);
  io(b.area);
  io(b.width);
  io(b.height);
  io(b.centre);
  io(b.solid_area);
  io(b.n_boundary_particles);
}

/// A stage's report with its rounds. @pre reading: rounds may hold anything (resized).
template <class Io, class T>
void report_with_rounds(Io&& io, T& r)
{
  report_fields(io, r);
  std::uint64_t n = r.rounds.size();
  io(n);
  if constexpr (!std::is_const_v<T>)
  {
    // Reason: a count no run reaches (a round per 0.01 % of strain is 10^4) is a damaged file.
    constexpr std::uint64_t kMaxRounds = 100000000;
    require(n <= kMaxRounds, "the checkpoint holds an impossible number of breakage rounds",
            "start the run again from its scene", "checkpoint");
    r.rounds.resize(static_cast<std::size_t>(n));
  }
  for (auto& g : r.rounds)
  {
    io(g.axial_strain);
    round_fields(io, g.round);
    io(g.kinetic_energy_before);
    io(g.kinetic_energy_after_max);
  }
}

} // namespace rubble::state_fields
