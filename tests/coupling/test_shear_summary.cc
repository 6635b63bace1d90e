/// summarize_shear: the peak measures of a biaxial shear are those of the curve, not of one
/// sample. Synthetic sample series with closed-form peaks.

#include "rubble/stage_runner.h"

#include <cmath>
#include <gtest/gtest.h>
#include <vector>

using namespace rubble;

namespace
{
constexpr double kPi = 3.14159265358979323846;
constexpr double kSigma2 = 1e6;      ///< Pa, the confining stress of the series
constexpr double kPeakQ = 2e6;       ///< Pa, the true peak of sigma_1 - sigma_2
constexpr double kPeakStrain = 0.10; ///< 1, where the true peak lies
constexpr double kStrainStep = 1e-4; ///< 1, between samples (0.01 %)
constexpr double kLastStrain = 0.18; ///< 1, the end of the shear

/// A smooth hump q(e) = kPeakQ sin(pi e / (2 kPeakStrain)) up to the peak, then a softening
/// to 3/4 of it; with every other sample offset by +noise (a sample-to-sample oscillation)
/// and one sample at `spike_at` raised by `spike`.
std::vector<StageSample> series(double noise, double spike_at, double spike)
{
  std::vector<StageSample> s;
  for (int i = 0; i * kStrainStep <= kLastStrain + 1e-12; ++i)
  {
    const double e = i * kStrainStep;
    double q = e <= kPeakStrain ? kPeakQ * std::sin(kPi * e / (2 * kPeakStrain))
                                : kPeakQ * (0.75 + 0.25 * std::cos(kPi * (e - kPeakStrain) /
                                                                   (kLastStrain - kPeakStrain)));
    if (i % 2 == 1)
      q += noise;
    if (std::abs(e - spike_at) < 0.5 * kStrainStep)
      q += spike;
    StageSample x;
    x.stage = 3;
    x.axial_strain = e;
    x.sigma_2 = kSigma2;
    x.sigma_1 = kSigma2 + q;
    x.deviatoric = q;
    x.friction_angle = std::asin(q / (x.sigma_1 + x.sigma_2));
    x.volumetric_strain = 0.01 * std::sin(kPi * e / kLastStrain); // contracts by 1 %, recovers
    s.push_back(x);
  }
  return s;
}
} // namespace

TEST(ShearSummary, AFlatTopCurveGivesItsPeakAndAngle)
{
  // Without noise the averaged hump differs from the true one by its curvature over half the
  // 0.5 % window: q'' (w/2)^2 / 6 = kPeakQ (pi / (2 * 0.1))^2 (0.0025)^2 / 6 = 5e-4 kPeakQ.
  constexpr double kCurvatureTolerance = 1e-3;
  const ShearSummary s = summarize_shear(series(0.0, -1.0, 0.0), 3);
  EXPECT_NEAR(s.peak_deviatoric / kPeakQ, 1.0, kCurvatureTolerance);
  EXPECT_NEAR(s.axial_strain_at_peak, kPeakStrain, 0.0025); // within half the window
  const double phi = std::asin(kPeakQ / (kPeakQ + 2 * kSigma2));
  EXPECT_NEAR(s.max_friction_angle, phi, kCurvatureTolerance * phi);
  EXPECT_NEAR(s.max_stress_ratio, 1.0 + kPeakQ / kSigma2, kCurvatureTolerance * 3.0);
  EXPECT_NEAR(s.max_volumetric_strain, 0.01, kCurvatureTolerance * 0.01);
  EXPECT_NEAR(s.final_volumetric_strain, 0.0, 1e-12);
}

TEST(ShearSummary, OneSpikeOrASampleToSampleOscillationDoesNotMakeAPeak)
{
  // A single sample raised by the whole peak, at 5 % strain: averaged over the ~50 samples of
  // the window it adds at most kPeakQ / 50 there, far below the hump's peak; the raw maximum
  // would have read 2 kPeakQ-ish. An oscillation of +-10 % of the peak from sample to sample
  // averages to its mean (+5 %).
  constexpr double kCurvatureTolerance = 1e-3;
  const ShearSummary spiked = summarize_shear(series(0.0, 0.05, 2 * kPeakQ), 3);
  EXPECT_NEAR(spiked.peak_deviatoric / kPeakQ, 1.0, kCurvatureTolerance);
  EXPECT_NEAR(spiked.axial_strain_at_peak, kPeakStrain, 0.0025);
  const ShearSummary noisy = summarize_shear(series(0.1 * kPeakQ, -1.0, 0.0), 3);
  EXPECT_NEAR(noisy.peak_deviatoric / kPeakQ, 1.05, 2 * kCurvatureTolerance);
}
