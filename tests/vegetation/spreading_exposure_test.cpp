// Exposure invariance of the spreading detector (issue 11 part 1): the statistic is homogeneous,
// the normalised frame does not depend on a global gain, a real CWFID frame gives nearly the same
// superpixels and mask at gain 0.25 with read noise and 8-bit quantisation (and would not without
// the normalisation), and clipped pixels follow the documented rule.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>

#include "relit_frames.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/vegetation/spreading_detector.hpp"
#include "sylva/vegetation/spreading_exposure.hpp"
#include "shipped_params.hpp"
#include "test_data.hpp"

namespace sylva::vegetation {
namespace {

MultispectralImage scaled(const MultispectralImage& img, double a) {
  MultispectralImage out(img.size(), img.sourceMax());
  for (Band b : img.bands()) out.setBand(b, img.band(b) * a);
  return out;
}

MultispectralImage randomFrame(std::uint64_t seed) {
  cv::RNG rng(seed);
  MultispectralImage img(cv::Size(64, 48), 255.0);
  for (Band b : {Band::Red, Band::Nir}) {
    cv::Mat m(img.size(), CV_32F);
    rng.fill(m, cv::RNG::UNIFORM, 10.0, 200.0);
    img.setBand(b, m);
  }
  return img;
}

TEST(SpreadingExposure, StatisticIsHomogeneousOfDegreeOne) {
  const MultispectralImage img = randomFrame(3);
  const double s = exposureStatistic(img);
  ASSERT_GT(s, 0.0);
  for (double a : {0.25, 0.5, 1.7}) EXPECT_NEAR(exposureStatistic(scaled(img, a)), a * s, 1e-6 * s) << a;
  EXPECT_EQ(exposureStatistic(scaled(img, 0.0)), 0.0);
}

TEST(SpreadingExposure, NormalisedFrameDoesNotDependOnTheGain) {
  const MultispectralImage img = randomFrame(4);
  const SpreadingParams p;
  const ExposureNormalised ref = normaliseExposure(img, p, false);
  EXPECT_NEAR(exposureStatistic(ref.image), p.exposureReference, 1e-6);
  for (double a : {0.25, 0.6}) {
    const ExposureNormalised n = normaliseExposure(scaled(img, a), p, false);
    EXPECT_NEAR(n.gain * a, ref.gain, 1e-6 * ref.gain);
    for (Band b : {Band::Red, Band::Nir})
      EXPECT_LE(cv::norm(n.image.band(b), ref.image.band(b), cv::NORM_INF), 1e-3) << a;
  }
  SpreadingParams off;
  off.exposureNormalise = false;
  EXPECT_EQ(normaliseExposure(scaled(img, 0.25), off, false).gain, 1.0);
}

TEST(SpreadingExposure, ClippedRedIsUndecidedAndNeverASeed) {
  // Left half vegetation-like (NIR 200, red 40), right half the same but red clipped at 255 on a
  // block; NIR alone clipped on another block keeps its index (a lower bound of NDVI).
  MultispectralImage img(cv::Size(80, 60), 255.0);
  cv::Mat red(img.size(), CV_32F, cv::Scalar(40.0)), nir(img.size(), CV_32F, cv::Scalar(200.0));
  red(cv::Rect(40, 0, 40, 60)).setTo(80.0);
  nir(cv::Rect(40, 0, 40, 60)).setTo(90.0);  // soil-like right half: NDVI 0.06
  red(cv::Rect(50, 10, 20, 20)).setTo(255.0);
  nir(cv::Rect(10, 10, 20, 20)).setTo(255.0);
  img.setBand(Band::Red, red);
  img.setBand(Band::Nir, nir);
  SpreadingParams p;
  p.useMndvi = false;
  const SpreadingDetector det(p);
  const SpreadingInputs in = det.prepare(img);
  ASSERT_FALSE(in.undecided.empty());
  EXPECT_EQ(cv::countNonZero(in.undecided), 400);
  EXPECT_TRUE(std::isnan(in.seedIndex.at<float>(20, 60)));
  EXPECT_FALSE(std::isnan(in.seedIndex.at<float>(20, 20)));  // NIR clipped only
  const SpreadingResult r = det.spread(in);
  EXPECT_EQ(r.undecidedPixels, 400);
  EXPECT_EQ(r.seedMask.at<unsigned char>(20, 60), 0);
  EXPECT_EQ(r.seedMask.at<unsigned char>(20, 20), 255);
  // Never vegetation when told not to follow the vision-based spreading.
  p.clippedFollowVision = false;
  const SpreadingResult r2 = SpreadingDetector(p).detect(img);
  EXPECT_EQ(cv::countNonZero(r2.mask(cv::Rect(50, 10, 20, 20))), 0);
}

// An over-exposed 8-bit red + NIR frame whose camera saturates NIR at code 240 (not at full
// scale): soil (red ~230, NIR ~235, partly clipped), a plant block with NIR clipped and red ~100
// (NDVI lower bound (240 − 100)/(240 + 100) = 0.41 >= tau_up 0.4) and a block clipped in both bands.
// Gaussian noise of 3 DN, rounded: an unclipped band holds few pixels at its maximum code.
MultispectralImage saturatedFrame() {
  cv::RNG rng(11);
  MultispectralImage img(cv::Size(120, 90), 255.0);
  cv::Mat red(img.size(), CV_32F), nir(img.size(), CV_32F);
  rng.fill(red, cv::RNG::NORMAL, 230.0, 3.0);
  rng.fill(nir, cv::RNG::NORMAL, 235.0, 3.0);
  cv::Mat plantRed = red(cv::Rect(10, 10, 40, 40));
  rng.fill(plantRed, cv::RNG::NORMAL, 100.0, 3.0);
  nir(cv::Rect(10, 10, 40, 40)).setTo(300.0);  // true NIR far above the saturation
  red(cv::Rect(70, 10, 30, 30)).setTo(300.0);
  nir(cv::Rect(70, 10, 30, 30)).setTo(300.0);
  for (cv::Mat* m : {&red, &nir})
    for (int y = 0; y < m->rows; ++y)
      for (int x = 0; x < m->cols; ++x) m->at<float>(y, x) = std::round(m->at<float>(y, x));
  cv::min(nir, 240.0, nir);
  cv::min(red, 255.0, red);
  img.setBand(Band::Red, red);
  img.setBand(Band::Nir, nir);
  return img;
}

TEST(SpreadingClipping, SaturationLevelIsReadFromTheFrame) {
  const MultispectralImage img = saturatedFrame();
  const SpreadingParams p;
  EXPECT_EQ(bandClipLevel(img.band(Band::Nir), img.validMask(), 255.0, p), 240.0);
  EXPECT_EQ(bandClipLevel(img.band(Band::Red), img.validMask(), 255.0, p), 255.0);
  // A flat plane in the lower half of the range is content, not saturation; clipMass 1 = off.
  const cv::Mat flat(img.size(), CV_32F, cv::Scalar(100.0));
  EXPECT_EQ(bandClipLevel(flat, cv::Mat(), 255.0, p), 255.0);
  SpreadingParams off;
  off.clipMass = 1.0;
  EXPECT_EQ(bandClipLevel(img.band(Band::Nir), img.validMask(), 255.0, off), 255.0);
  // A few pixels at the maximum of an unclipped band are not a pile-up.
  cv::Mat unclipped;
  img.band(Band::Red)(cv::Rect(0, 50, 120, 40)).copyTo(unclipped);
  EXPECT_EQ(bandClipLevel(unclipped, cv::Mat(), 255.0, p), 255.0);
}

TEST(SpreadingClipping, ClippedNirSeedsOnItsNdviLowerBoundAndPassesTheMndviGate) {
  const MultispectralImage img = saturatedFrame();
  SpreadingParams p = test::cwfidSpreadingParams();
  const SpreadingDetector det(p);
  const SpreadingInputs in = det.prepare(img);
  ASSERT_FALSE(in.lowerBound.empty());
  // The plant block: NIR clipped at the detected 240, red not -> lower bound, gate passes.
  EXPECT_EQ(in.lowerBound.at<unsigned char>(30, 30), 255);
  EXPECT_EQ(in.seedIndex2.at<float>(30, 30), 1.0f);
  const float bound = in.seedIndex.at<float>(30, 30);
  const float r = img.band(Band::Red).at<float>(30, 30);
  EXPECT_NEAR(bound, (240.0f - r) / (240.0f + r), 1e-5);
  // Both bands clipped: no ratio information, undecided (NaN, never a seed).
  ASSERT_FALSE(in.undecided.empty());
  EXPECT_EQ(cv::countNonZero(in.undecided(cv::Rect(70, 10, 30, 30))), 900);
  EXPECT_TRUE(std::isnan(in.seedIndex.at<float>(25, 85)));
  const SpreadingResult res = det.spread(in);
  const double plantSeeds = cv::countNonZero(res.seedMask(cv::Rect(10, 10, 40, 40))) / 1600.0;
  EXPECT_GE(plantSeeds, 0.75);  // red ~100 +- 3: bound 0.41 +- 0.01 against tau_up 0.4
  EXPECT_EQ(cv::countNonZero(res.seedMask(cv::Rect(70, 10, 30, 30))), 0);
  EXPECT_EQ(cv::countNonZero(res.mask(cv::Rect(70, 10, 30, 30))), 0);
  // Soil, clipped in NIR or not, has a lower bound near 0.01: never a seed.
  EXPECT_EQ(cv::countNonZero(res.seedMask(cv::Rect(0, 60, 120, 30))), 0);
  // Without the rule (saturation not read from the data) the normalised clipped NIR (~76 DN)
  // fails the MNDVI gate and the plant has no seed: the rule is what seeds it.
  p.clipMass = 1.0;
  const SpreadingResult blind = SpreadingDetector(p).detect(img);
  EXPECT_LE(cv::countNonZero(blind.seedMask(cv::Rect(10, 10, 40, 40))) / 1600.0, 0.05);
}

// A real CWFID frame (red + NIR, 8-bit) and the same frame darkened.
struct CwfidPair {
  MultispectralImage normal;
  cv::Mat truth;
};
CwfidPair cwfidFrame(std::size_t index) {
  const io::Dataset ds = io::openDataset("cwfid:" + test::dataPath("cwfid").string());
  const io::DatasetItem& item = ds.items.at(index);
  CwfidPair f;
  f.normal = io::loadItemImage(item);
  f.truth = io::loadItemTruth(item, f.normal.size());
  return f;
}

double maskIou(const cv::Mat& a, const cv::Mat& b) { return eval::comparePixels(a, b).iou(); }

TEST(SpreadingExposure, CwfidFrameAtGainWithoutNoiseGivesTheSameResult) {
  SYLVA_REQUIRE_DATA("cwfid");
  const CwfidPair f = cwfidFrame(5);
  const SpreadingDetector det(test::cwfidSpreadingParams());
  const SpreadingResult a = det.detect(f.normal);
  const SpreadingResult b = det.detect(scaled(f.normal, 0.4));
  EXPECT_EQ(a.lighting, b.lighting);
  EXPECT_NEAR(b.superpixels.count, a.superpixels.count, 0.01 * a.superpixels.count);
  EXPECT_GE(maskIou(a.mask, b.mask), 0.99);
}

TEST(SpreadingExposure, CwfidFrameAtQuarterGainWithNoiseAndQuantisation) {
  SYLVA_REQUIRE_DATA("cwfid");
  for (std::size_t index : {1u, 22u}) {
    const CwfidPair f = cwfidFrame(index);
    const MultispectralImage dark = test::underExposed(f.normal, 0.25, 1.0, 11 + index);
    const SpreadingParams p = test::cwfidSpreadingParams();
    const SpreadingDetector det(p);
    const SpreadingResult a = det.detect(f.normal);
    const SpreadingResult b = det.detect(dark);
    EXPECT_EQ(a.lighting, b.lighting) << index;
    EXPECT_NEAR(b.superpixels.count, a.superpixels.count, 0.25 * a.superpixels.count) << index;
    // Read noise of 1 DN at gain 0.25 is 4 DN of the normal frame: the masks differ at plant
    // borders and noisy soil specks, not in substance.
    EXPECT_GE(maskIou(a.mask, b.mask), 0.85) << index;
    EXPECT_GE(maskIou(b.mask, f.truth), maskIou(a.mask, f.truth) - 0.08) << index;
    // The same test without the normalisation fails: the dark frame's absolute intensity
    // differences merge it into far fewer superpixels and the mask collapses (issue 11).
    SpreadingParams off = p;
    off.exposureNormalise = false;
    const SpreadingResult c = SpreadingDetector(off).detect(dark);
    EXPECT_LT(c.superpixels.count, a.superpixels.count / 2) << index;
    EXPECT_LT(maskIou(a.mask, c.mask), 0.9) << index;
  }
}

}  // namespace
}  // namespace sylva::vegetation
