// SpreadingDetector: each step of §6.4 on small hand-made inputs (seeds, one vision-based
// spreading step with the parent rule, the intersection, the stop rule), Property 4, thread
// independence and parameter errors.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"
#include "sylva/vegetation/detail/spreading_graph.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::vegetation {
namespace {

using detail::buildSpreadingGraph;
using detail::SpreadingGraph;
using detail::spreadingChroma;
using detail::visionSpread;

// A line graph 0 - 1 - 2 - ... with 1-D colours and zero texture.
SpreadingGraph lineGraph(const std::vector<float>& colours, const std::vector<float>& texture = {}) {
  SpreadingGraph g;
  g.nodes = static_cast<int>(colours.size());
  g.dims = 1;
  g.colour = colours;
  g.texture = texture.empty() ? std::vector<float>(colours.size(), 0.0f) : texture;
  g.offset.push_back(0);
  for (int n = 0; n < g.nodes; ++n) {
    if (n > 0) g.adj.push_back(n - 1);
    if (n + 1 < g.nodes) g.adj.push_back(n + 1);
    g.offset.push_back(static_cast<int>(g.adj.size()));
  }
  return g;
}

SpreadingParams colourOnly() {
  SpreadingParams p;
  p.w1 = 0.0;
  p.w2 = 1.0;
  return p;
}

TEST(SpreadingSteps, ParentRuleChainCreepsByCOverZeta) {
  // Root 0 alone: ζ = 1, D_root = 1/ζ = 1. Values are binary fractions, so every comparison is exact.
  //   D_01 = 0.5   <= 1                   join, D_1 = 0.5 + c/1 = 0.75, ζ = 2
  //   D_12 = 0.75  <= 0.75 (equality)     join, D_2 = 0.75 + c/2 = 0.875, ζ = 3
  //   D_23 = 0.875 <= 0.875               join, D_3 = 0.875 + c/3 = 0.9583, ζ = 4
  //   D_34 = 1.0   >  0.9583              stop
  const SpreadingGraph g = lineGraph({0.0f, 0.5f, 1.25f, 2.125f, 3.125f, 3.125f});
  const SpreadingParams p = colourOnly();
  const auto in = visionSpread(g, {1, 0, 0, 0, 0, 0}, p, 0.25);
  EXPECT_EQ(in, (std::vector<unsigned char>{1, 1, 1, 1, 0, 0}));
  // A slightly larger step at 2 -> 3 breaks the chain there.
  const SpreadingGraph g2 = lineGraph({0.0f, 0.5f, 1.25f, 2.25f, 2.25f});
  EXPECT_EQ(visionSpread(g2, {1, 0, 0, 0, 0}, p, 0.25), (std::vector<unsigned char>{1, 1, 1, 0, 0}));
  // c = 0: D may never grow, so D_12 = 0.75 > D_1 = 0.5 stops after one join.
  EXPECT_EQ(visionSpread(g, {1, 0, 0, 0, 0, 0}, p, 0.0), (std::vector<unsigned char>{1, 1, 0, 0, 0, 0}));
}

TEST(SpreadingSteps, RootDissimilarityIsOneOverTreeSize) {
  // Two roots (ζ = 2): D_root = 0.5. Node 2 at distance 0.5 from root 1 joins; node 3 hangs off
  // root 4 at distance 0.625 > 1/ζ and stays out (with c = 0 the joined node cannot reach it).
  const SpreadingGraph g = lineGraph({0.0f, 0.0f, 0.5f, 2.0f, 2.625f});
  const SpreadingParams p = colourOnly();
  const auto in = visionSpread(g, {0, 1, 0, 0, 1}, p, 0.0);
  EXPECT_EQ(in, (std::vector<unsigned char>{1, 1, 1, 0, 1}));
  // Node 0 is identical to root 1 (D = 0) and joins too; nothing else. With an empty tree nothing
  // spreads at all.
  EXPECT_EQ(visionSpread(g, {0, 0, 0, 0, 0}, p, 2.4), (std::vector<unsigned char>{0, 0, 0, 0, 0}));
}

TEST(SpreadingSteps, TextureTermAndItsSign) {
  // Texture only (w1 = 1), c = 0, roots 0 and 1 (ζ = 2, D_root = 1/2). Edges 0-3 and 1-2.
  // T_R: node 2 is fully unstructured (1), the others 0. |T_12| = 1 > 1/2: node 2 stays out.
  // Signed (eq. 6.16 as printed): T_12 = 0 - 1 = -1 <= 1/ζ: it joins.
  SpreadingGraph g;
  g.nodes = 4;
  g.dims = 1;
  g.colour = {0, 0, 0, 0};
  g.texture = {0.0f, 0.0f, 1.0f, 0.0f};  // nodes 0, 1 roots; 2 next to 1; 3 next to 0
  g.offset = {0, 1, 2, 3, 4};
  g.adj = {3, 2, 1, 0};
  SpreadingParams p;
  p.w1 = 1.0;
  p.w2 = 0.0;
  EXPECT_DOUBLE_EQ(g.dissimilarity(1, 2, p), 1.0);
  EXPECT_EQ(visionSpread(g, {1, 1, 0, 0}, p, 0.0), (std::vector<unsigned char>{1, 1, 0, 1}));
  p.textureSign = TextureSign::Signed;
  EXPECT_DOUBLE_EQ(g.dissimilarity(1, 2, p), -1.0);  // j more unstructured: negative, joins
  EXPECT_EQ(visionSpread(g, {1, 1, 0, 0}, p, 0.0), (std::vector<unsigned char>{1, 1, 1, 1}));
}

TEST(SpreadingSteps, ColourAndTextureCombineConvexly) {
  SpreadingGraph g = lineGraph({0.0f, 0.3f}, {0.1f, 0.5f});
  SpreadingParams p;
  p.w1 = 0.25;
  p.w2 = 0.75;
  p.colourScale = 2.0;
  EXPECT_NEAR(g.dissimilarity(0, 1, p), 0.25 * 0.4 + 0.75 * 2.0 * 0.3, 1e-6);
  EXPECT_NEAR(g.dissimilarity(1, 0, p), g.dissimilarity(0, 1, p), 1e-12);
}

// Hand-made inputs for spread(): a 4x8 image of four 4x2 superpixels (ids 0..3 left to right).
SpreadingInputs blocks(const std::vector<float>& colour, const cv::Mat& index) {
  SpreadingInputs in;
  in.superpixels.labels.create(4, 8, CV_32S);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) in.superpixels.labels.at<int>(y, x) = x / 2;
  in.superpixels.count = 4;
  in.superpixels.size = {8, 8, 8, 8};
  cv::Mat c(4, 8, CV_32F);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) c.at<float>(y, x) = colour[static_cast<std::size_t>(x / 2)];
  in.chroma = {c};
  in.regionTexture = {0, 0, 0, 0};
  in.textureConfidence = cv::Mat::zeros(4, 8, CV_32F);
  in.seedIndex = index;
  in.tUp = 0.6;
  in.tLow = 0.2;  // step 5: τ = 0.4 in the first round, 0.3 in the second, ...
  return in;
}

TEST(SpreadingSteps, SeedsAreTheTwoIndexTest) {
  // 1x4 red+NIR image: NDVI / MNDVI of (nir, red) = (250, 20): 0.85 / 0.977 (seed);
  // (131, 51): 0.44 / 0.941 (NDVI passes, MNDVI fails); (72, 67): 0.04; (200, 100): 0.33.
  cv::Mat nir = (cv::Mat_<unsigned char>(1, 4) << 250, 131, 72, 200);
  cv::Mat red = (cv::Mat_<unsigned char>(1, 4) << 20, 51, 67, 100);
  MultispectralImage img(nir.size(), 255);
  img.setBand(Band::Nir, nir);
  img.setBand(Band::Red, red);
  SpreadingParams p;
  p.segmentation.minSize = 1;
  p.maxIterations = 1;
  const SpreadingResult r = SpreadingDetector(p).detect(img);
  EXPECT_FALSE(r.rgbOnly);
  EXPECT_EQ(r.seedMask.at<unsigned char>(0, 0), 255);
  EXPECT_EQ(r.seedMask.at<unsigned char>(0, 1), 0);
  EXPECT_EQ(r.seedMask.at<unsigned char>(0, 2), 0);
  EXPECT_EQ(r.seedMask.at<unsigned char>(0, 3), 0);
  p.useMndvi = false;  // NDVI alone: 0.44 >= 0.429 now seeds too
  const SpreadingResult r2 = SpreadingDetector(p).detect(img);
  EXPECT_EQ(cv::countNonZero(r2.seedMask), 2);
  EXPECT_EQ(r2.seedMask.at<unsigned char>(0, 1), 255);
  // The result always contains the seeds.
  cv::Mat notIn;
  cv::bitwise_and(r2.seedMask, ~r2.mask, notIn);
  EXPECT_EQ(cv::countNonZero(notIn), 0);
}

TEST(SpreadingSteps, IntersectionAddsOnlyPixelsInBothSets) {
  // Superpixel 0 holds the seeds (index 0.9 everywhere). Superpixel 1 is
  // visually identical (joins VbS); superpixel 2 is far in colour (not VbS); 3 likewise.
  // Index: sp 1 has 0.5 on its left column (passes τ = 0.4) and 0.1 on its right column (fails);
  // sp 2 has 0.5 everywhere (SRbS but not VbS). One round.
  cv::Mat index(4, 8, CV_32F, cv::Scalar(0.1));
  index.colRange(0, 2).setTo(0.9);
  index.col(2).setTo(0.5);
  index.colRange(4, 6).setTo(0.5);
  SpreadingInputs in = blocks({0.0f, 0.0f, 5.0f, 9.0f}, index);
  SpreadingParams p = colourOnly();
  p.maxIterations = 1;
  const SpreadingResult r = SpreadingDetector(p).spread(in);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_DOUBLE_EQ(r.tauFinal, 0.4);
  EXPECT_EQ(cv::countNonZero(r.seedMask), 8);
  EXPECT_EQ(cv::countNonZero(r.visionMask.colRange(0, 4)), 16);
  EXPECT_EQ(cv::countNonZero(r.visionMask.colRange(4, 8)), 0);
  EXPECT_EQ(cv::countNonZero(r.spectralMask), 8 + 4 + 8);
  cv::Mat expected = cv::Mat::zeros(4, 8, CV_8U);
  expected.colRange(0, 3).setTo(255);  // seeds + the VbS ∩ SRbS column of sp 1
  EXPECT_EQ(cv::countNonZero(r.mask != expected), 0);
  // Step 7 ratio: added 4 of the candidates outside sVeg: VbS (sp 1: 8) ∪ SRbS (4 + 8) = 16.
  ASSERT_EQ(r.addedRatio.size(), 1u);
  EXPECT_DOUBLE_EQ(r.addedRatio[0], 4.0 / 16.0);
}

TEST(SpreadingSteps, StopRuleUsesTheToleranceAndTheIterationCap) {
  // Sp 1's right column has index 0.32: it fails τ = 0.4 (round 1) and passes τ = 0.3 (round 2).
  cv::Mat index(4, 8, CV_32F, cv::Scalar(0.1));
  index.colRange(0, 2).setTo(0.9);
  index.col(2).setTo(0.5);
  index.col(3).setTo(0.32);
  const SpreadingInputs in = blocks({0.0f, 0.0f, 5.0f, 9.0f}, index);
  SpreadingParams p = colourOnly();
  p.tolerance = 0.0;
  const SpreadingResult r = SpreadingDetector(p).spread(in);
  // Round 1 adds column 2 (ratio 4/8), round 2 adds column 3 (4/4), round 3 adds nothing (0/0 -> 0
  // <= tolerance): stop after 3 rounds with all of sp 0 and sp 1.
  ASSERT_EQ(r.iterations, 3);
  EXPECT_DOUBLE_EQ(r.addedRatio[0], 0.5);
  EXPECT_DOUBLE_EQ(r.addedRatio[1], 1.0);
  EXPECT_DOUBLE_EQ(r.addedRatio[2], 0.0);
  EXPECT_EQ(cv::countNonZero(r.mask), 16);
  EXPECT_EQ(cv::countNonZero(r.mask.colRange(0, 4)), 16);
  // Tolerance 0.5: round 1's ratio 0.5 <= 0.5 stops at once; column 3 stays out.
  p.tolerance = 0.5;
  const SpreadingResult r2 = SpreadingDetector(p).spread(in);
  EXPECT_EQ(r2.iterations, 1);
  EXPECT_EQ(cv::countNonZero(r2.mask), 12);
  // The cap: maxIterations = 2 with tolerance 0 stops after round 2 with the same mask as r.
  p.tolerance = 0.0;
  p.maxIterations = 2;
  const SpreadingResult r3 = SpreadingDetector(p).spread(in);
  EXPECT_EQ(r3.iterations, 2);
  EXPECT_EQ(cv::countNonZero(r3.mask), 16);
}

TEST(SpreadingSteps, ThresholdsHalveTowardsTheLowerBounds) {
  cv::Mat index(4, 8, CV_32F, cv::Scalar(0.1));
  index.colRange(0, 2).setTo(0.9);
  const SpreadingInputs in = blocks({0.0f, 0.0f, 5.0f, 9.0f}, index);
  SpreadingParams p = colourOnly();
  p.tolerance = 0.0;
  p.maxIterations = 3;
  // Nothing can be added (ratio 0 <= tolerance), so one round runs: τ = (0.6 + 0.2)/2 after it.
  const SpreadingResult r = SpreadingDetector(p).spread(in);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_DOUBLE_EQ(r.tauFinal, 0.4);
}

// An RGB + NIR image: a disc of "leaves" (green, textured, bright NIR) on grey-brown soil.
MultispectralImage leafScene(int w, int h, float shift = 0.0f) {
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.04f);
  cv::Mat r(h, w, CV_32F), g(h, w, CV_32F), b(h, w, CV_32F), n(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool leaf = std::hypot(x - w / 2.0, y - h / 2.0) < h / 3.0;
      const float t = noise(rng) + (leaf ? 0.08f * std::sin(0.9f * x + 1.7f * y) * std::cos(0.5f * x * y * 0.01f) : 0.0f);
      r.at<float>(y, x) = (leaf ? 0.10f : 0.40f) + t;
      g.at<float>(y, x) = (leaf ? 0.35f : 0.33f) + t;
      b.at<float>(y, x) = (leaf ? 0.08f : 0.25f) + t;
      n.at<float>(y, x) = leaf ? 0.80f + 0.5f * t : 0.45f + 0.3f * t;
    }
  // 8-bit, as a camera delivers it (the segmentation's k is in 8-bit units).
  auto dn = [](const cv::Mat& m) {
    cv::Mat out;
    m.convertTo(out, CV_8U, 255.0);
    return out;
  };
  MultispectralImage img(cv::Size(w, h), 255.0);
  img.setBand(Band::Red, dn(r + shift));
  img.setBand(Band::Green, dn(g + shift));
  img.setBand(Band::Blue, dn(b + shift));
  img.setBand(Band::Nir, dn(n));
  return img;
}

// The leaf disc of leafScene(160, 120) (radius 40) is found: > 90 % of it, < 2 % of the soil.
void expectFindsTheDisc(const cv::Mat& mask) {
  cv::Mat disc = cv::Mat::zeros(mask.size(), CV_8U);
  cv::circle(disc, {80, 60}, 39, cv::Scalar(255), cv::FILLED);
  cv::Mat hit, fp;
  cv::bitwise_and(mask, disc, hit);
  cv::bitwise_and(mask, ~disc, fp);
  EXPECT_GT(cv::countNonZero(hit), 0.9 * cv::countNonZero(disc));
  EXPECT_LT(cv::countNonZero(fp), 0.02 * (mask.size().area() - cv::countNonZero(disc)));
}

TEST(SpreadingProperties, DissimilarityIsIntensityShiftInvariant) {
  // Property 4: on fixed regions, D_ij of every adjacent pair is unchanged when R, G, B shift by
  // the same δ (opponent O1, O2 by eq. 6.3; T_R because the DC-free Gabor bank ignores a constant).
  const MultispectralImage a = leafScene(96, 64);
  MultispectralImage b = a.clone();  // shifted exactly (no clipping: the planes are float)
  for (Band band : {Band::Red, Band::Green, Band::Blue}) b.setBand(band, a.band(band) + 30.0);
  SpreadingParams p;
  p.w1 = 0.4;
  p.w2 = 0.6;
  const Segmentation regions = features::blockSegmentation(a.size(), 8);
  const features::UnstructuredTextureEstimator est(p.texture);
  auto inputs = [&](const MultispectralImage& img) {
    SpreadingInputs in;
    in.superpixels = regions;
    in.chroma = spreadingChroma(img, p);
    in.regionTexture = est.compute(features::textureGray(img), regions).confidence;
    return in;
  };
  const SpreadingGraph ga = buildSpreadingGraph(inputs(a), p), gb = buildSpreadingGraph(inputs(b), p);
  ASSERT_EQ(ga.adj, gb.adj);
  ASSERT_EQ(ga.dims, 2);
  double maxDiff = 0.0, maxD = 0.0;
  for (int i = 0; i < ga.nodes; ++i)
    for (int e = ga.offset[static_cast<std::size_t>(i)]; e < ga.offset[static_cast<std::size_t>(i) + 1]; ++e) {
      const int j = ga.adj[static_cast<std::size_t>(e)];
      maxDiff = std::max(maxDiff, std::abs(ga.dissimilarity(i, j, p) - gb.dissimilarity(i, j, p)));
      maxD = std::max(maxD, ga.dissimilarity(i, j, p));
    }
  EXPECT_GT(maxD, 0.05) << "the scene must have dissimilar neighbours for the test to mean anything";
  EXPECT_LT(maxDiff, 1e-5);
  // The red+NIR colour term (no green, blue): (R − N)/√2 is invariant to a shift of both bands.
  MultispectralImage rn(a.size(), 255.0), rn2(a.size(), 255.0);
  rn.setBand(Band::Red, a.band(Band::Red));
  rn.setBand(Band::Nir, a.band(Band::Nir));
  rn2.setBand(Band::Red, a.band(Band::Red) + 20.0);
  rn2.setBand(Band::Nir, a.band(Band::Nir) + 20.0);
  const auto c1 = spreadingChroma(rn, p), c2 = spreadingChroma(rn2, p);
  ASSERT_EQ(c1.size(), 1u);
  EXPECT_LT(cv::norm(c1[0], c2[0], cv::NORM_INF), 1e-6);
  EXPECT_NEAR(c1[0].at<float>(0, 0), (a.band(Band::Red).at<float>(0, 0) - a.band(Band::Nir).at<float>(0, 0)) / 255.0f / std::sqrt(2.0f), 1e-6);
}

TEST(SpreadingDetector, FindsTheLeafDiscAndIsThreadIndependent) {
  const MultispectralImage img = leafScene(160, 120);
  SpreadingParams p;
  p.useMndvi = false;  // the synthetic NIR is not an actively lit MultiCam's (MNDVI ~0.95 on leaves)
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  const SpreadingResult r1 = SpreadingDetector(p).detect(img);
  cv::setNumThreads(2);
  const SpreadingResult r2 = SpreadingDetector(p).detect(img);
  cv::setNumThreads(saved);
  EXPECT_EQ(cv::countNonZero(r1.mask != r2.mask), 0);
  EXPECT_EQ(cv::countNonZero(r1.visionMask != r2.visionMask), 0);
  EXPECT_EQ(cv::countNonZero(r1.seedMask != r2.seedMask), 0);
  EXPECT_EQ(cv::norm(r1.textureConfidence, r2.textureConfidence, cv::NORM_INF), 0.0);
  EXPECT_EQ(r1.iterations, r2.iterations);
  expectFindsTheDisc(r1.mask);
  EXPECT_GE(r1.ms.totalMs(), r1.ms.ms("segmentation").value_or(0.0));
  EXPECT_EQ(r1.lighting, Lighting::Good);
  EXPECT_DOUBLE_EQ(r1.spreadScaleUsed, 2.4);
}

TEST(SpreadingDetector, RgbOnlyModeSeedsFromExg) {
  MultispectralImage full = leafScene(160, 120);
  MultispectralImage img(full.size(), 255.0);
  for (Band b : {Band::Red, Band::Green, Band::Blue}) img.setBand(b, full.band(b));
  const SpreadingResult r = SpreadingDetector(SpreadingParams{}).detect(img);
  EXPECT_TRUE(r.rgbOnly);
  expectFindsTheDisc(r.mask);
  // Neither red + nir nor red + green + blue: a clear error.
  MultispectralImage nirOnly(full.size(), 255.0);
  nirOnly.setBand(Band::Nir, full.band(Band::Nir));
  EXPECT_THROW((void)SpreadingDetector(SpreadingParams{}).detect(nirOnly), Error);
}

TEST(SpreadingDetector, LightingCheckPicksTheHarshScale) {
  MultispectralImage img = leafScene(64, 48);
  SpreadingParams p;
  EXPECT_EQ(checkLighting(img, p), Lighting::Good);
  cv::Mat r = img.band(Band::Red).clone();
  r.rowRange(0, 10).setTo(255.0);  // 10 of 48 rows saturated: > 5 %
  img.setBand(Band::Red, r);
  EXPECT_EQ(checkLighting(img, p), Lighting::Harsh);
  MultispectralImage dark = leafScene(64, 48, -0.3f);  // most visible means below 0.08
  EXPECT_EQ(checkLighting(dark, p), Lighting::Good);     // the dark test is off by default
  p.darkShare = 0.3;
  EXPECT_EQ(checkLighting(dark, p), Lighting::Harsh);
}

void expectFieldError(const SpreadingParams& p, const std::string& field) {
  try {
    p.validate();
    ADD_FAILURE() << "no error for " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), field);
  }
}

TEST(SpreadingParams, ValidateNamesTheField) {
  EXPECT_NO_THROW(SpreadingParams{}.validate());
  SpreadingParams p;
  p.tauLow = 0.5;  // above tauUp
  expectFieldError(p, "spreading.tauLow");
  p = {};
  p.w1 = 0.7;  // w1 + w2 = 1.2
  expectFieldError(p, "spreading.w2");
  p = {};
  p.connectivity = 6;
  expectFieldError(p, "spreading.connectivity");
  p = {};
  p.spreadScale = -1;
  expectFieldError(p, "spreading.spreadScale");
  p = {};
  p.tolerance = std::nan("");
  expectFieldError(p, "spreading.tolerance");
  p = {};
  p.maxIterations = 0;
  expectFieldError(p, "spreading.maxIterations");
  p = {};
  p.rgbIndex = spectral::IndexKind::Cive;
  expectFieldError(p, "spreading.rgbIndex");
  p = {};
  p.segmentation.k = -3;
  expectFieldError(p, "spreading.segmentation.k");
  EXPECT_THROW(SpreadingDetector{p}, Error);
}

TEST(SpreadingParams, OverridesAndJsonRoundTrip) {
  SpreadingParams p;
  p.applyOverride("spreading.spreadScale", "1.8");
  p.applyOverride("tauUp", "0.5");
  p.applyOverride("seedSource", "rgb");
  p.applyOverride("segmentation.k", "150");
  p.applyOverride("useMndvi", "false");
  EXPECT_DOUBLE_EQ(p.spreadScale, 1.8);
  EXPECT_DOUBLE_EQ(p.tauUp, 0.5);
  EXPECT_EQ(p.seedSource, SeedSource::RgbIndex);
  EXPECT_DOUBLE_EQ(p.segmentation.k, 150.0);
  EXPECT_FALSE(p.useMndvi);
  try {
    p.applyOverride("spreading.nope", "1");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "spreading.nope");
  }
  try {
    p.applyOverride("tauUp", "abc");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "spreading.tauUp");
  }
  EXPECT_THROW(p.applyOverride("spreadUnit", "hexagon"), Error);
  const nlohmann::json j = toJson(p);
  const SpreadingParams q = spreadingParamsFromJson(nlohmann::json{{"spreading", j}});
  EXPECT_EQ(toJson(q), j);
  EXPECT_THROW((void)spreadingParamsFromJson(nlohmann::json{{"tauUp", 0.1}, {"tauLow", 0.3}}), Error);
  EXPECT_FALSE(SpreadingParams::overrideKeys().empty());
}

}  // namespace
}  // namespace sylva::vegetation
