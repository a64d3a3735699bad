// PMD four-phase decoding (eq. 2.7-2.10) against analytic samples.
#include <gtest/gtest.h>

#include <cmath>

#include "sylva/calibration/pmd.hpp"
#include "sylva/core/error.hpp"

namespace sylva::calibration {
namespace {

constexpr double kF = 20e6;

TEST(PmdDecode, AmbiguityRangeIsHalfTheModulationWavelength) {
  EXPECT_NEAR(pmdAmbiguityRangeM(20e6), 7.4948, 1e-4);  // §2.4: "limited to 7.5 m" at 20 MHz
  EXPECT_NEAR(pmdAmbiguityRangeM(10e6), 2 * 7.4948, 2e-4);
  EXPECT_THROW(pmdAmbiguityRangeM(0.0), Error);
  EXPECT_THROW(pmdAmbiguityRangeM(std::nan("")), Error);
}

TEST(PmdDecode, RecoversDistanceAmplitudeOffsetAndWraps) {
  const double range = pmdAmbiguityRangeM(kF);
  for (double d = 0.05; d < 20.0; d += 0.37) {
    double A[4];
    encodePmd(d, 800.0, 5000.0, kF, A);
    const PmdSample s = decodePmd(A[0], A[1], A[2], A[3], kF);
    const double expected = std::fmod(d, range);
    EXPECT_NEAR(s.distanceM, expected, 1e-9) << d;
    EXPECT_NEAR(s.amplitude, 800.0, 1e-9);
    EXPECT_NEAR(s.offset, 5000.0, 1e-9);
    EXPECT_GE(s.phase, 0.0);
    EXPECT_LT(s.phase, 2 * M_PI);
  }
  double A[4];
  encodePmd(9.0, 100.0, 1000.0, kF, A);
  EXPECT_NEAR(decodePmd(A[0], A[1], A[2], A[3], kF).distanceM, 9.0 - 7.4948,
              1e-3);  // 9 m reads ~1.5 m
}

TEST(PmdDecode, MatchesTheDissertationFormulasLiterally) {
  // First quadrant (A1 > A3, A2 > A4): eq. 2.7's plain arctan is the phase.
  const double a1 = 1300, a2 = 1700, a3 = 900, a4 = 1100;
  const PmdSample s = decodePmd(a1, a2, a3, a4, kF);
  EXPECT_NEAR(s.phase, std::atan((a1 - a3) / (a2 - a4)), 1e-12);
  EXPECT_NEAR(s.distanceM, kSpeedOfLightMps * s.phase / (4 * M_PI * kF), 1e-12);  // eq. 2.8
  EXPECT_NEAR(s.amplitude, std::sqrt((a1 - a3) * (a1 - a3) + (a2 - a4) * (a2 - a4)) / 2,
              1e-12);                                     // eq. 2.9
  EXPECT_NEAR(s.offset, (a1 + a2 + a3 + a4) / 4, 1e-12);  // eq. 2.10
  const PmdSample flat = decodePmd(500, 500, 500, 500, kF);
  EXPECT_EQ(flat.amplitude, 0.0);
  EXPECT_EQ(flat.distanceM, 0.0);
}

TEST(PmdDecode, ImageOverloadMatchesScalarAndRejectsBadInput) {
  cv::Mat A[4];
  for (cv::Mat& m : A) m.create(3, 5, CV_32F);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      double s[4];
      encodePmd(0.4 * (y * 5 + x), 100.0 + x, 2000.0 + y, kF, s);
      for (int k = 0; k < 4; ++k) A[k].at<float>(y, x) = static_cast<float>(s[k]);
    }
  const PmdDecoded d = decodePmd(A[0], A[1], A[2], A[3], kF);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      const PmdSample s = decodePmd(A[0].at<float>(y, x), A[1].at<float>(y, x),
                                    A[2].at<float>(y, x), A[3].at<float>(y, x), kF);
      EXPECT_FLOAT_EQ(d.distance.at<float>(y, x), static_cast<float>(s.distanceM));
      EXPECT_FLOAT_EQ(d.amplitude.at<float>(y, x), static_cast<float>(s.amplitude));
      EXPECT_NEAR(d.distance.at<float>(y, x), std::fmod(0.4 * (y * 5 + x), pmdAmbiguityRangeM(kF)),
                  2e-3);
    }
  EXPECT_THROW(decodePmd(A[0], A[1], A[2], cv::Mat(2, 5, CV_32F, 0.0f), kF), Error);
  EXPECT_THROW(decodePmd(A[0], A[1], A[2], cv::Mat(3, 5, CV_8U, 0.0), kF), Error);
  EXPECT_THROW(decodePmd(A[0], A[1], A[2], A[3], -1.0), Error);
}

}  // namespace
}  // namespace sylva::calibration
