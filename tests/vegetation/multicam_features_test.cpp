// MultiCam region features (vegetation/multicam_features.hpp) on a hand-built view with analytic
// answers: IPVI of a known NIR reflectance and red, S_smooth 0 and P_noise 0 on a flat ground,
// P_noise counting invalid PMD pixels, and the Table 5.1 feature sets.
#include <gtest/gtest.h>

#include <cmath>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/multicam_classifier.hpp"

namespace sylva::vegetation {
namespace {

constexpr double kWhite = 50000.0;
const calibration::MultiCamMount kMount{1.2, 29.0};

// Left half: "vegetation" colour (red 40) with NIR reflectance 0.6; right half: grey (red 120)
// with reflectance 0.2. The PMD sees the ideal flat ground (distances of idealFlatGroundRange).
MultiCamView halfView() {
  MultiCamView v;
  v.id = "synthetic";
  v.intrinsics.fx = v.intrinsics.fy = 320.0 / std::tan(25.0 * M_PI / 180.0) / 10.0;
  v.intrinsics.cx = 32;
  v.intrinsics.cy = 24;
  v.intrinsics.pmdSize = {64, 48};
  v.intrinsics.colourSize = {640, 480};
  v.mount = kMount;
  const cv::Size size(640, 480);
  v.colour = MultispectralImage(size, 255.0);
  cv::Mat r(size, CV_8U, cv::Scalar(120)), g(size, CV_8U, cv::Scalar(120)), b(size, CV_8U, cv::Scalar(120));
  r.colRange(0, 320).setTo(40);
  g.colRange(0, 320).setTo(140);
  b.colRange(0, 320).setTo(30);
  v.colour.setBand(Band::Red, r);
  v.colour.setBand(Band::Green, g);
  v.colour.setBand(Band::Blue, b);
  v.reference = {calibration::idealFlatGroundRange(v.intrinsics, kMount), kMount, "reference.tiff"};
  v.distance = v.reference.range.clone();
  v.amplitude.create(v.intrinsics.pmdSize, CV_32F);
  for (int j = 0; j < 48; ++j)
    for (int i = 0; i < 64; ++i) {
      const double d = v.distance.at<float>(j, i), rho = i < 32 ? 0.6 : 0.2;
      v.amplitude.at<float>(j, i) = static_cast<float>(rho * kWhite / (d * d));
    }
  for (cv::Mat& s : v.samples) s = cv::Mat(v.intrinsics.pmdSize, CV_32F, cv::Scalar(5000));
  v.pmdSource = "a1.tiff";
  v.vegetationTruth = cv::Mat::zeros(size, CV_8U);
  v.vegetationTruth.colRange(0, 320).setTo(255);
  return v;
}

TEST(MultiCamFeatures, IpviSmoothnessAndNoiseOfAFlatTwoToneView) {
  MultiCamView v = halfView();
  v.amplitude.at<float>(40, 50) = 1.0f;  // one weak (invalid) PMD pixel on the right half
  MultiCamFeatureParams p;
  p.whiteAmplitudeAt1m = kWhite;
  const MultiCamRegions r = multiCamRegions(v, p, true);
  ASSERT_GE(r.seg.count, 2);  // two flat colours (plus seam regions of the pyramid blur)
  const int left = r.seg.labels.at<int>(240, 100), right = r.seg.labels.at<int>(240, 500);
  ASSERT_NE(left, right);
  const auto L = static_cast<std::size_t>(left), R = static_cast<std::size_t>(right);
  EXPECT_NEAR(r.ndvi[L], 0.6 / (0.6 + 40.0 / 255.0), 1e-4);  // IPVI = rho / (rho + red), eq. 5.5
  EXPECT_NEAR(r.ndvi[R], 0.2 / (0.2 + 120.0 / 255.0), 1e-4);
  EXPECT_NEAR(r.brightness[L], (40 + 140 + 30) / 3.0 / 255.0, 1e-5);
  EXPECT_LT(r.sSmooth[L], 1e-4);  // flat ground: zero plane residual
  EXPECT_LT(r.sSmooth[R], 1e-4);
  EXPECT_NEAR(r.pNoise[L], 0.0, 1e-9);
  const int rightPmd = cv::countNonZero(r.pmdRegion == right);  // ~32 x 48 (a seam region may take a column)
  EXPECT_GE(rightPmd, 30 * 48);
  EXPECT_NEAR(r.pNoise[R], 1.0 / rightPmd, 1e-9);  // the one invalid pixel of the region
  EXPECT_EQ(r.validity.weakCount, 1);
  EXPECT_TRUE(std::isfinite(r.uTexf[L]));
  EXPECT_EQ(majorityLabels(r.seg, v.vegetationTruth)[L], 1);
  EXPECT_EQ(majorityLabels(r.seg, v.vegetationTruth)[R], 0);
}

TEST(MultiCamFeatures, RoughSurfaceHasLargerSmoothnessAndDefects) {
  MultiCamView v = halfView();
  // Every 5th PMD pixel of the left half 10 % nearer (a rough, leafy surface); one far outlier.
  for (int j = 0; j < 48; ++j)
    for (int i = 0; i < 32; ++i)
      if ((i + j) % 5 == 0) v.distance.at<float>(j, i) *= 0.9f;
  v.distance.at<float>(20, 10) *= 0.5f;
  const MultiCamRegions r = multiCamRegions(v, MultiCamFeatureParams{}, false);
  const auto L = static_cast<std::size_t>(r.seg.labels.at<int>(240, 100));
  const auto R = static_cast<std::size_t>(r.seg.labels.at<int>(240, 500));
  EXPECT_GT(r.sSmooth[L], 0.01);
  EXPECT_LT(r.sSmooth[R], 1e-4);
  EXPECT_GT(r.pNoise[L], 0.0);  // the outlier is a 3x-mean defect
  EXPECT_TRUE(std::isnan(r.uTexf[L]));  // not computed without texture
}

TEST(MultiCamFeatures, TableFiveOnePresetsAndFeatureLists) {
  EXPECT_EQ(MultiCamFeatureSet::preset("spatial").columnNames(),
            (std::vector<std::string>{"ndvi", "brightness", "s_smooth", "p_noise"}));
  EXPECT_EQ(MultiCamFeatureSet::preset("spatial-utexf-hi").columnNames().size(), 8u);
  EXPECT_EQ(MultiCamFeatureSet::preset("spatial-utexf-hq").toString(), "ndvi,brightness,ssmooth,pnoise,utexf,hq");
  EXPECT_EQ(MultiCamFeatureSet::parse("ndvi,hi").columnNames(),
            (std::vector<std::string>{"ndvi", "hi_green", "hi_yellow", "hi_orange"}));
  EXPECT_FALSE(MultiCamFeatureSet::parse("ndvi,brightness,utexf,hi").needsDepth());
  EXPECT_THROW(MultiCamFeatureSet::parse("ndvi,colour"), Error);
  EXPECT_THROW(MultiCamFeatureSet::preset("best"), Error);
  EXPECT_EQ(parseMultiCamMethod("pixel-svm"), MultiCamMethod::PixelSvm);
  EXPECT_THROW(parseMultiCamMethod("forest"), Error);
}

TEST(MultiCamFeatures, FlatGroundWithoutReferenceNamesTheMissingFile) {
  MultiCamView v = halfView();
  v.reference = {{}, kMount, "run/multicam_ground_reference.tiff"};
  try {
    multiCamRegions(v, MultiCamFeatureParams{}, false);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "run/multicam_ground_reference.tiff");
  }
  MultiCamFeatureParams p;
  p.geometry = MultiCamGeometry::Intrinsics;  // the alternative needs no reference
  EXPECT_NO_THROW(multiCamRegions(v, p, false));
}

}  // namespace
}  // namespace sylva::vegetation
