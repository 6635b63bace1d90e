#include "rubble/fem/hoek_brown.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rubble::fem
{

double HoekBrown::sigma_1_at_failure(double sigma_3) const
{
  const double argument = m_i * sigma_3 / sigma_ci + 1.0;
  if (argument <= 0.0)
    return sigma_3;
  return sigma_3 + sigma_ci * std::sqrt(argument);
}

double HoekBrown::friction_angle(double sigma_3) const
{
  constexpr double a = 0.5;
  constexpr double s = 1.0;
  const double argument = std::max(s + m_i * sigma_3 / sigma_ci, kMinRootArgument);
  const double term = 6.0 * a * m_i * std::pow(argument, a - 1.0);
  return std::asin(term / (2.0 * (1.0 + a) * (2.0 + a) + term));
}

PrincipalStress principal_compression(double sxx, double syy, double sxy)
{
  // Compression positive: negate the tension-positive tensor.
  const double cx = -sxx, cy = -syy, cxy = -sxy;
  const double mean = 0.5 * (cx + cy);
  const double radius = std::hypot(0.5 * (cx - cy), cxy);
  PrincipalStress p;
  p.sigma_1 = mean + radius;
  p.sigma_3 = mean - radius;
  // Direction of the larger eigenvalue of [[cx, cxy], [cxy, cy]].
  const double angle = 0.5 * std::atan2(2.0 * cxy, cx - cy);
  p.direction_1 = Vec2(std::cos(angle), std::sin(angle));
  return p;
}

SafetyFactor safety_factor(const HoekBrown& hb, const PrincipalStress& s)
{
  constexpr double inf = std::numeric_limits<double>::infinity();
  SafetyFactor f;
  f.tensile = s.sigma_3 < 0.0 ? hb.tensile_strength() / (-s.sigma_3) : inf;
  const bool beyond_cut_off = hb.m_i * s.sigma_3 / hb.sigma_ci + 1.0 <= 0.0;
  f.shear = s.sigma_1 > 0.0 && !beyond_cut_off
                ? std::max(hb.sigma_1_at_failure(s.sigma_3), 0.0) / s.sigma_1
                : inf;
  f.value = std::min(f.tensile, f.shear);
  if (f.value < 1.0)
    f.mode = f.tensile <= f.shear ? FailureMode::tensile : FailureMode::shear;
  return f;
}

Vec2 crack_direction(const HoekBrown& hb, const PrincipalStress& s, FailureMode mode,
                     const Vec2& preferred)
{
  const Vec2 e1 = s.direction_1;
  Vec2 d = e1;
  if (mode == FailureMode::shear)
  {
    const double line_angle = 0.25 * M_PI - 0.5 * hb.friction_angle(s.sigma_3);
    const double c = std::cos(line_angle), sn = std::sin(line_angle);
    const Vec2 plus(c * e1.x() - sn * e1.y(), sn * e1.x() + c * e1.y());
    const Vec2 minus(c * e1.x() + sn * e1.y(), -sn * e1.x() + c * e1.y());
    d = std::abs(minus.dot(preferred)) > std::abs(plus.dot(preferred)) ? minus : plus;
  }
  if (d.dot(preferred) < 0.0)
    d = -d;
  return d;
}

} // namespace rubble::fem
