// Learning the spreading thresholds on hand-made inputs whose best threshold is known
// analytically, the lighting check on constructed images, and the per-pixel score map.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/spreading_detector.hpp"
#include "sylva/vegetation/spreading_training.hpp"

namespace sylva::vegetation {
namespace {

// A 4x8 image of four 4x2 superpixels (ids 0..3 left to right), all of the same colour and
// texture, so the vision-based spreading joins every superpixel and only the spectral test
// (steps 1 and 5) decides. index / index2: one NDVI / MNDVI value per superpixel.
SpreadingInputs sameColourBlocks(const std::vector<float>& ndvi, const std::vector<float>& mndvi = {}) {
  SpreadingInputs in;
  in.superpixels.labels.create(4, 8, CV_32S);
  in.seedIndex.create(4, 8, CV_32F);
  if (!mndvi.empty()) in.seedIndex2.create(4, 8, CV_32F);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      in.superpixels.labels.at<int>(y, x) = x / 2;
      in.seedIndex.at<float>(y, x) = ndvi[static_cast<std::size_t>(x / 2)];
      if (!mndvi.empty()) in.seedIndex2.at<float>(y, x) = mndvi[static_cast<std::size_t>(x / 2)];
    }
  in.superpixels.count = 4;
  in.superpixels.size = {8, 8, 8, 8};
  in.chroma = {cv::Mat::zeros(4, 8, CV_32F)};
  in.regionTexture = {0, 0, 0, 0};
  in.textureConfidence = cv::Mat::zeros(4, 8, CV_32F);
  return in;
}

// Truth: the superpixels flagged 1.
cv::Mat blockTruth(const std::vector<int>& veg) {
  cv::Mat t(4, 8, CV_8U, cv::Scalar(0));
  for (int x = 0; x < 8; ++x)
    if (veg[static_cast<std::size_t>(x / 2)]) t.col(x).setTo(255);
  return t;
}

const ThresholdCandidate* find(const ThresholdLearningResult& r, double tu, double tl, bool mndvi = false,
                               double eu = 0, double el = 0) {
  for (const ThresholdCandidate& c : r.candidates)
    if (c.tauUp == tu && c.tauLow == tl && c.useMndvi == mndvi && (!mndvi || (c.etaUp == eu && c.etaLow == el)))
      return &c;
  return nullptr;
}

TEST(SpreadingThresholdLearning, FindsTheThresholdThatSeparatesTheClasses) {
  // Superpixel NDVI 0.9 and 0.36 (vegetation), 0.21 and 0.21 (background). Step 5's thresholds are
  // τ_k = τ_low + (τ_up − τ_low)/2^k, and rounds go on only while one adds pixels (tolerance 0):
  // the background joins iff some admitting chain of rounds reaches τ_k <= 0.21.
  //   τ_up 0.95: no seeds, nothing spreads -> IoU 0.
  //   τ_up 0.5: seeds = superpixel 0; τ_low 0.1: τ_1 = 0.3 adds the 0.36, τ_2 = 0.2 the background
  //     -> IoU 16/32; τ_low 0.25 or 0.4: τ_1 = 0.375 / 0.45 adds nothing -> stop, IoU 8/16.
  //   τ_up 0.3: seeds = both vegetation superpixels; τ_low 0.1: τ_1 = 0.2 adds the background
  //     -> 16/32; τ_low 0.25: τ_1 = 0.275 adds nothing -> IoU 1 (the unique best).
  const SpreadingInputs in = sameColourBlocks({0.9f, 0.36f, 0.21f, 0.21f});
  const cv::Mat truth = blockTruth({1, 1, 0, 0});
  SpreadingParams p;
  p.w1 = 0.0;
  p.w2 = 1.0;
  ThresholdLearningOptions o;
  o.tauUp = {0.3, 0.5, 0.95};
  o.tauLow = {0.1, 0.25, 0.4};
  o.tryMndvi = false;
  const ThresholdLearningResult r = learnSpreadingThresholds({in}, {truth}, p, o);
  // 3 x 3 pairs minus the one with τ_low >= τ_up (0.3/0.4).
  EXPECT_EQ(r.candidates.size(), 8u);
  ASSERT_NE(find(r, 0.95, 0.25), nullptr);
  EXPECT_DOUBLE_EQ(find(r, 0.95, 0.25)->meanIou, 0.0);
  EXPECT_DOUBLE_EQ(find(r, 0.5, 0.1)->meanIou, 0.5);
  EXPECT_DOUBLE_EQ(find(r, 0.5, 0.25)->meanIou, 0.5);
  EXPECT_DOUBLE_EQ(find(r, 0.5, 0.4)->meanIou, 0.5);
  EXPECT_DOUBLE_EQ(find(r, 0.3, 0.1)->meanIou, 0.5);
  EXPECT_DOUBLE_EQ(find(r, 0.3, 0.25)->meanIou, 1.0);
  EXPECT_DOUBLE_EQ(r.best.meanIou, 1.0);
  EXPECT_DOUBLE_EQ(r.best.tauUp, 0.3);
  EXPECT_DOUBLE_EQ(r.best.tauLow, 0.25);
  EXPECT_FALSE(r.best.useMndvi);
  // Pooled rates of τ_low 0.1: every pixel predicted vegetation -> TP rate 1, TN rate 0.
  EXPECT_DOUBLE_EQ(find(r, 0.5, 0.1)->tpRate, 1.0);
  EXPECT_DOUBLE_EQ(find(r, 0.5, 0.1)->tnRate, 0.0);
  // The balanced criterion picks the same pair here ((1 + 1)/2 = 1 is the maximum).
  o.criterion = ThresholdCriterion::BalancedRate;
  const ThresholdLearningResult b = learnSpreadingThresholds({in}, {truth}, p, o);
  EXPECT_DOUBLE_EQ(b.best.score, 1.0);
  EXPECT_DOUBLE_EQ(b.best.tauUp, 0.3);
  EXPECT_DOUBLE_EQ(b.best.tauLow, 0.25);
  EXPECT_DOUBLE_EQ(find(b, 0.5, 0.4)->score, 0.5 * (0.5 + 1.0));
}

TEST(SpreadingThresholdLearning, UsesMndviOnlyWhenItSeparatesWhatNdviCannot) {
  // The third superpixel has the vegetation's NDVI (0.36) but a low MNDVI (0.90 vs 0.97).
  // NDVI only (τ 0.3 / 0.25): seeds = the three superpixels with NDVI >= 0.3 -> IoU 16/24.
  // With MNDVI, η_up 0.98: seeds = superpixel 0; η_low 0.95: η_1 = 0.965 adds the 0.97 one,
  // η_2 = 0.9575 nothing -> IoU 1; η_low 0.85: η_1 = 0.915, η_2 = 0.8825 adds the 0.90 one too
  // (the fourth has NDVI 0.2 < τ_2) -> 16/24.
  const SpreadingInputs in = sameColourBlocks({0.9f, 0.36f, 0.36f, 0.2f}, {0.99f, 0.97f, 0.90f, 0.90f});
  const cv::Mat truth = blockTruth({1, 1, 0, 0});
  SpreadingParams p;
  p.w1 = 0.0;
  p.w2 = 1.0;
  ThresholdLearningOptions o;
  o.tauUp = {0.3};
  o.tauLow = {0.25};
  o.etaUp = {0.98};
  o.etaLow = {0.85, 0.95};
  const ThresholdLearningResult r = learnSpreadingThresholds({in}, {truth}, p, o);
  ASSERT_EQ(r.candidates.size(), 3u);
  EXPECT_FALSE(r.candidates[0].useMndvi);  // NDVI-only candidates come first
  EXPECT_NEAR(r.candidates[0].meanIou, 16.0 / 24.0, 1e-12);
  EXPECT_NEAR(find(r, 0.3, 0.25, true, 0.98, 0.85)->meanIou, 16.0 / 24.0, 1e-12);
  EXPECT_TRUE(r.best.useMndvi);
  EXPECT_DOUBLE_EQ(r.best.etaLow, 0.95);
  EXPECT_DOUBLE_EQ(r.best.meanIou, 1.0);
  // Without the MNDVI candidates NDVI-only wins, ties resolved to the first.
  o.tryMndvi = false;
  const ThresholdLearningResult n = learnSpreadingThresholds({in}, {truth}, p, o);
  EXPECT_FALSE(n.best.useMndvi);
  EXPECT_NEAR(n.best.meanIou, 16.0 / 24.0, 1e-12);
}

TEST(SpreadingThresholdLearning, RgbOnlyLearnsTheRgbIndexThresholds) {
  // The same analytic case as FindsTheThresholdThatSeparatesTheClasses, with the values as an RGB
  // index (ExG-like units, shifted by -0.5 so they differ from any NDVI grid): 0.4, -0.14
  // vegetation, -0.29 background. The unique best pair is the NDVI case's (0.3, 0.25) shifted:
  // (-0.2, -0.25) -> seeds = both vegetation superpixels, τ_1 = -0.225 adds nothing -> IoU 1.
  SpreadingInputs in = sameColourBlocks({0.4f, -0.14f, -0.29f, -0.29f});
  in.rgbOnly = true;
  const cv::Mat truth = blockTruth({1, 1, 0, 0});
  SpreadingParams p;
  p.w1 = 0.0;
  p.w2 = 1.0;
  ThresholdLearningOptions o;
  o.tauUp = {-0.2, 0.0, 0.45};
  o.tauLow = {-0.4, -0.25, -0.1};
  o.tryMndvi = false;
  const ThresholdLearningResult r = learnSpreadingThresholds({in}, {truth}, p, o);
  EXPECT_TRUE(r.rgbOnly);
  EXPECT_DOUBLE_EQ(r.best.tauUp, -0.2);
  EXPECT_DOUBLE_EQ(r.best.tauLow, -0.25);
  EXPECT_DOUBLE_EQ(r.best.meanIou, 1.0);
  ASSERT_NE(find(r, 0.45, -0.25), nullptr);
  EXPECT_DOUBLE_EQ(find(r, 0.45, -0.25)->meanIou, 0.0);  // no seeds
  // The learned pair, applied as fixed RGB thresholds, reproduces the mask the search scored.
  SpreadingParams learned = p;
  learned.rgbThreshold = RgbThreshold::Fixed;
  learned.rgbTauUp = r.best.tauUp;
  learned.rgbTauLow = r.best.tauLow;
  SpreadingInputs applied = in;
  applied.tUp = learned.rgbTauUp;
  applied.tLow = learned.rgbTauLow;
  const SpreadingResult res = SpreadingDetector(learned).spread(applied);
  EXPECT_EQ(cv::countNonZero(res.mask != truth), 0);
  // No NIR: MNDVI candidates are an error; a mix of RGB-only and red + NIR items too.
  ThresholdLearningOptions withMndvi = o;
  withMndvi.tryMndvi = true;
  EXPECT_THROW((void)learnSpreadingThresholds({in}, {truth}, p, withMndvi), Error);
  const SpreadingInputs nir = sameColourBlocks({0.9f, 0.36f, 0.21f, 0.21f});
  EXPECT_THROW((void)learnSpreadingThresholds({in, nir}, {truth, truth}, p, o), Error);
}

TEST(SpreadingThresholdLearning, Errors) {
  const SpreadingInputs in = sameColourBlocks({0.9f, 0.36f, 0.2f, 0.2f});
  const cv::Mat truth = blockTruth({1, 1, 0, 0});
  SpreadingParams p;
  ThresholdLearningOptions o;
  o.tryMndvi = false;
  EXPECT_THROW((void)learnSpreadingThresholds(std::vector<SpreadingInputs>{}, {}, p, o), Error);
  EXPECT_THROW((void)learnSpreadingThresholds({in}, {truth, truth}, p, o), Error);
  EXPECT_THROW((void)learnSpreadingThresholds({in}, {cv::Mat(3, 3, CV_8U, cv::Scalar(0))}, p, o), Error);
  ThresholdLearningOptions bad = o;
  bad.tauUp = {0.1};
  bad.tauLow = {0.2};  // no pair with τ_low < τ_up
  EXPECT_THROW((void)learnSpreadingThresholds({in}, {truth}, p, bad), Error);
  bad = o;
  bad.tauUp.clear();
  EXPECT_THROW((void)learnSpreadingThresholds({in}, {truth}, p, bad), Error);
  // MNDVI candidates on inputs prepared without MNDVI: an error, not a silent NDVI-only run.
  ThresholdLearningOptions m;
  EXPECT_THROW((void)learnSpreadingThresholds({in}, {truth}, p, m), Error);
  EXPECT_THROW((void)learnSpreadingThresholds(LabelledImages{}, p, o), Error);
}

TEST(SpreadingScore, IsTwoToTheMinusJoinRound) {
  // NDVI per column: 0.9 in superpixel 0 (seeds), 0.5 in column 2 (joins in round 1: τ_1 = 0.4 for
  // τ_up 0.6, τ_low 0.2), 0.32 in column 3 (round 2: τ_2 = 0.3), 0.1 elsewhere (never).
  SpreadingInputs in = sameColourBlocks({0.1f, 0.1f, 0.1f, 0.1f});
  in.seedIndex.colRange(0, 2).setTo(0.9);
  in.seedIndex.col(2).setTo(0.5);
  in.seedIndex.col(3).setTo(0.32);
  in.tUp = 0.6;
  in.tLow = 0.2;
  SpreadingParams p;
  p.w1 = 0.0;
  p.w2 = 1.0;
  const SpreadingResult r = SpreadingDetector(p).spread(in);
  ASSERT_EQ(r.score.type(), CV_32FC1);
  ASSERT_EQ(r.score.size(), r.mask.size());
  for (int y = 0; y < 4; ++y) {
    EXPECT_EQ(r.score.at<float>(y, 0), 1.0f);
    EXPECT_EQ(r.score.at<float>(y, 1), 1.0f);
    EXPECT_EQ(r.score.at<float>(y, 2), 0.5f);
    EXPECT_EQ(r.score.at<float>(y, 3), 0.25f);
    for (int x = 4; x < 8; ++x) EXPECT_EQ(r.score.at<float>(y, x), 0.0f);
  }
  // mask = {score > 0}; seeds = {score == 1}.
  EXPECT_EQ(cv::countNonZero((r.score > 0.0f) != r.mask), 0);
  EXPECT_EQ(cv::countNonZero((r.score == 1.0f) != r.seedMask), 0);
}

// A 40x40 RGB + NIR image, every visible band at `visible` (normalised), NIR at `nir`; `bright`
// pixels (row-major from the top left) have their green band at `brightValue`.
MultispectralImage flatScene(float visible, float nir, int bright = 0, float brightValue = 1.0f) {
  MultispectralImage img(cv::Size(40, 40), 255.0);
  cv::Mat v(40, 40, CV_8U, cv::Scalar(std::lround(visible * 255.0f)));
  cv::Mat g = v.clone();
  for (int k = 0; k < bright; ++k) g.at<unsigned char>(k / 40, k % 40) = static_cast<unsigned char>(std::lround(brightValue * 255.0f));
  img.setBand(Band::Red, v);
  img.setBand(Band::Green, g);
  img.setBand(Band::Blue, v.clone());
  img.setBand(Band::Nir, cv::Mat(40, 40, CV_8U, cv::Scalar(std::lround(nir * 255.0f))));
  return img;
}

TEST(SpreadingLighting, HighlightShareDecides) {
  const SpreadingParams p;  // defaults: a visible band >= 0.5 on more than 1.5 % of the pixels
  // A well-lit meadow: plants are dark in every visible band (6 % of full scale) and bright in NIR.
  EXPECT_EQ(checkLighting(flatScene(0.06f, 0.5f), p), Lighting::Good);
  // Saturated NIR alone is no highlight (an active NIR source saturates close plants).
  EXPECT_EQ(checkLighting(flatScene(0.2f, 1.0f), p), Lighting::Good);
  // 1600 pixels: 16 bright (1 %) stays Good, 32 (2 %) is Harsh; a level just below 0.5 never counts.
  EXPECT_EQ(checkLighting(flatScene(0.2f, 0.5f, 16), p), Lighting::Good);
  EXPECT_EQ(checkLighting(flatScene(0.2f, 0.5f, 32), p), Lighting::Harsh);
  EXPECT_EQ(checkLighting(flatScene(0.2f, 0.5f, 800, 0.49f), p), Lighting::Good);
  EXPECT_EQ(checkLighting(flatScene(0.2f, 0.5f, 32, 0.51f), p), Lighting::Harsh);
  // The dark test is off by default (darkShare = 1); with darkShare 0.3 a dark frame is Harsh.
  SpreadingParams dark = p;
  dark.darkShare = 0.3;
  EXPECT_EQ(checkLighting(flatScene(0.06f, 0.5f), dark), Lighting::Harsh);
  EXPECT_EQ(checkLighting(flatScene(0.2f, 0.5f), dark), Lighting::Good);
  // Harsh picks c = spreadScaleHarsh.
  SpreadingInputs in = sameColourBlocks({0.9f, 0.1f, 0.1f, 0.1f});
  in.tUp = 0.6;
  in.tLow = 0.2;
  in.lighting = Lighting::Harsh;
  EXPECT_DOUBLE_EQ(SpreadingDetector(p).spread(in).spreadScaleUsed, p.spreadScaleHarsh);
  in.lighting = Lighting::Good;
  EXPECT_DOUBLE_EQ(SpreadingDetector(p).spread(in).spreadScaleUsed, p.spreadScale);
}

}  // namespace
}  // namespace sylva::vegetation
