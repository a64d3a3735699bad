// Disparity resampling between grids: values scale with the grid width, a linear ramp is kept,
// unknown pixels are neither filled nor mixed into known ones, bad maps are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/depth/disparity_resample.hpp"

namespace sylva::depth {
namespace {

constexpr float kUnknownDisparity = std::numeric_limits<float>::quiet_NaN();

TEST(DisparityResample, ConstantDisparityScalesWithTheGridWidth) {
  const cv::Mat half(60, 80, CV_32FC1, cv::Scalar(10.0f));
  const cv::Mat full = resampleDisparity(half, {160, 120});
  ASSERT_EQ(full.size(), cv::Size(160, 120));
  for (int y = 0; y < full.rows; ++y)
    for (int x = 0; x < full.cols; ++x) ASSERT_FLOAT_EQ(full.at<float>(y, x), 20.0f) << x << "," << y;
  const cv::Mat quarter = resampleDisparity(half, {40, 30});
  EXPECT_FLOAT_EQ(quarter.at<float>(15, 20), 5.0f);
}

TEST(DisparityResample, LinearRampStaysLinearInTheInterior) {
  // d(x) = 4 + 0.1 x on the small grid; pixel centres map as x_small = (x_big + 0.5) / 2 - 0.5.
  cv::Mat small(40, 100, CV_32FC1);
  for (int y = 0; y < small.rows; ++y)
    for (int x = 0; x < small.cols; ++x) small.at<float>(y, x) = 4.0f + 0.1f * x;
  const cv::Mat big = resampleDisparity(small, {200, 80});
  for (int x = 2; x < 198; ++x) {
    const double xs = (x + 0.5) / 2.0 - 0.5;
    EXPECT_NEAR(big.at<float>(40, x), 2.0 * (4.0 + 0.1 * xs), 1e-4) << x;
  }
}

TEST(DisparityResample, HolesStayHolesAndAreNeverMixedIn) {
  cv::Mat d(50, 50, CV_32FC1, cv::Scalar(8.0f));
  d(cv::Rect(20, 20, 10, 10)).setTo(kUnknownDisparity);
  d.at<float>(5, 5) = 0.0f;  // <= 0 is unknown as well
  const cv::Mat up = resampleDisparity(d, {100, 100});
  int unknown = 0;
  for (int y = 0; y < up.rows; ++y)
    for (int x = 0; x < up.cols; ++x) {
      const float v = up.at<float>(y, x);
      if (std::isnan(v)) {
        ++unknown;
        continue;
      }
      ASSERT_FLOAT_EQ(v, 16.0f) << x << "," << y;  // a mix with a hole would pull it down
    }
  // The 20 x 20 hole on the big grid (plus at most a one-pixel rim) is unknown.
  for (int y = 42; y < 58; ++y)
    for (int x = 42; x < 58; ++x) EXPECT_TRUE(std::isnan(up.at<float>(y, x))) << x << "," << y;
  EXPECT_GE(unknown, 400);
  EXPECT_LE(unknown, 22 * 22 + 4 * 4);
}

TEST(DisparityResample, RefusesBadMaps) {
  EXPECT_THROW(resampleDisparity(cv::Mat(), {10, 10}), Error);
  EXPECT_THROW(resampleDisparity(cv::Mat(10, 10, CV_8UC1, cv::Scalar(3)), {10, 10}), Error);
  EXPECT_THROW(resampleDisparity(cv::Mat(10, 10, CV_32FC1, cv::Scalar(3)), {0, 10}), Error);
}

}  // namespace
}  // namespace sylva::depth
