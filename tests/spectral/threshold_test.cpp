// Fixed threshold, Otsu on synthetic distributions, and the seed rule's truth table.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "sylva/core/error.hpp"
#include "sylva/spectral/threshold.hpp"

namespace sylva::spectral {
namespace {

constexpr float kNan32 = std::numeric_limits<float>::quiet_NaN();

TEST(Threshold, FixedAboveAndBelowAndNaNNeverPasses) {
  const cv::Mat idx = (cv::Mat_<float>(1, 5) << -0.5f, 0.3f, 0.31f, kNan32, 0.9f);
  const cv::Mat up = thresholdMask(idx, 0.3);
  ASSERT_EQ(up.type(), CV_8UC1);
  EXPECT_EQ(up.at<unsigned char>(0, 0), 0);
  EXPECT_EQ(up.at<unsigned char>(0, 1), 255) << "index >= t passes";
  EXPECT_EQ(up.at<unsigned char>(0, 2), 255);
  EXPECT_EQ(up.at<unsigned char>(0, 3), 0);
  EXPECT_EQ(up.at<unsigned char>(0, 4), 255);
  const cv::Mat down = thresholdMask(idx, 0.3, false);
  EXPECT_EQ(down.at<unsigned char>(0, 0), 255);
  EXPECT_EQ(down.at<unsigned char>(0, 1), 255);
  EXPECT_EQ(down.at<unsigned char>(0, 2), 0);
  EXPECT_EQ(down.at<unsigned char>(0, 3), 0) << "NaN fails both ways";
  EXPECT_THROW(thresholdMask(cv::Mat(), 0.3), Error);
}

cv::Mat bimodal(double m0, double m1, double sd, int n0, int n1, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> a(static_cast<float>(m0), static_cast<float>(sd)),
      b(static_cast<float>(m1), static_cast<float>(sd));
  cv::Mat m(1, n0 + n1, CV_32F);
  for (int i = 0; i < n0 + n1; ++i) m.at<float>(0, i) = i < n0 ? a(rng) : b(rng);
  return m;
}

TEST(Threshold, OtsuOnBimodalLandsBetweenTheModes) {
  const cv::Mat idx = bimodal(0.05, 0.6, 0.05, 6000, 3000, 7);
  const double t = otsuThreshold(idx);
  EXPECT_GT(t, 0.2);
  EXPECT_LT(t, 0.45);
  // Shifted modes move the threshold with them.
  const double t2 = otsuThreshold(bimodal(-0.5, 0.1, 0.05, 3000, 3000, 9));
  EXPECT_GT(t2, -0.35);
  EXPECT_LT(t2, -0.05);
}

TEST(Threshold, OtsuIgnoresNaNAndHonoursMask) {
  cv::Mat idx = bimodal(0.0, 1.0, 0.05, 2000, 2000, 3);
  cv::Mat withNaN;
  cv::hconcat(idx, cv::Mat(1, 500, CV_32F, cv::Scalar(kNan32)), withNaN);
  const double t = otsuThreshold(withNaN);
  EXPECT_GT(t, 0.25);
  EXPECT_LT(t, 0.75);
  // Restricting to the two halves of the first mode: a mask over values < 0.5 only sees one mode
  // plus three outliers, so its threshold falls near the outliers.
  cv::Mat three;
  cv::hconcat(bimodal(0.0, 0.2, 0.02, 2000, 2000, 5), cv::Mat(1, 2000, CV_32F, cv::Scalar(5.0f)), three);
  cv::Mat mask(three.size(), CV_8U, cv::Scalar(0));
  mask(cv::Rect(0, 0, 4000, 1)).setTo(255);
  const double tm = otsuThreshold(three, mask);
  EXPECT_GT(tm, 0.05);
  EXPECT_LT(tm, 0.15);
}

TEST(Threshold, OtsuNeedsTwoDistinctValues) {
  EXPECT_THROW(otsuThreshold(cv::Mat(3, 3, CV_32F, cv::Scalar(0.4))), Error);
  EXPECT_THROW(otsuThreshold(cv::Mat(3, 3, CV_32F, cv::Scalar(kNan32))), Error);
  const cv::Mat two = (cv::Mat_<float>(1, 4) << 0.f, 0.f, 1.f, 1.f);
  const double t = otsuThreshold(two);
  EXPECT_GT(t, 0.0);
  EXPECT_LE(t, 1.0);
  EXPECT_THROW(otsuThreshold(two, {}, 1), Error);
}

TEST(Threshold, SeedRuleTruthTable) {
  // (ndvi, mndvi) against tau = 0.429, eta = 0.961: only both-pass pixels are seeds.
  const cv::Mat nd = (cv::Mat_<float>(1, 6) << 0.5f, 0.5f, 0.3f, 0.3f, 0.429f, kNan32);
  const cv::Mat md = (cv::Mat_<float>(1, 6) << 0.97f, 0.9f, 0.97f, 0.9f, 0.961f, 0.99f);
  const cv::Mat s = seedMask(nd, md);
  const int expected[] = {255, 0, 0, 0, 255, 0};
  for (int x = 0; x < 6; ++x) EXPECT_EQ(s.at<unsigned char>(0, x), expected[x]) << "x=" << x;
  EXPECT_THROW(seedMask(nd, cv::Mat(1, 5, CV_32F, cv::Scalar(1))), Error);
}

}  // namespace
}  // namespace sylva::spectral
