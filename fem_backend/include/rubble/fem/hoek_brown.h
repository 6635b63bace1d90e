#pragma once
/// @file
/// The intact-rock Hoek–Brown criterion of the paper (§3.3.1, Eq. 13–16) and the safety
/// factors it defines, on a 2D stress state.
///
/// Sign convention: **compression positive** inside this file (rock mechanics), so
/// sigma_1 >= sigma_3 and a tensile stress is negative. The FE code uses tension positive and
/// converts at the call (`principal_compression`). Units: Pa, angles in radians.
///
/// Only the in-plane principal stresses are used (the paper's 2D analysis): the out-of-plane
/// stress of plane stress (0) or plane strain (nu (sx + sy)) is ignored.

#include "rubble/geometry/convex_polygon.h"

namespace rubble::fem
{

/// Hoek–Brown parameters of intact rock (a = 0.5, s = 1 in the generalized criterion).
struct HoekBrown
{
  double sigma_ci = 150.0e6; ///< Pa, uniaxial compressive strength (> 0)
  double m_i = 25.0;         ///< 1, Hoek–Brown constant of the intact rock (> 0)

  /// Pa, magnitude of the tensile strength sigma_ci / m_i (the paper's sigma_t, a tension).
  double tensile_strength() const { return sigma_ci / m_i; }

  /// Eq. (13): major principal stress at failure for a minor one `sigma_3` (Pa, compression
  /// positive). Below the tensile cut-off (sigma_3 < -sigma_ci / m_i) the root's argument is
  /// negative: the criterion is then evaluated at the cut-off, sigma_1f = sigma_3.
  double sigma_1_at_failure(double sigma_3) const;

  /// Eq. (16) with a = 0.5, s = 1 and sigma'_3n = sigma_3 / sigma_ci (rad). The argument
  /// 1 + m_i sigma'_3n is clamped at kMinRootArgument, so that phi -> 90 deg at the tensile
  /// cut-off (where shear and tensile failure planes coincide).
  double friction_angle(double sigma_3) const;
};

/// A 1 + m_i sigma_3 / sigma_ci below this is treated as this (Eq. 16 has it to the power
/// -0.5). Reason: keeps phi finite and continuous up to the tensile cut-off; there phi is
/// within sqrt(2 x 7.5 / (3 m_i 1e6)) ~ 1e-3 rad (m_i >= 5) of its limit of 90 deg.
inline constexpr double kMinRootArgument = 1e-12;

enum class FailureMode
{
  none,    ///< safety factors both >= 1 (also used when no stress was computed)
  tensile, ///< Eq. (14) governs: plane perpendicular to sigma_3
  shear    ///< Eq. (15) governs: plane at beta = pi/4 + phi/2 from sigma_1 (see crack_direction)
};

/// In-plane principal stresses, compression positive, with the direction of sigma_1.
struct PrincipalStress
{
  double sigma_1 = 0.0;       ///< Pa, major (most compressive)
  double sigma_3 = 0.0;       ///< Pa, minor (most tensile)
  Vec2 direction_1{1.0, 0.0}; ///< unit vector along sigma_1
};

/// Principal stresses of a tension-positive stress (sxx, syy, sxy in Pa) in compression-
/// positive convention.
PrincipalStress principal_compression(double sxx, double syy, double sxy);

struct SafetyFactor
{
  double tensile = 0.0; ///< Eq. (14), sigma_t / sigma_3; +inf when sigma_3 is not tensile
  /// Eq. (15), max(sigma_1f, 0) / sigma_1; +inf when sigma_1 <= 0 or beyond the tensile
  /// cut-off (sigma_3 <= -sigma_ci / m_i, where tension governs)
  double shear = 0.0;
  double value = 0.0;                   ///< min(tensile, shear)
  FailureMode mode = FailureMode::none; ///< which governs, if value < 1; none otherwise
};

/// Eq. (14)–(15) for one stress state (compression positive). A safety factor below 1 means
/// failure; the smaller of the two decides the mode.
SafetyFactor safety_factor(const HoekBrown& hb, const PrincipalStress& s);

/// Unit direction of the crack line (in the plane) for a failure in `mode` at state `s`:
/// - tensile: perpendicular to sigma_3, i.e. along sigma_1;
/// - shear: the failure plane's normal is at beta = pi/4 + phi/2 from sigma_1 (Mohr's circle,
///   Fig. 7b), so the crack line is at pi/4 - phi/2 from sigma_1. Of the two conjugate lines,
///   the one closest to `preferred` (|dot| largest; the +angle one when preferred is zero).
/// The sign is chosen so that dot(result, preferred) >= 0.
Vec2 crack_direction(const HoekBrown& hb, const PrincipalStress& s, FailureMode mode,
                     const Vec2& preferred);

} // namespace rubble::fem
