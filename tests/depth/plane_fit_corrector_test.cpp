// Analytic tests of the fitting-plane corrector (§2.5.1.3): exact planes come back to float
// precision, gross outliers are removed by the 3 x mean rule, uniform facets take neighbours' planes.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "sylva/core/error.hpp"
#include "sylva/depth/plane_fit_corrector.hpp"

namespace sylva::depth {
namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat planeImage(cv::Size size, const FacetPlane& pl) {
  cv::Mat d(size, CV_32FC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) d.at<float>(y, x) = static_cast<float>(pl.at(x, y));
  return d;
}

// Removes `share` of the pixels (NaN), reproducibly.
void removeShare(cv::Mat& d, double share, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      if (u(rng) < share) d.at<float>(y, x) = kNaN;
}

// Facets as vertical strips of the given widths.
Segmentation strips(cv::Size size, const std::vector<int>& widths) {
  Segmentation s;
  s.labels.create(size, CV_32SC1);
  int x0 = 0;
  for (int id = 0; id < static_cast<int>(widths.size()); ++id) {
    s.labels.colRange(x0, x0 + widths[static_cast<std::size_t>(id)]).setTo(id);
    s.size.push_back(widths[static_cast<std::size_t>(id)] * size.height);
    x0 += widths[static_cast<std::size_t>(id)];
  }
  s.count = static_cast<int>(widths.size());
  return s;
}

// Max |got - truth| / max(1, |truth|) over the pixels where mask != 0 (all when empty).
double maxRelativeError(const cv::Mat& got, const cv::Mat& truth, const cv::Mat& mask = {}) {
  double worst = 0;
  for (int y = 0; y < got.rows; ++y)
    for (int x = 0; x < got.cols; ++x) {
      if (!mask.empty() && !mask.at<std::uint8_t>(y, x)) continue;
      const double g = got.at<float>(y, x), t = truth.at<float>(y, x);
      if (!std::isfinite(g)) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, std::abs(g - t) / std::max(1.0, std::abs(t)));
    }
  return worst;
}

// Float precision of a value of ~50 px computed from a double plane: a few ulps.
constexpr double kFloatTol = 4e-6;

TEST(PlaneFitCorrector, FrontoParallelPlaneWithThirtyPercentRemovedComesBackExactly) {
  const cv::Size size(120, 80);
  const FacetPlane pl{0, 0, 37.25, true};
  const cv::Mat truth = planeImage(size, pl);
  cv::Mat d = truth.clone();
  removeShare(d, 0.30, 1);
  const PlaneFitResult r = PlaneFitCorrector().correct(strips(size, {40, 40, 40}), d);
  EXPECT_LT(maxRelativeError(r.disparity, truth), kFloatTol);
  EXPECT_EQ(r.textured, 3);
  EXPECT_GT(r.filledPixels, 0.25 * size.area());
  EXPECT_EQ(r.unknownPixels, 0);
}

TEST(PlaneFitCorrector, SlantedPlanesWithThirtyPercentRemovedComeBackExactly) {
  const cv::Size size(150, 90);
  const FacetPlane left{0.12, -0.05, 30.0, true}, right{-0.08, 0.1, 45.0, true};
  cv::Mat truth = planeImage(size, left);
  planeImage(size, right).colRange(75, 150).copyTo(truth.colRange(75, 150));
  cv::Mat d = truth.clone();
  removeShare(d, 0.30, 2);
  const PlaneFitResult r = PlaneFitCorrector().correct(strips(size, {75, 75}), d);
  EXPECT_LT(maxRelativeError(r.disparity, truth), kFloatTol);
  ASSERT_EQ(r.facet.size(), 2u);
  EXPECT_NEAR(r.facet[0].plane.a, left.a, 1e-6);
  EXPECT_NEAR(r.facet[1].plane.b, right.b, 1e-6);
  EXPECT_NEAR(r.facet[1].plane.c, right.c, 1e-4);
}

TEST(PlaneFitCorrector, SlantedPlaneThroughTheColourSegmentationComesBackExactly) {
  // A textured colour image over one slanted plane: whatever the superpixels, each lies on it.
  const cv::Size size(160, 120);
  cv::Mat image(size, CV_8UC3);
  cv::RNG rng(7);
  cv::Mat blocks(size.height / 8, size.width / 8, CV_8UC3);
  rng.fill(blocks, cv::RNG::UNIFORM, 0, 255);
  cv::resize(blocks, image, size, 0, 0, cv::INTER_NEAREST);
  const FacetPlane pl{0.07, 0.11, 12.5, true};
  const cv::Mat truth = planeImage(size, pl);
  cv::Mat d = truth.clone();
  removeShare(d, 0.30, 3);
  const PlaneFitResult r = PlaneFitCorrector().correct(image, d);
  EXPECT_GT(r.facets.count, 5);
  EXPECT_LT(maxRelativeError(r.disparity, truth), kFloatTol);
  EXPECT_TRUE(r.timings.ran("segmentation"));
}

TEST(PlaneFitCorrector, TwentyPercentGrossOutliersAreRepairedByTheThreeTimesMeanRule) {
  const cv::Size size(100, 60);
  const FacetPlane pl{0.05, 0.02, 25.0, true};
  const cv::Mat truth = planeImage(size, pl);
  for (bool denoise : {false, true}) {
    cv::Mat d = truth.clone();
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(0, 1), jump(8, 30);
    cv::Mat outlier(size, CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x)
        if (u(rng) < 0.20) {
          d.at<float>(y, x) += static_cast<float>((u(rng) < 0.5 ? -0.5 : 1.0) * jump(rng));
          outlier.at<std::uint8_t>(y, x) = 255;
        }
    PlaneFitParams p;
    p.continuityDenoise = denoise;
    const PlaneFitResult r = PlaneFitCorrector(p).correct(strips(size, {100}), d);
    SCOPED_TRACE(denoise ? "with the eq. 2.19 denoise" : "3 x mean rule alone");
    EXPECT_LT(maxRelativeError(r.disparity, truth), kFloatTol);
    EXPECT_GE(r.replacedPixels, cv::countNonZero(outlier));
    EXPECT_EQ(r.facet[0].kind, FacetKind::Textured);
    if (!denoise) {
      EXPECT_GT(r.facet[0].refits, 0);
    }
  }
}

TEST(PlaneFitCorrector, UniformFacetBetweenTwoPlanesTakesANeighboursPlane) {
  const cv::Size size(120, 60);
  const FacetPlane left{0.1, 0.0, 20.0, true}, right{-0.05, 0.03, 40.0, true};
  cv::Mat d = planeImage(size, left);
  planeImage(size, right).colRange(80, 120).copyTo(d.colRange(80, 120));
  d.colRange(40, 80).setTo(kNaN);  // the uniform middle: no depth at all
  const cv::Mat leftTruth = planeImage(size, left), rightTruth = planeImage(size, right);
  const PlaneFitResult r = PlaneFitCorrector().correct(strips(size, {40, 40, 40}), d);
  ASSERT_EQ(r.facet[1].kind, FacetKind::Uniform);
  const cv::Mat middle = r.disparity.colRange(40, 80);
  const double toLeft = maxRelativeError(middle, leftTruth.colRange(40, 80));
  const double toRight = maxRelativeError(middle, rightTruth.colRange(40, 80));
  EXPECT_LT(std::min(toLeft, toRight), kFloatTol);
  EXPECT_EQ(r.unknownPixels, 0);

  // With a few (< 10 %) own measurements on the right plane, the facet picks the right plane.
  cv::Mat hint = d.clone();
  for (int y = 0; y < size.height; y += 6) hint.at<float>(y, 60) = rightTruth.at<float>(y, 60);
  const PlaneFitResult h = PlaneFitCorrector().correct(strips(size, {40, 40, 40}), hint);
  EXPECT_EQ(h.facet[1].kind, FacetKind::Uniform);
  EXPECT_EQ(h.facet[1].sourceNeighbour, 2);
  EXPECT_LT(maxRelativeError(h.disparity.colRange(40, 80), rightTruth.colRange(40, 80)), kFloatTol);
}

TEST(PlaneFitCorrector, UniformFacetInsideOnePlaneTakesThePooledNeighbourFit) {
  const cv::Size size(120, 60);
  const FacetPlane pl{0.08, -0.04, 30.0, true};
  const cv::Mat truth = planeImage(size, pl);
  cv::Mat d = truth.clone();
  removeShare(d, 0.3, 5);
  d.colRange(40, 80).setTo(kNaN);
  const PlaneFitResult r = PlaneFitCorrector().correct(strips(size, {40, 40, 40}), d);
  EXPECT_EQ(r.facet[1].kind, FacetKind::Uniform);
  EXPECT_EQ(r.facet[1].sourceNeighbour, -1);
  EXPECT_LT(maxRelativeError(r.disparity, truth), kFloatTol);
}

TEST(PlaneFitCorrector, FacetWithoutAnyPlaneNearbyIsRejectedAndLeftUnknown) {
  const cv::Size size(60, 40);
  cv::Mat d(size, CV_32FC1, cv::Scalar(kNaN));
  d.at<float>(5, 5) = 10.0f;  // one lone measurement: too few for any plane
  const PlaneFitResult r = PlaneFitCorrector().correct(strips(size, {60}), d);
  EXPECT_EQ(r.facet[0].kind, FacetKind::Rejected);
  EXPECT_EQ(r.rejected, 1);
  EXPECT_FLOAT_EQ(r.disparity.at<float>(5, 5), 10.0f);
  EXPECT_TRUE(std::isnan(r.disparity.at<float>(0, 0)));
  EXPECT_EQ(r.unknownPixels, size.area() - 1);
}

TEST(PlaneFitCorrector, ResultIsIdenticalForAnyThreadCount) {
  const cv::Size size(200, 150);
  cv::Mat image(size, CV_8UC3);
  cv::RNG rng(11);
  cv::Mat blocks(15, 20, CV_8UC3);
  rng.fill(blocks, cv::RNG::UNIFORM, 0, 255);
  cv::resize(blocks, image, size, 0, 0, cv::INTER_NEAREST);
  cv::Mat d(size, CV_32FC1);
  rng.fill(d, cv::RNG::UNIFORM, 5, 40);
  removeShare(d, 0.5, 6);
  const int before = cv::getNumThreads();
  cv::setNumThreads(1);
  const PlaneFitResult one = PlaneFitCorrector().correct(image, d);
  cv::setNumThreads(2);
  const PlaneFitResult two = PlaneFitCorrector().correct(image, d);
  cv::setNumThreads(before);
  cv::Mat diff;
  cv::compare(one.disparity, two.disparity, diff, cv::CMP_NE);
  // NaN != NaN: compare the NaN masks separately.
  cv::Mat nanOne = one.disparity != one.disparity, nanTwo = two.disparity != two.disparity;
  EXPECT_EQ(cv::countNonZero(nanOne != nanTwo), 0);
  EXPECT_EQ(cv::countNonZero(diff & ~nanOne), 0);
  EXPECT_EQ(one.textured, two.textured);
  EXPECT_EQ(one.uniform, two.uniform);
}

TEST(PlaneFitCorrector, BadInputThrowsNamingTheDisparity) {
  const cv::Size size(40, 30);
  const cv::Mat image(size, CV_8UC3, cv::Scalar(10, 20, 30));
  const PlaneFitCorrector c;
  const auto subjectOf = [&](const cv::Mat& img, const cv::Mat& d) {
    try {
      c.correct(img, d);
    } catch (const Error& e) {
      return e.subject();
    }
    return std::string("no error");
  };
  EXPECT_EQ(subjectOf(image, cv::Mat(size, CV_16UC1, cv::Scalar(5))), "disparity");
  EXPECT_EQ(subjectOf(image, cv::Mat(cv::Size(41, 30), CV_32FC1, cv::Scalar(5))), "disparity");
  EXPECT_EQ(subjectOf(image, cv::Mat(size, CV_32FC1, cv::Scalar(0))), "disparity");
  EXPECT_EQ(subjectOf(image, cv::Mat(size, CV_32FC1, cv::Scalar(kNaN))), "disparity");
  EXPECT_EQ(subjectOf(cv::Mat(size, CV_8UC2), cv::Mat(size, CV_32FC1, cv::Scalar(5))), "image");
  Segmentation bad = strips(size, {40});
  bad.count = 0;  // labels 0 with no facet declared
  EXPECT_THROW(c.correct(bad, cv::Mat(size, CV_32FC1, cv::Scalar(5))), Error);
}

TEST(PlaneFitParams, TableValidatesAndOverrides) {
  PlaneFitParams p;
  EXPECT_NO_THROW(p.validate());
  p.applyOverride("texturedFraction", "0.2");
  EXPECT_DOUBLE_EQ(p.texturedFraction, 0.2);
  p.texturedFraction = 1.5;
  try {
    p.validate();
    FAIL() << "validate accepted texturedFraction 1.5";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "depth.texturedFraction");
  }
  EXPECT_THROW(p.applyOverride("nope", "1"), Error);
  PlaneFitParams q;
  q.readJson(PlaneFitParams{}.toJson());
  EXPECT_EQ(q.toJson(), PlaneFitParams{}.toJson());
}

}  // namespace
}  // namespace sylva::depth
