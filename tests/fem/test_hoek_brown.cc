// Hoek–Brown (Eq. 13–16) and the safety factors (Eq. 14–15) against values worked by hand
// for sigma_ci = 100 MPa, m_i = 10 (so sigma_t = 10 MPa).
#include "rubble/fem/hoek_brown.h"

#include <cmath>
#include <gtest/gtest.h>

namespace rubble::fem
{
namespace
{
/// Relative tolerance on hand-worked values: they are closed forms evaluated in double
/// precision (a few ulps), so 1e-12 only absorbs the rounding of sqrt/asin.
constexpr double kHand = 1e-12;

HoekBrown rock()
{
  return HoekBrown{100.0e6, 10.0};
}

TEST(HoekBrown, TensileStrengthIsUcsOverMi)
{
  EXPECT_NEAR(rock().tensile_strength(), 10.0e6, kHand * 10.0e6);
}

TEST(HoekBrown, FailureStressByHand)
{
  const HoekBrown hb = rock();
  // sigma_3 = 0: the UCS.
  EXPECT_NEAR(hb.sigma_1_at_failure(0.0), 100.0e6, kHand * 100.0e6);
  // sigma_3 = 10 MPa: 10 + 100 sqrt(10 * 0.1 + 1) = 10 + 100 sqrt(2) MPa.
  EXPECT_NEAR(hb.sigma_1_at_failure(10.0e6), 10.0e6 + 100.0e6 * std::sqrt(2.0), kHand * 2e8);
  // sigma_3 = -5 MPa: -5 + 100 sqrt(0.5) MPa.
  EXPECT_NEAR(hb.sigma_1_at_failure(-5.0e6), -5.0e6 + 100.0e6 * std::sqrt(0.5), kHand * 1e8);
  // At and beyond the tensile cut-off the root vanishes.
  EXPECT_NEAR(hb.sigma_1_at_failure(-10.0e6), -10.0e6, kHand * 1e7);
  EXPECT_NEAR(hb.sigma_1_at_failure(-20.0e6), -20.0e6, kHand * 1e7);
}

TEST(HoekBrown, FrictionAngleEq16ByHand)
{
  const HoekBrown hb = rock();
  // sigma_3 = 0: term = 6 a m_i = 30; phi = asin(30 / (2 * 1.5 * 2.5 + 30)) = asin(0.8).
  EXPECT_NEAR(hb.friction_angle(0.0), std::asin(0.8), kHand);
  // sigma_3 = 30 MPa: argument 4, term = 30 / 2 = 15; phi = asin(15 / 22.5).
  EXPECT_NEAR(hb.friction_angle(30.0e6), std::asin(15.0 / 22.5), kHand);
  // Tensile cut-off: phi -> 90 deg, to the 1e-3 rad that kMinRootArgument leaves
  // (sqrt(2 x 7.5 / 3e7) = 7.1e-4 rad for m_i = 10).
  EXPECT_NEAR(hb.friction_angle(-10.0e6), 0.5 * M_PI, 1e-3);
  EXPECT_GT(hb.friction_angle(-9.99e6), hb.friction_angle(-5.0e6));
}

TEST(HoekBrown, PrincipalStressesCompressionPositive)
{
  // Tension-positive sxx = -50 MPa (compression), syy = +5 MPa (tension).
  const PrincipalStress p = principal_compression(-50.0e6, 5.0e6, 0.0);
  EXPECT_NEAR(p.sigma_1, 50.0e6, kHand * 5e7);
  EXPECT_NEAR(p.sigma_3, -5.0e6, kHand * 5e7);
  EXPECT_NEAR(std::abs(p.direction_1.x()), 1.0, kHand);
  // Pure shear 10 MPa: principal +-10 MPa at 45 degrees.
  const PrincipalStress q = principal_compression(0.0, 0.0, 10.0e6);
  EXPECT_NEAR(q.sigma_1, 10.0e6, kHand * 1e7);
  EXPECT_NEAR(q.sigma_3, -10.0e6, kHand * 1e7);
  EXPECT_NEAR(std::abs(q.direction_1.x()), std::sqrt(0.5), kHand);
  EXPECT_LT(q.direction_1.x() * q.direction_1.y(), 0.0); // compression along (1, -1)
}

TEST(HoekBrown, SafetyFactorsByHand)
{
  const HoekBrown hb = rock();
  // sigma_1 = 50, sigma_3 = -5 MPa: tensile 10 / 5 = 2; shear (-5 + 100 sqrt(0.5)) / 50.
  const SafetyFactor a = safety_factor(hb, {50.0e6, -5.0e6, Vec2(1, 0)});
  EXPECT_NEAR(a.tensile, 2.0, kHand);
  EXPECT_NEAR(a.shear, (-5.0 + 100.0 * std::sqrt(0.5)) / 50.0, kHand);
  EXPECT_EQ(a.mode, FailureMode::none);
  // sigma_1 = 10, sigma_3 = -12.5 MPa: beyond the cut-off, tensile 0.8 governs.
  const SafetyFactor b = safety_factor(hb, {10.0e6, -12.5e6, Vec2(1, 0)});
  EXPECT_NEAR(b.value, 0.8, kHand);
  EXPECT_EQ(b.mode, FailureMode::tensile);
  // Uniaxial compression 125 MPa: shear 100 / 125 = 0.8 governs, no tension.
  const SafetyFactor c = safety_factor(hb, {125.0e6, 0.0, Vec2(0, 1)});
  EXPECT_NEAR(c.value, 0.8, kHand);
  EXPECT_TRUE(std::isinf(c.tensile));
  EXPECT_EQ(c.mode, FailureMode::shear);
}

TEST(HoekBrown, CrackDirections)
{
  const HoekBrown hb = rock();
  const PrincipalStress vertical{125.0e6, 0.0, Vec2(0, 1)};
  // Tensile: along sigma_1 (perpendicular to sigma_3).
  const Vec2 t = crack_direction(hb, vertical, FailureMode::tensile, Vec2(0.1, 1));
  EXPECT_NEAR(t.y(), 1.0, kHand);
  // Shear at sigma_3 = 0: line at 45 - phi/2 from sigma_1, phi = asin 0.8.
  const double angle = 0.25 * M_PI - 0.5 * std::asin(0.8);
  const Vec2 s = crack_direction(hb, vertical, FailureMode::shear, Vec2(1, 1));
  EXPECT_NEAR(s.y(), std::cos(angle), kHand);
  EXPECT_NEAR(s.x(), std::sin(angle), kHand); // the conjugate closer to (1, 1)
}

} // namespace
} // namespace rubble::fem
