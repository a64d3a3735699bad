// Disparity metrics: analytic cases for every key (holes counted bad, non-occluded subset, MAE
// over covered pixels, the facet measure's median rule).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/eval/depth_metrics.hpp"

namespace sylva::eval {
namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(DepthMetrics, PerfectPredictionScoresZeroBadFullCoverage) {
  const cv::Mat truth(10, 10, CV_32FC1, cv::Scalar(20.0f));
  Segmentation facets;
  facets.labels = cv::Mat(10, 10, CV_32SC1, cv::Scalar(0));
  facets.count = 1;
  const DepthMetrics m = evaluateDisparity(truth, truth, {}, &facets);
  EXPECT_DOUBLE_EQ(m.bad1, 0.0);
  EXPECT_DOUBLE_EQ(m.bad2, 0.0);
  EXPECT_DOUBLE_EQ(m.mae, 0.0);
  EXPECT_DOUBLE_EQ(m.coverage, 1.0);
  EXPECT_DOUBLE_EQ(m.facetsWithinTolerance, 1.0);
  EXPECT_TRUE(std::isnan(m.bad1NonOcc));
  EXPECT_TRUE(toJson(m)["bad1_nonocc"].is_null());
}

TEST(DepthMetrics, HolesCountAsBadAndErrorsSplitAtOneAndTwoPixels) {
  cv::Mat truth(1, 10, CV_32FC1, cv::Scalar(10.0f));
  truth.at<float>(0, 9) = kNaN;  // no truth: not evaluated
  cv::Mat pred = truth.clone();
  pred.at<float>(0, 0) = kNaN;   // hole
  pred.at<float>(0, 1) = 11.5f;  // bad at 1 px, good at 2 px
  pred.at<float>(0, 2) = 13.0f;  // bad at both
  pred.at<float>(0, 3) = 10.9f;  // good
  cv::Mat nonocc(1, 10, CV_8UC1, cv::Scalar(255));
  nonocc.at<std::uint8_t>(0, 0) = 0;  // the hole is occluded
  const DepthMetrics m = evaluateDisparity(pred, truth, nonocc);
  EXPECT_EQ(m.evaluatedPixels, 9);
  EXPECT_NEAR(m.bad1, 3.0 / 9, 1e-12);
  EXPECT_NEAR(m.bad2, 2.0 / 9, 1e-12);
  EXPECT_NEAR(m.bad1NonOcc, 2.0 / 8, 1e-12);
  EXPECT_NEAR(m.coverage, 8.0 / 9, 1e-12);
  EXPECT_NEAR(m.mae, (1.5 + 3.0 + 0.9) / 8, 1e-6);
}

TEST(DepthMetrics, FacetIsTrueWhenAtLeastHalfOfItIsWithinTolerance) {
  const cv::Mat truth(4, 10, CV_32FC1, cv::Scalar(30.0f));
  cv::Mat pred = truth.clone();
  Segmentation facets;
  facets.labels = cv::Mat(4, 10, CV_32SC1, cv::Scalar(0));
  facets.labels.colRange(5, 10).setTo(1);
  facets.count = 2;
  pred(cv::Rect(0, 0, 5, 2)).setTo(kNaN);      // facet 0: exactly half holes -> still true
  pred(cv::Rect(5, 0, 5, 3)).setTo(35.0f);     // facet 1: 75 % wrong -> false
  DepthEvalParams p;
  p.facetMinTruthPixels = 5;
  const DepthMetrics m = evaluateDisparity(pred, truth, {}, &facets, p);
  EXPECT_EQ(m.facetsEvaluated, 2);
  EXPECT_DOUBLE_EQ(m.facetsWithinTolerance, 0.5);
  p.facetMinTruthPixels = 100;  // no facet large enough
  EXPECT_TRUE(std::isnan(evaluateDisparity(pred, truth, {}, &facets, p).facetsWithinTolerance));
}

TEST(DepthMetrics, WrongTypesOrSizesThrowNamingTheInput) {
  const cv::Mat truth(4, 4, CV_32FC1, cv::Scalar(1.0f));
  const auto subject = [&](const cv::Mat& pred, const cv::Mat& mask) {
    try {
      evaluateDisparity(pred, truth, mask);
    } catch (const Error& e) {
      return e.subject();
    }
    return std::string("none");
  };
  EXPECT_EQ(subject(cv::Mat(4, 5, CV_32FC1), {}), "prediction");
  EXPECT_EQ(subject(cv::Mat(4, 4, CV_16UC1), {}), "prediction");
  EXPECT_EQ(subject(truth, cv::Mat(3, 4, CV_8UC1)), "mask");
}

}  // namespace
}  // namespace sylva::eval
