// PassabilityEstimator on a synthetic blow with known motion: a soft patch that swings by 3 px is
// passable, a stiff one that swings by 0.9 px is not — unless the jet is weak there (normalisation)
// or it is low (§7.5 height rule); a static vegetation patch resists fully; not-vegetation stays
// not-vegetation; error paths.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "sylva/core/error.hpp"
#include "sylva/passability/passability_estimator.hpp"

namespace sylva::passability {
namespace {

const cv::Size kSize(160, 120);
const cv::Rect kSoft(10, 10, 40, 55), kStiff(110, 10, 40, 55), kStill(60, 85, 40, 30);

// Random texture, smoothed, spanning [offset, offset + 110]: foliage dark, background bright, so
// the superpixels separate them as they would in a real frame.
cv::Mat texture(unsigned seed, double offset) {
  cv::Mat t(kSize.height + 40, kSize.width + 40, CV_32F);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.0);
  cv::normalize(t, t, offset, offset + 110, cv::NORM_MINMAX);
  return t;
}

// Frame k: static background; inside each moving patch the foliage texture shifted horizontally
// by amplitude * sin(2 pi (k - before) / 8) after the blow (0 before), plus sensor noise.
BlowSequence syntheticBlow(int before, int after, double softAmplitude, double stiffAmplitude) {
  const cv::Mat background = texture(1, 140), foliage = texture(2, 0);
  BlowSequence seq;
  seq.before = before;
  cv::RNG noise(3);
  for (int k = 0; k < before + after; ++k) {
    const double phase = k < before ? 0.0 : std::sin(2 * std::numbers::pi * (k - before + 1) / 8.0);
    cv::Mat frame = background(cv::Rect(20, 20, kSize.width, kSize.height)).clone();
    for (const auto& [rect, amplitude] : {std::pair{kSoft, softAmplitude}, std::pair{kStiff, stiffAmplitude},
                                          std::pair{kStill, 0.0}}) {
      const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 20 + amplitude * phase, 0, 1, 20);
      cv::Mat moved;
      cv::warpAffine(foliage, moved, shift, kSize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
      moved(rect).copyTo(frame(rect));
    }
    cv::Mat n(kSize, CV_32F);
    noise.fill(n, cv::RNG::NORMAL, 0, 1.5);
    frame += n;
    cv::Mat u8;
    frame.convertTo(u8, CV_8U);
    seq.frames.push_back(u8);
  }
  seq.vegetation = cv::Mat::zeros(kSize, CV_8UC1);
  for (const cv::Rect& r : {kSoft, kStiff, kStill}) seq.vegetation(r).setTo(255);
  return seq;
}

// Share of a rectangle's inner pixels (2 px margin: superpixels blur the edges) with class c.
double share(const cv::Mat& classes, const cv::Rect& r, PassClass c) {
  const cv::Rect inner(r.x + 4, r.y + 4, r.width - 8, r.height - 8);
  return static_cast<double>(cv::countNonZero(classes(inner) == static_cast<int>(c))) / inner.area();
}

PassabilityParams stillCamera() {
  PassabilityParams p;
  p.compensation.method = CompensationMethod::None;
  p.flowScale = 1.0;  // the patches are small: at half size Farnebäck's window smears them into the background
  return p;
}

TEST(PassabilityEstimator, SoftPatchIsPassableStiffAndStillPatchesAreNot) {
  const BlowSequence seq = syntheticBlow(8, 16, 3.0, 0.9);
  const PassabilityResult r = PassabilityEstimator(stillCamera()).estimate(seq);
  EXPECT_GT(share(r.classes, kSoft, PassClass::Passable), 0.9);
  EXPECT_GT(share(r.classes, kStiff, PassClass::NonPassable), 0.9);
  EXPECT_GT(share(r.classes, kStill, PassClass::NonPassable), 0.9);
  EXPECT_EQ(share(r.classes, cv::Rect(55, 10, 50, 60), PassClass::NotVegetation), 1.0);
  // The stiff patch moved: it is in the MPDV (the MAF saw it), it just resists.
  EXPECT_GT(cv::countNonZero(r.mpdv(kStiff)), kStiff.area() / 5);
  EXPECT_EQ(cv::countNonZero(r.mpdv(kStill)), 0);
  // Resistance is ordered soft < stiff < still (= 1).
  EXPECT_LT(r.superpixelResistance.at<float>(40, 30), r.superpixelResistance.at<float>(40, 130));
  EXPECT_FLOAT_EQ(r.resistance.at<float>(100, 80), 1.0f);
  EXPECT_TRUE(std::isnan(r.resistance.at<float>(40, 80)));
  for (const char* stage : kPassabilityStages) EXPECT_TRUE(r.timings.ran(stage)) << stage;
}

TEST(PassabilityEstimator, WeakJetMakesTheSameMotionPassableOnlyWithNormalisation) {
  BlowSequence seq = syntheticBlow(8, 16, 3.0, 0.9);
  seq.jet = cv::Mat(kSize, CV_32FC1, cv::Scalar(1.0f));
  seq.jet(kStiff).setTo(0.25f);  // a quarter of the air reaches the stiff patch
  const PassabilityResult normalised = PassabilityEstimator(stillCamera()).estimate(seq);
  EXPECT_GT(share(normalised.classes, kStiff, PassClass::Passable), 0.9);
  PassabilityParams off = stillCamera();
  off.jetNormalise = false;
  const PassabilityResult raw = PassabilityEstimator(off).estimate(seq);
  EXPECT_GT(share(raw.classes, kStiff, PassClass::NonPassable), 0.9);
  // Outside the jet nothing is scored.
  seq.jet(kSoft).setTo(0.0f);
  const PassabilityResult outside = PassabilityEstimator(stillCamera()).estimate(seq);
  EXPECT_EQ(cv::countNonZero(outside.scored(kSoft)), 0);
}

TEST(PassabilityEstimator, LowVegetationIsPassableByItsHeight) {
  BlowSequence seq = syntheticBlow(8, 16, 3.0, 0.9);
  seq.height = cv::Mat(kSize, CV_32FC1, cv::Scalar(1.5f));
  seq.height(kStill).setTo(0.1f);  // low grass that barely moves (§7.5)
  const PassabilityResult r = PassabilityEstimator(stillCamera()).estimate(seq);
  EXPECT_GT(share(r.classes, kStill, PassClass::Passable), 0.9);
  EXPECT_GT(share(r.classes, kStiff, PassClass::NonPassable), 0.9);
}

TEST(PassabilityEstimator, RejectsBadSequences) {
  const PassabilityEstimator est(stillCamera());
  BlowSequence seq = syntheticBlow(3, 3, 3.0, 0.8);
  BlowSequence tooFewBefore = seq;
  tooFewBefore.before = 1;
  EXPECT_THROW(est.estimate(tooFewBefore), Error);
  BlowSequence nothingAfter = seq;
  nothingAfter.before = 6;
  EXPECT_THROW(est.estimate(nothingAfter), Error);
  BlowSequence mixed = seq;
  mixed.frames[4] = cv::Mat(60, 80, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(est.estimate(mixed), Error);
  BlowSequence noMask = seq;
  noMask.vegetation.release();
  EXPECT_THROW(est.estimate(noMask), Error);
  BlowSequence badImu = seq;
  badImu.imu.resize(2);
  EXPECT_THROW(PassabilityEstimator(PassabilityParams{}).estimate(badImu), Error);
  PassabilityParams bad;
  bad.mobilityScale = 0;
  EXPECT_THROW(PassabilityEstimator{bad}, Error);
}

}  // namespace
}  // namespace sylva::passability
