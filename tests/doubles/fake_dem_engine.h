#pragma once
/// @file
/// A test double of rubble::DemEngine: particles move freely (no contacts are computed), and
/// the contact loads are whatever the test scripts. It implements the whole contract
/// (ids with generations, breakage events, states in id order), so that the coupler can be
/// tested without a real engine, and the contract tests can be checked on it.

#include "rubble/dem_engine.h"

#include <map>
#include <optional>

namespace rubble::testing
{

class FakeDemEngine final : public DemEngine
{
public:
  explicit FakeDemEngine(double density = 2500.0, double thickness = 1.0, double dt = 1e-4)
      : density_(density), thickness_(thickness), dt_(dt)
  {
  }

  std::string_view name() const override { return "fake"; }

  ParticleId add_particle(const ParticleDef& def) override;
  void remove_particle(ParticleId id) override;
  bool alive(ParticleId id) const override;
  std::size_t n_particles() const override { return n_alive_; }
  void step(int n_cycles) override;
  double time_step() const override { return dt_; }
  void contact_loads(std::vector<ContactLoad>& out) const override;
  void particle_states(std::vector<ParticleState>& out) const override;
  ConvexPolygon shape(ParticleId id) const override;
  void apply_breakage(const std::vector<BreakageEvent>& events,
                      std::vector<ParticleId>& children) override;
  AssemblyStress assembly_stress() const override { return {}; }
  DemDiagnostics diagnostics() const override;
  void set_velocity(ParticleId id, const Vec2& velocity, double angular_velocity) override;
  void set_friction_coefficient(double mu) override { friction_ = mu; }
  double friction_coefficient() const { return friction_; }
  void set_boundary(BoundaryType type) override { boundary_.type = type; }
  void set_boundary_velocity_gradient(const Mat2& l) override { gradient_ = l; }
  BoundaryState boundary_state() const override { return boundary_; }
  const Mat2& boundary_velocity_gradient() const { return gradient_; }

  /// Scripted loads: reported by contact_loads() while both particles are alive.
  void script_contact(ParticleId a, ParticleId b, const Vec2& point, const Vec2& force_on_a);
  /// Mass of a particle (density * area * thickness), kg.
  double mass(ParticleId id) const;
  int steps_taken() const { return steps_; }

private:
  struct Slot
  {
    std::uint32_t generation = 0;
    std::optional<ConvexPolygon> shape; ///< empty when the slot is free
    ParticleState state;
  };
  struct Scripted
  {
    ParticleId a, b;
    Vec2 point, force;
  };
  const Slot& slot(ParticleId id) const;

  double density_, thickness_, dt_;
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> free_;
  std::vector<Scripted> scripted_;
  std::size_t n_alive_ = 0;
  double friction_ = 0.0;
  BoundaryState boundary_;
  Mat2 gradient_ = Mat2::Zero();
  int steps_ = 0;
};

} // namespace rubble::testing
