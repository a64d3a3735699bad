// MultiCam geometry (calibration/multicam_geometry.hpp) against analytic answers: eq. 5.2 / 5.3 on
// an ideal flat ground and a raised plane, the two reconstructions agreeing, eq. 5.1, the three
// PMD validity tests, and the error paths.
#include <gtest/gtest.h>

#include <cmath>

#include "sylva/calibration/multicam_geometry.hpp"
#include "sylva/core/error.hpp"

namespace sylva::calibration {
namespace {

MultiCamIntrinsics standardIntrinsics() {
  MultiCamIntrinsics in;
  const double fxColour = 320.0 / std::tan(25.0 * M_PI / 180.0);  // 640 px, 50 deg
  in.fx = in.fy = fxColour / 10.0;
  in.cx = 32.0;
  in.cy = 24.0;
  in.pmdSize = {64, 48};
  in.colourSize = {640, 480};
  return in;
}

const MultiCamMount kLookDown{1.2, 29.2};

TEST(MultiCamGeometry, LookDownPitchIsEq51) {
  EXPECT_NEAR(lookDownPitch(1.2, 7.0, 38.0), std::asin(1.2 / 7.0) * 180 / M_PI + 19.0, 1e-12);
  EXPECT_THROW(lookDownPitch(2.0, 1.0, 30), Error);
  EXPECT_THROW(lookDownPitch(1.0, 7.0, 0), Error);
  EXPECT_NEAR(verticalFov(240.0, 480), 90.0, 1e-12);
}

TEST(MultiCamGeometry, IdealFlatGroundGivesZeroHeightAndMatchesIntrinsics) {
  const MultiCamIntrinsics in = standardIntrinsics();
  FlatGroundReference ref{idealFlatGroundRange(in, kLookDown), kLookDown, "ref.tiff"};
  const MultiCamPoints flat = reconstructFlatGround(ref.range, {}, ref, in, kLookDown, "a1.tiff");
  const MultiCamPoints full = reconstructFromIntrinsics(ref.range, {}, in, kLookDown, "a1.tiff");
  int n = 0;
  for (int j = 0; j < 48; ++j)
    for (int i = 0; i < 64; ++i) {
      if (!std::isfinite(ref.range.at<float>(j, i))) continue;
      ++n;
      EXPECT_NEAR(flat.height.at<float>(j, i), 0.0, 1e-6);
      EXPECT_NEAR(full.height.at<float>(j, i), 0.0, 1e-4);
      const cv::Vec3f a = flat.points.at<cv::Vec3f>(j, i), b = full.points.at<cv::Vec3f>(j, i);
      EXPECT_NEAR(cv::norm(a - b), 0.0, 1e-3 * std::max(1.0f, ref.range.at<float>(j, i)));
    }
  EXPECT_EQ(n, 64 * 48);  // the look-down view sees ground everywhere
  // The far rows' fast-growing distances are a smooth surface, not flying pixels.
  cv::Mat s[4];
  for (cv::Mat& m : s) m = cv::Mat(in.pmdSize, CV_32F, cv::Scalar(1000));
  const PmdValidity v = pmdValidity(s, cv::Mat(in.pmdSize, CV_32F, cv::Scalar(500)), ref.range, PmdValidityParams{}, "a1");
  EXPECT_EQ(v.flyingCount, 0);
}

TEST(MultiCamGeometry, RaisedPlaneGivesItsHeight) {
  // A horizontal plane at height hb cuts each ray at d = r (H - hb) / H: eq. 5.2 gives hb exactly,
  // eq. 5.3 the horizontal distance of that point.
  const MultiCamIntrinsics in = standardIntrinsics();
  const FlatGroundReference ref{idealFlatGroundRange(in, kLookDown), kLookDown, "ref.tiff"};
  const double hb = 0.4;
  const cv::Mat d = ref.range * ((kLookDown.heightM - hb) / kLookDown.heightM);
  const MultiCamPoints flat = reconstructFlatGround(d, {}, ref, in, kLookDown, "a1.tiff");
  const MultiCamPoints full = reconstructFromIntrinsics(d, {}, in, kLookDown, "a1.tiff");
  for (int j = 0; j < 48; j += 7)
    for (int i = 0; i < 64; i += 9) {
      EXPECT_NEAR(flat.height.at<float>(j, i), hb, 1e-5);
      EXPECT_NEAR(full.height.at<float>(j, i), hb, 1e-4);
      EXPECT_NEAR(flat.ground.at<float>(j, i), full.ground.at<float>(j, i), 2e-3);
    }
  EXPECT_NEAR(flatGroundDistance(5.0, 0.0, 3.0), 4.0, 1e-12);
  EXPECT_NEAR(flatGroundDistance(5.0, 1.5, 3.0), 2.0, 1e-12);
  EXPECT_NEAR(flatGroundHeight(5.0, 2.5, 3.0), 1.5, 1e-12);
}

TEST(MultiCamGeometry, ValidityFlagsWeakSaturatedAndFlyingPixels) {
  const cv::Size size(8, 3);
  cv::Mat s[4];
  for (cv::Mat& m : s) m = cv::Mat(size, CV_32F, cv::Scalar(1000));
  cv::Mat amp(size, CV_32F, cv::Scalar(500)), dist(size, CV_32F, cv::Scalar(2.0));
  // A depth edge 2 m -> 5 m with one mixed pixel at 3.4 m between them (row 1, column 4).
  for (int j = 0; j < 3; ++j)
    for (int i = 5; i < 8; ++i) dist.at<float>(j, i) = 5.0f;
  dist.at<float>(1, 4) = 3.4f;
  amp.at<float>(0, 0) = 5.0f;       // weak
  s[2].at<float>(2, 1) = 100000.0f;  // saturated sample
  const PmdValidity v = pmdValidity(s, amp, dist, PmdValidityParams{}, "a1.tiff");
  EXPECT_EQ(v.weak.at<std::uint8_t>(0, 0), 255);
  EXPECT_EQ(v.saturated.at<std::uint8_t>(2, 1), 255);
  EXPECT_EQ(v.flying.at<std::uint8_t>(1, 4), 255);
  // The clean sides of a depth edge are no flying pixels.
  EXPECT_EQ(v.flying.at<std::uint8_t>(1, 3), 0);
  EXPECT_EQ(v.flying.at<std::uint8_t>(1, 5), 0);
  EXPECT_EQ(v.weakCount, 1);
  EXPECT_EQ(v.saturatedCount, 1);
  EXPECT_EQ(v.flyingCount, 1);
  EXPECT_EQ(v.validCount, 24 - 3);
}

TEST(MultiCamGeometry, BadInputNamesTheFile) {
  const MultiCamIntrinsics in = standardIntrinsics();
  const FlatGroundReference ref{idealFlatGroundRange(in, kLookDown), kLookDown, "run/multicam_ground_reference.tiff"};
  const cv::Mat wrong(24, 32, CV_32F, cv::Scalar(2.0));
  try {
    reconstructFlatGround(wrong, {}, ref, in, kLookDown, "run/multicam_0000_pmd_a1.tiff");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "run/multicam_0000_pmd_a1.tiff");
  }
  try {
    reconstructFlatGround(ref.range, {}, FlatGroundReference{{}, kLookDown, "missing.tiff"}, in, kLookDown, "a1");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "missing.tiff");
  }
  try {
    reconstructFlatGround(ref.range, {}, ref, in, MultiCamMount{1.2, 5.0}, "a1");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "run/multicam_ground_reference.tiff");
    EXPECT_NE(e.problem().find("another pose"), std::string::npos);
  }
  cv::Mat s[4] = {wrong, wrong, wrong, wrong};
  EXPECT_THROW(pmdValidity(s, ref.range, ref.range, PmdValidityParams{}, "a1"), Error);
}

}  // namespace
}  // namespace sylva::calibration
