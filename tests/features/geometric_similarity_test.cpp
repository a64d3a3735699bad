// Geometric similarity features (§9.4.2.1, eq. 9.8-9.11): analytic answers on synthetic grids.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sylva/core/error.hpp"
#include "sylva/features/geometric_similarity.hpp"

namespace sylva::features {
namespace {

// rows x cols grid of points on the plane z = a x + b y + c (x along columns, y along rows).
cv::Mat planeGrid(int rows, int cols, double a, double b, double c, double step) {
  cv::Mat g(rows, cols, CV_32FC3);
  for (int r = 0; r < rows; ++r)
    for (int q = 0; q < cols; ++q) {
      const double x = q * step, y = r * step;
      g.at<cv::Vec3f>(r, q) = cv::Vec3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(a * x + b * y + c));
    }
  return g;
}

double meanFinite(const cv::Mat& w) {
  double s = 0;
  int n = 0;
  for (int r = 0; r < w.rows; ++r)
    for (int c = 0; c < w.cols; ++c)
      if (std::isfinite(w.at<float>(r, c))) {
        s += w.at<float>(r, c);
        ++n;
      }
  return n ? s / n : std::nan("");
}

TEST(GeometricSimilarity, PlanarPatchGivesZero) {
  const cv::Mat w = geometricSimilarityWeights(planeGrid(20, 30, 0.3, -0.7, 2.0, 0.1));
  int finite = 0;
  for (int r = 0; r < w.rows; ++r)
    for (int c = 0; c < w.cols; ++c)
      if (std::isfinite(w.at<float>(r, c))) {
        ++finite;
        EXPECT_NEAR(w.at<float>(r, c), 0.0, 1e-4);
      }
  EXPECT_EQ(finite, 20 * 30);  // every point is covered by some window with a plane
}

TEST(GeometricSimilarity, RoughBlobIsLargerThanPlane) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  cv::Mat blob(20, 30, CV_32FC3);
  for (int r = 0; r < blob.rows; ++r)
    for (int c = 0; c < blob.cols; ++c) blob.at<cv::Vec3f>(r, c) = cv::Vec3f(u(rng), u(rng), u(rng));
  const double rough = meanFinite(geometricSimilarityWeights(blob));
  const double plane = meanFinite(geometricSimilarityWeights(planeGrid(20, 30, 0, 0, 0, 0.1)));
  EXPECT_GT(rough, 0.1);
  EXPECT_LT(plane, 1e-4);
}

TEST(GeometricSimilarity, InvariantToScaleAndRigidMotion) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0, 0.02f);
  cv::Mat g = planeGrid(15, 15, 0.2, 0.1, 0, 0.1);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) g.at<cv::Vec3f>(r, c)[2] += n(rng);
  const cv::Mat w0 = geometricSimilarityWeights(g);
  // Rotate 30 degrees about z, translate, scale by 5.
  cv::Mat h = g.clone();
  const float cs = std::cos(0.5236f), sn = std::sin(0.5236f);
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c) {
      const cv::Vec3f p = g.at<cv::Vec3f>(r, c);
      h.at<cv::Vec3f>(r, c) = 5.0f * cv::Vec3f(cs * p[0] - sn * p[1] + 3, sn * p[0] + cs * p[1] - 1, p[2] + 10);
    }
  const cv::Mat w1 = geometricSimilarityWeights(h);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) EXPECT_NEAR(w0.at<float>(r, c), w1.at<float>(r, c), 1e-3);
  EXPECT_GT(meanFinite(w0), 1e-3);  // the noise is seen
}

TEST(GeometricSimilarity, MissingCellsAndRegionStatistics) {
  cv::Mat g = planeGrid(10, 10, 0, 0, 0, 1);
  g.at<cv::Vec3f>(5, 5)[0] = std::nanf("");
  const cv::Mat w = geometricSimilarityWeights(g);
  EXPECT_TRUE(std::isnan(w.at<float>(5, 5)));
  const GeometricSimilarityStats s =
      regionGeometricSimilarity({1.0f, 3.0f, std::nanf(""), 5.0f}, {0, 0, 0, -1}, 2);
  EXPECT_FLOAT_EQ(s.mean[0], 2.0f);
  EXPECT_FLOAT_EQ(s.stddev[0], 1.0f);  // population standard deviation (eq. 9.11)
  EXPECT_TRUE(std::isnan(s.mean[1]));
  EXPECT_THROW(geometricSimilarityWeights(cv::Mat(3, 3, CV_32FC1)), Error);
  GeometricSimilarityParams bad;
  bad.reach = 0;
  EXPECT_THROW(geometricSimilarityWeights(g, bad), Error);
}

}  // namespace
}  // namespace sylva::features
