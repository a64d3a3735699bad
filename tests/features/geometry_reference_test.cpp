// The fast radius / grid kernels against the textbook nanoflann + Eigen reference
// (sylva/features/geometry_reference.hpp): same neighbour counts, same NaN and counting rules,
// eigenvalues within 1e-4 relative. Also: the AVX2 and portable inner loops give the same
// neighbour sets and features.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sylva/features/geometry.hpp"
#include "sylva/features/geometry_reference.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "test_data.hpp"

namespace sf = sylva::features;

namespace {

const std::vector<float> kRadii = {0.3f, 0.5f, 0.8f};

// A contiguous 20 000-point stretch of an Oakland file (file order is scan order, so the stretch
// keeps the full point density that the neighbourhood sizes depend on).
sylva::PointCloud oaklandStretch() {
  const auto path = sylva::test::dataPath("oakland") / "oakland_part3_an.xyz_label_conf";
  sylva::PointCloud all = sylva::io::readOakland(path).cloud;
  sylva::PointCloud c;
  const std::size_t begin = all.size() / 3, end = std::min(all.size(), begin + 20000);
  for (std::size_t i = begin; i < end; ++i) c.push(all.x[i], all.y[i], all.z[i]);
  return c;
}

void expectAgreement(const sf::EigenFeatureSet& ours, const sf::EigenFeatureSet& ref, const char* what) {
  const sf::FeatureAgreement a = sf::compareFeatures(ours, ref);
  EXPECT_EQ(a.countMismatch, 0u) << what;
  EXPECT_EQ(a.nanMismatch, 0u) << what;
  EXPECT_TRUE(a.countersEqual) << what << ": insufficient " << ours.insufficient << " vs " << ref.insufficient;
  EXPECT_EQ(ours.insufficient, ref.insufficient) << what;
  EXPECT_EQ(ours.invalid, ref.invalid) << what;
  EXPECT_LT(a.maxEigenDiffOfLambda0, 1e-4) << what;
  EXPECT_LT(a.maxEigenRelative, 1e-4) << what;
  EXPECT_LT(a.maxNormalisedDiff, 1e-4) << what;
  EXPECT_GT(a.compared, 0u) << what;
  std::printf("%s: compared %zu, insufficient %zu, max |dl|/l0 %.2e, max |dl|/l %.2e\n", what, a.compared,
              ours.insufficient, a.maxEigenDiffOfLambda0, a.maxEigenRelative);
}

// Random urban-like cloud with sparse outliers (fewer than 3 neighbours), exact duplicates
// (coincident points) and invalid points.
sylva::PointCloud syntheticCloud() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 1.0f);
  sylva::PointCloud c;
  for (int i = 0; i < 6000; ++i) {
    const float t = u(rng);
    if (t < 0.5f) c.push(100.0f + 6 * u(rng), 200.0f + 6 * u(rng), 0.01f * g(rng));
    else if (t < 0.7f) c.push(100.0f + 6 * u(rng), 203.0f + 0.01f * g(rng), 3 * u(rng));
    else if (t < 0.8f) c.push(102.0f + 0.02f * g(rng), 201.0f + 0.02f * g(rng), 4 * u(rng));
    else if (t < 0.97f) c.push(104.0f + 0.4f * g(rng), 201.0f + 0.4f * g(rng), 2.0f + 0.4f * g(rng));
    else c.push(90.0f + 30 * u(rng), 180.0f + 30 * u(rng), 20.0f + 10 * u(rng));  // sparse
  }
  for (int i = 0; i < 4; ++i) c.push(130.0f, 230.0f, 40.0f);  // 4 coincident points: degenerate
  c.x[17] = std::numeric_limits<float>::quiet_NaN();           // invalid
  return c;
}

}  // namespace

TEST(GeometryReference, OaklandThreeScalesMatchTheReference) {
  SYLVA_REQUIRE_DATA("oakland");
  const auto c = oaklandStretch();
  ASSERT_GT(c.size(), 10000u);
  const auto ours = sf::computeEigenFeaturesMultiScale(c, kRadii, 3, {false});
  const auto ref = sf::computeEigenFeaturesReference(c, kRadii, 3, {false});
  ASSERT_EQ(ours.size(), 3u);
  ASSERT_EQ(ref.size(), 3u);
  expectAgreement(ours[0], ref[0], "oakland r 0.3");
  expectAgreement(ours[1], ref[1], "oakland r 0.5");
  expectAgreement(ours[2], ref[2], "oakland r 0.8");
  EXPECT_GT(ours[0].insufficient, 0u);  // the NaN rule is exercised on real data too
}

TEST(GeometryReference, SyntheticCloudWithDegenerateAndSparsePoints) {
  const auto c = syntheticCloud();
  const auto ours = sf::computeEigenFeaturesMultiScale(c, kRadii, 3, {true});
  const auto ref = sf::computeEigenFeaturesReference(c, kRadii, 3, {true});
  for (std::size_t s = 0; s < kRadii.size(); ++s) {
    expectAgreement(ours[s], ref[s], "synthetic");
    EXPECT_EQ(ours[s].invalid, 1u);
    EXPECT_GE(ours[s].degenerate, 4u);  // the coincident quadruple
    EXPECT_GT(ours[s].insufficient, 10u);
  }
  // Minimum-points rule beyond 3 (both sides count the same points as insufficient).
  const auto ours10 = sf::computeEigenFeaturesMultiScale(c, {0.3f}, 10, {false});
  const auto ref10 = sf::computeEigenFeaturesReference(c, {0.3f}, 10, {false});
  expectAgreement(ours10[0], ref10[0], "synthetic minPoints 10");
  EXPECT_GT(ours10[0].insufficient, ours[0].insufficient);
}

TEST(GeometryReference, PortableAndSimdKernelsAgree) {
  const auto c = syntheticCloud();
  sf::GeometryOptions simd{true}, portable{true};
  portable.portableKernel = true;
  const auto a = sf::computeEigenFeaturesMultiScale(c, kRadii, 3, simd);
  const auto b = sf::computeEigenFeaturesMultiScale(c, kRadii, 3, portable);
  for (std::size_t s = 0; s < kRadii.size(); ++s) {
    EXPECT_EQ(a[s].neighbours, b[s].neighbours);
    const sf::FeatureAgreement g = sf::compareFeatures(a[s], b[s]);
    EXPECT_EQ(g.nanMismatch, 0u);
    EXPECT_LT(g.maxEigenDiffOfLambda0, 1e-9);
  }
  // Same-segment filtering goes through the same two loops.
  sf::SameSegment same;
  same.base = sf::Radius{0.5f, 3};
  same.segmentOfPoint.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) same.segmentOfPoint[i] = c.z[i] > 1.0f ? 1 : (i % 50 == 0 ? -1 : 0);
  const auto fa = sf::computeEigenFeatures(c, same, simd);
  const auto fb = sf::computeEigenFeatures(c, same, portable);
  EXPECT_EQ(fa.neighbours, fb.neighbours);
  EXPECT_EQ(fa.insufficient, fb.insufficient);
}

TEST(GeometryReference, GridWindowsMatchTheReference) {
  // Organised 16 x 64 scan of a wavy surface with missing returns.
  sylva::PointCloud c;
  const int rows = 16, cols = 64;
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < cols; ++k) {
      const float x = 0.05f * k, y = 0.07f * r;
      c.push(x + 50.0f, y - 20.0f, 0.1f * std::sin(3.0f * x) + 0.05f * std::cos(5.0f * y));
    }
  c.valid.assign(c.size(), 1);
  for (std::size_t i = 0; i < c.size(); i += 13) {
    c.valid[i] = 0;
    c.x[i] = c.y[i] = c.z[i] = std::numeric_limits<float>::quiet_NaN();
  }
  c.grid = {rows, cols};
  for (const sf::GridWindow w : {sf::GridWindow{1, 2, 0.0f, true}, sf::GridWindow{2, 3, 0.0f, false},
                                 sf::GridWindow{1, 2, 0.12f, false}}) {
    const auto ours = sf::computeEigenFeatures(c, w, {false});
    const auto ref = sf::computeGridFeaturesReference(c, w, {false});
    expectAgreement(ours, ref, "grid window");
  }
}
