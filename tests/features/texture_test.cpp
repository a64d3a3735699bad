// Gabor bank (eq. 6.5) and unstructured texture (eqs. 6.7-6.16, §5.4, HWoGF).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"
#include "test_data.hpp"

namespace {

using namespace sylva::features;
constexpr double kPi = std::numbers::pi;

cv::Mat noise(cv::Size size, int seed, double blurSigma = 0.0) {
  cv::Mat m(size, CV_32F);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(m, cv::RNG::UNIFORM, 0.0, 1.0);
  if (blurSigma > 0) cv::GaussianBlur(m, m, cv::Size(0, 0), blurSigma);
  return m;
}

// I = 0.5 + 0.5 sin(2π f (x cos φ + y sin φ)): intensity varies along φ (the wave vector).
cv::Mat stripes(cv::Size size, double phi, double f) {
  cv::Mat m(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      m.at<float>(y, x) = static_cast<float>(
          0.5 + 0.5 * std::sin(2 * kPi * f * (x * std::cos(phi) + y * std::sin(phi))));
  return m;
}

// "Foliage": many small leaves (filled ellipses) of random orientation, size and brightness.
cv::Mat foliage(cv::Size size, int seed) {
  cv::Mat m(size, CV_32F, cv::Scalar(0.3));
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  const int leaves = size.area() / 12;
  for (int i = 0; i < leaves; ++i) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const cv::Size axes(rng.uniform(2, 6), rng.uniform(1, 3));
    cv::ellipse(m, c, axes, rng.uniform(0.0, 180.0), 0, 360, cv::Scalar(rng.uniform(0.1, 0.9)),
                cv::FILLED, cv::LINE_AA);
  }
  return m;
}

sylva::Segmentation singleRegion(const cv::Mat& mask) {  // mask != 0 -> region 0, else -1
  sylva::Segmentation s;
  s.labels = cv::Mat(mask.size(), CV_32SC1, cv::Scalar(-1));
  s.labels.setTo(0, mask);
  s.count = 1;
  s.size = {cv::countNonZero(mask)};
  s.bbox = {cv::boundingRect(mask)};
  s.mean = {cv::Vec4f()};
  return s;
}

cv::Mat disc(cv::Size size, int radius) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  cv::circle(m, cv::Point(size.width / 2, size.height / 2), radius, cv::Scalar(255), cv::FILLED);
  return m;
}

double maxAbs(const cv::Mat& m) {
  double lo, hi;
  cv::minMaxLoc(m, &lo, &hi);
  return std::max(std::abs(lo), std::abs(hi));
}

TEST(GaborParams, DefaultsAreTheDissertationsAndBelowNyquist) {
  const GaborBankParams p;
  EXPECT_EQ(p.kernelSize, 11);
  EXPECT_DOUBLE_EQ(p.lambda, 4.73);
  EXPECT_DOUBLE_EQ(p.psiDegrees, 90.0);
  EXPECT_EQ(p.scales, 5);
  EXPECT_EQ(p.orientations, 6);
  EXPECT_NEAR(p.omega(1), 2 * p.omega0, 1e-12);  // ω = ω0 · 2 · k
  EXPECT_NEAR(p.omega(5), 10 * p.omega0, 1e-12);
  EXPECT_LT(p.omega(5), 0.5);
  EXPECT_NEAR(p.orientationRadians(1), kPi / 6, 1e-12);
  EXPECT_NO_THROW(p.validate());
}

TEST(GaborParams, BadFieldsAreNamed) {
  GaborBankParams p;
  p.omega0 = 0.06;  // 10·ω0 = 0.6 >= Nyquist
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const sylva::Error& e) {
    EXPECT_EQ(e.subject(), "gabor.omega0");
  }
  p = GaborBankParams{};
  p.kernelSize = 10;
  EXPECT_THROW(p.validate(), sylva::Error);
  p = GaborBankParams{};
  p.orientations = 1;
  EXPECT_THROW(p.validate(), sylva::Error);
  UnstructuredTextureParams t;
  t.t0 = -1;
  EXPECT_THROW(t.validate(), sylva::Error);
}

TEST(GaborKernel, MatchesEquation65) {
  GaborBankParams literal;
  literal.zeroMean = false;
  const auto ks = makeGaborKernels(literal);
  ASSERT_EQ(ks.size(), 30u);
  const GaborKernel& k = ks[1 * 6 + 2];  // scale k=2, orientation 60°
  const int x = 3, y = -2;
  const double env = std::exp(-(x * x + y * y) / (4.73 * 4.73));
  const double arg = 2 * kPi * 0.16 * (x * std::cos(kPi / 3) + y * std::sin(kPi / 3)) + kPi / 2;
  EXPECT_NEAR(k.re.at<float>(y + 5, x + 5), env * std::cos(arg), 1e-6);
  EXPECT_NEAR(k.im.at<float>(y + 5, x + 5), env * std::sin(arg), 1e-6);
  // The default (zero-mean) kernels differ from these by c·envelope and sum to 0.
  for (const GaborKernel& z : makeGaborKernels(GaborBankParams{})) {
    EXPECT_NEAR(cv::sum(z.re)[0], 0.0, 1e-4);
    EXPECT_NEAR(cv::sum(z.im)[0], 0.0, 1e-4);
  }
}

TEST(GaborBank, LiteralKernelRespondsToFlatGreyZeroMeanDoesNot) {
  const cv::Mat flat(32, 32, CV_32F, cv::Scalar(0.5));
  GaborBankParams literal;
  literal.zeroMean = false;
  EXPECT_GT(cv::mean(GaborBank(literal).energy(flat).intensity)[0], 10.0);
  EXPECT_LT(cv::mean(GaborBank(GaborBankParams{}).energy(flat).intensity)[0], 1e-6);
}

void expectSeparableEqualsDirect(const GaborBankParams& p, const cv::Mat& img) {
  const GaborBank bank(p);
  const auto resp = bank.responses(img);
  const auto ks = makeGaborKernels(p);
  ASSERT_EQ(resp.size(), ks.size());
  for (std::size_t i = 0; i < ks.size(); ++i) {
    cv::Mat re, im;
    cv::filter2D(img, re, CV_32F, ks[i].re, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::filter2D(img, im, CV_32F, ks[i].im, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    const double scale = std::max(maxAbs(re), maxAbs(im));
    EXPECT_LT(maxAbs(resp[i].first - re), 1e-4 * scale) << "kernel " << i << " (real part)";
    EXPECT_LT(maxAbs(resp[i].second - im), 1e-4 * scale) << "kernel " << i << " (imaginary part)";
  }
  // energy() is the scale average of |G|² (eqs. 6.7, 6.8).
  const GaborEnergy e = bank.energy(img);
  std::vector<cv::Mat> ch;
  cv::split(e.energy, ch);
  for (int n = 0; n < p.orientations; ++n) {
    cv::Mat ref = cv::Mat::zeros(img.size(), CV_32F);
    for (int k = 0; k < p.scales; ++k) {
      const auto& [re, im] = resp[static_cast<std::size_t>(k * p.orientations + n)];
      ref += re.mul(re) + im.mul(im);
    }
    ref /= p.scales;
    EXPECT_LT(maxAbs(ch[static_cast<std::size_t>(n)] - ref), 1e-4 * maxAbs(ref)) << "orientation " << n;
  }
}

TEST(GaborBank, SeparableEqualsDirect2DFiltering) {
  // Odd size: exercises the last partial strip and all four borders.
  expectSeparableEqualsDirect(GaborBankParams{}, noise(cv::Size(83, 45), 1));
  expectSeparableEqualsDirect(GaborBankParams{}, noise(cv::Size(261, 130), 5));  // multi-tile
  GaborBankParams literal;
  literal.zeroMean = false;
  expectSeparableEqualsDirect(literal, noise(cv::Size(50, 37), 4));
}

TEST(GaborBank, SeparableEqualsDirectFor18OrientationsAndOtherPsi) {
  GaborBankParams p;
  p.orientations = 18;
  p.scales = 2;
  p.psiDegrees = 37.0;
  expectSeparableEqualsDirect(p, noise(cv::Size(40, 33), 2));
  GaborBankParams odd;  // odd N: no 90° orientation
  odd.orientations = 5;
  odd.scales = 1;
  expectSeparableEqualsDirect(odd, noise(cv::Size(21, 19), 3));
}

TEST(GaborBank, EnergyEqualsDirectReference) {
  const cv::Mat img = noise(cv::Size(290, 141), 8, 0.7);  // several 128x64 tiles, partial last ones
  const GaborEnergy fast = GaborBank(GaborBankParams{}).energy(img);
  const GaborEnergy ref = directGaborEnergy(img, GaborBankParams{});
  EXPECT_LT(cv::norm(fast.energy, ref.energy, cv::NORM_INF), 1e-4 * cv::norm(ref.energy, cv::NORM_INF));
  EXPECT_LT(cv::norm(fast.intensity, ref.intensity, cv::NORM_INF), 1e-4 * cv::norm(ref.intensity, cv::NORM_INF));
  EXPECT_GT(cv::countNonZero(fast.dominant == ref.dominant), static_cast<int>(img.total() * 99 / 100));
}

TEST(GaborBank, StripePatternPeaksAtMatchingOrientation) {
  const GaborBank bank(GaborBankParams{});
  for (int n = 0; n < 6; ++n) {
    const double phi = n * kPi / 6;
    for (double f : {0.08, 0.16, 0.32}) {
      const GaborEnergy e = bank.energy(stripes(cv::Size(64, 64), phi, f));
      const cv::Mat centre = e.dominant(cv::Rect(16, 16, 32, 32));
      EXPECT_EQ(cv::countNonZero(centre != n), 0) << "orientation " << n << " f " << f;
    }
  }
}

TEST(Turbulence, DistanceDefinition) {
  const float e[6] = {5, 1, 2, 3, 0, 4};
  EXPECT_DOUBLE_EQ(turbulenceDistance(e, 6, 0, 0), 0.0);
  // θ = 0, ξ = 1: sqrt(Σ (e_i - e_{i+1})² / 6)
  const double d = std::sqrt((16 + 1 + 1 + 9 + 16 + 1) / 6.0);
  EXPECT_NEAR(turbulenceDistance(e, 6, 0, 1), d, 1e-6);
  EXPECT_NEAR(turbulenceDistance(e, 6, 1, 0), d, 1e-6);  // symmetric in θ, ξ
  // θ = 2, ξ = 5: pairs (E2,E5), (E3,E0), (E4,E1), (E5,E2), (E0,E3), (E1,E4)
  const double d3 = std::sqrt((4.0 + 4 + 1 + 4 + 4 + 1) / 6.0);
  EXPECT_NEAR(turbulenceDistance(e, 6, 2, 5), d3, 1e-6);
  EXPECT_THROW(turbulenceDistance(e, 6, 6, 0), sylva::Error);
}

TEST(Turbulence, ZeroOnPureStripesAndLargeOnFoliage) {
  const UnstructuredTextureEstimator est(UnstructuredTextureParams{});
  const cv::Size size(160, 128);
  const auto regions = blockSegmentation(size, 16);
  const cv::Rect centre(16, 16, 128, 96);
  for (int n = 0; n < 6; ++n) {
    const auto t = est.compute(stripes(size, n * kPi / 6, 0.16), regions);
    EXPECT_EQ(maxAbs(t.turbulence(centre)), 0.0) << "orientation " << n;
    EXPECT_EQ(maxAbs(t.confidenceMap(centre)), 0.0);
  }
  const auto leaves = est.compute(foliage(size, 5), regions);
  EXPECT_GT(cv::mean(leaves.turbulence(centre))[0], UnstructuredTextureParams{}.t0);
  EXPECT_GT(cv::mean(leaves.confidenceMap(centre))[0], 0.4);
}

TEST(Turbulence, InvariantUnder90DegreeRotations) {
  const UnstructuredTextureEstimator est(UnstructuredTextureParams{});
  const cv::Mat img = foliage(cv::Size(128, 96), 9);
  const auto regions = blockSegmentation(img.size(), 16);
  const auto base = est.compute(img, regions);
  for (int code : {cv::ROTATE_90_CLOCKWISE, cv::ROTATE_180, cv::ROTATE_90_COUNTERCLOCKWISE}) {
    cv::Mat rimg, rlab;
    cv::rotate(img, rimg, code);
    cv::rotate(regions.labels, rlab, code);
    sylva::Segmentation rreg = regions;
    rreg.labels = rlab;
    const auto rot = est.compute(rimg, rreg);
    // The bank commutes with 90° rotations (orientation index shifts by 3), so T_d maps onto T_d
    // except where rounding flips a near-tie argmax.
    const int inverse = code == cv::ROTATE_180 ? cv::ROTATE_180
                        : code == cv::ROTATE_90_CLOCKWISE ? cv::ROTATE_90_COUNTERCLOCKWISE
                                                          : cv::ROTATE_90_CLOCKWISE;
    // The outer kernel-radius ring is left out: BORDER_REFLECT_101 makes the neighbourhood there
    // mirror-symmetric, which produces exact orientation ties that the lowest-index rule breaks
    // differently after rotation.
    cv::Mat back;
    cv::rotate(rot.turbulence, back, inverse);
    const cv::Rect inner(5, 5, img.cols - 10, img.rows - 10);
    cv::Mat diff = cv::abs(back(inner) - base.turbulence(inner)) > 1e-3 * (1.0 + maxAbs(base.turbulence));
    EXPECT_LT(cv::countNonZero(diff), static_cast<int>(inner.area() / 1000)) << "rotation " << code;
    cv::Mat rotConf;
    cv::rotate(rot.confidenceMap, rotConf, inverse);
    const cv::Rect innerBlocks(16, 16, img.cols - 32, img.rows - 32);
    EXPECT_LT(maxAbs(rotConf(innerBlocks) - base.confidenceMap(innerBlocks)), 0.01) << "rotation " << code;
  }
}

// Property 3 at 30° and 60°: an analytic foliage-like pattern (a sum of plane waves with random
// directions, frequencies and phases) regenerated with every direction rotated by α about the
// image centre; region = a central disc (rotation invariant); compare T_d statistics.
cv::Mat waves(cv::Size size, double alpha, int seed) {
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  struct Wave { double dir, f, phase, amp; };
  std::vector<Wave> ws;
  for (int i = 0; i < 40; ++i)
    ws.push_back({rng.uniform(0.0, kPi), rng.uniform(0.07, 0.35), rng.uniform(0.0, 2 * kPi),
                  rng.uniform(0.02, 0.06)});
  ws[0] = {0.0, 0.16, 0.0, 0.2};  // a stronger wave along φ = 0 gives the region its orientation
  cv::Mat m(size, CV_32F);
  const double cx = size.width / 2.0, cy = size.height / 2.0;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      double v = 0.5;
      for (const Wave& w : ws) {
        const double d = w.dir + alpha;
        v += w.amp * std::sin(2 * kPi * w.f * ((x - cx) * std::cos(d) + (y - cy) * std::sin(d)) + w.phase);
      }
      m.at<float>(y, x) = static_cast<float>(v);
    }
  return m;
}

TEST(Turbulence, InvariantUnder30And60DegreeRotations) {
  UnstructuredTextureParams p;
  const UnstructuredTextureEstimator est(p);
  const cv::Size size(160, 160);
  const auto region = singleRegion(disc(size, 60));
  for (int seed : {1, 2}) {
    const auto base = est.compute(waves(size, 0.0, seed), region);
    const double mean0 = cv::mean(base.turbulence, disc(size, 60))[0];
    ASSERT_GT(mean0, 0.1);
    for (double deg : {30.0, 60.0}) {
      const auto rot = est.compute(waves(size, deg * kPi / 180, seed), region);
      const double mean1 = cv::mean(rot.turbulence, disc(size, 60))[0];
      EXPECT_NEAR(mean1 / mean0, 1.0, 0.1) << "seed " << seed << " rotation " << deg;
      EXPECT_NEAR(rot.confidence[0], base.confidence[0], 0.05) << "seed " << seed << " rotation " << deg;
      // The region's dominant orientation moves by one bank step per 30°.
      EXPECT_EQ(rot.regionOrientation[0], (base.regionOrientation[0] + static_cast<int>(deg / 30)) % 6);
    }
  }
}

TEST(Turbulence, IdenticalForOneAndTwoThreads) {
  const UnstructuredTextureEstimator est(UnstructuredTextureParams{});
  const cv::Mat img = foliage(cv::Size(203, 141), 4);
  const auto regions = blockSegmentation(img.size(), 16);
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  const auto a = est.compute(img, regions);
  cv::setNumThreads(2);
  const auto b = est.compute(img, regions);
  cv::setNumThreads(saved);
  EXPECT_EQ(cv::norm(a.gabor.energy, b.gabor.energy, cv::NORM_INF), 0.0);
  cv::Mat ta = a.turbulence, tb = b.turbulence;
  EXPECT_EQ(cv::norm(ta, tb, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.confidence, b.confidence);
  EXPECT_EQ(a.regionOrientation, b.regionOrientation);
  // The buffer-reusing overload gives the same result, also after a different-sized frame.
  UnstructuredTexture reused;
  est.compute(foliage(cv::Size(64, 48), 1), blockSegmentation(cv::Size(64, 48), 16), reused);
  est.compute(img, regions, reused);
  EXPECT_EQ(cv::norm(reused.turbulence, a.turbulence, cv::NORM_INF), 0.0);
  EXPECT_EQ(reused.confidence, a.confidence);
}

TEST(Turbulence, RegionErrorsAndUnlabelledPixels) {
  const UnstructuredTextureEstimator est(UnstructuredTextureParams{});
  const cv::Mat img = noise(cv::Size(40, 30), 1);
  auto regions = blockSegmentation(cv::Size(40, 31), 10);
  EXPECT_THROW(est.compute(img, regions), sylva::Error);  // size mismatch
  regions = blockSegmentation(img.size(), 10);
  regions.labels.at<int>(3, 3) = regions.count;  // out of range
  EXPECT_THROW(est.compute(img, regions), sylva::Error);
  regions = blockSegmentation(img.size(), 10);
  regions.labels(cv::Rect(0, 0, 10, 10)).setTo(-1);
  const auto t = est.compute(img, regions);
  EXPECT_TRUE(std::isnan(t.turbulence.at<float>(5, 5)));
  EXPECT_TRUE(std::isnan(t.confidenceMap.at<float>(5, 5)));
  EXPECT_EQ(t.confidence[0], 0.f);  // empty region
  EXPECT_THROW(est.compute(cv::Mat(), regions), sylva::Error);
  EXPECT_NEAR(textureDissimilarity(t, 1, 2), t.confidence[1] - t.confidence[2], 1e-7);
  EXPECT_NEAR(textureDissimilarity(t, 2, 1), -textureDissimilarity(t, 1, 2), 1e-7);
}

TEST(UnstructuredPercentage, StripesSmoothAndFoliage) {
  const UnstructuredPercentageEstimator est(UnstructuredPercentageParams{});
  const cv::Size size(96, 96);
  const sylva::Segmentation one = singleRegion(disc(size, 40));
  const auto flat = est.compute(cv::Mat(size, CV_32F, cv::Scalar(0.5)) + noise(size, 1) * 0.001, one);
  EXPECT_TRUE(flat.smooth[0]);
  EXPECT_EQ(flat.percentage[0], 0.f);
  const auto st = est.compute(stripes(size, 40 * kPi / 180, 0.16), one);  // 40° = orientation 4 of 18
  EXPECT_FALSE(st.smooth[0]);
  EXPECT_EQ(st.regionOrientation[0], 4);
  EXPECT_LT(st.percentage[0], 0.05);
  const auto leaves = est.compute(foliage(size, 3), one);
  EXPECT_FALSE(leaves.smooth[0]);
  EXPECT_GT(leaves.percentage[0], 0.6);
  EXPECT_GT(leaves.regionTexture[0], st.regionTexture[0]);
  EXPECT_TRUE(std::isnan(leaves.uTexf.at<float>(0, 0)));  // outside the disc
}

TEST(Hwogf, RotationAndContrastInvariantAndNormalised) {
  const HwogfParams p;
  const cv::Mat img = foliage(cv::Size(96, 96), 7);
  const auto region = singleRegion(disc(img.size(), 40));
  const auto f = hwogf(img, region, p);
  ASSERT_EQ(f.size(), 10u);
  double llSum = 0;
  for (int k = 0; k < 5; ++k) llSum += f[static_cast<std::size_t>(2 * k)];
  EXPECT_NEAR(llSum, 1.0, 1e-5);
  const auto contrast = hwogf(img * 3.0, region, p);  // global contrast change cancels
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(contrast[i], f[i], 1e-4 * (1 + f[i]));
  cv::Mat rimg;
  cv::rotate(img, rimg, cv::ROTATE_90_CLOCKWISE);
  cv::Mat rlab;
  cv::rotate(region.labels, rlab, cv::ROTATE_90_CLOCKWISE);
  sylva::Segmentation rreg = region;
  rreg.labels = rlab;
  const auto rot = hwogf(rimg, rreg, p);
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(rot[i], f[i], 0.02 * f[i] + 1e-6) << i;
  // Stripes at 0.32 cycles/pixel: the LL energy peaks at the matching scale k = 4 (ω = 0.32).
  const auto stripesF = hwogf(stripes(img.size(), 0.3, 0.32), region, p);
  int best = 0;
  for (int k = 1; k < 5; ++k)
    if (stripesF[static_cast<std::size_t>(2 * k)] > stripesF[static_cast<std::size_t>(2 * best)]) best = k;
  EXPECT_EQ(best, 3);
}

TEST(BlockSegmentation, CoversTheImageInRasterOrder) {
  const auto s = blockSegmentation(cv::Size(35, 20), 16);
  EXPECT_EQ(s.count, 6);
  EXPECT_EQ(s.labels.at<int>(0, 0), 0);
  EXPECT_EQ(s.labels.at<int>(0, 34), 2);
  EXPECT_EQ(s.labels.at<int>(19, 0), 3);
  EXPECT_EQ(s.size[2], 3 * 16);
  EXPECT_EQ(s.bbox[5], cv::Rect(32, 16, 3, 4));
  EXPECT_THROW(blockSegmentation(cv::Size(10, 10), 0), sylva::Error);
}

TEST(ReduceRegions, SamplesEvenPixelsAndKeepsIds) {
  const auto full = blockSegmentation(cv::Size(37, 21), 4);  // 10 x 6 blocks
  const auto half = reduceRegions(full, 1);
  ASSERT_EQ(half.labels.size(), cv::Size(19, 11));  // cv::pyrDown's size
  EXPECT_EQ(half.count, full.count);
  for (int y = 0; y < half.labels.rows; ++y)
    for (int x = 0; x < half.labels.cols; ++x)
      ASSERT_EQ(half.labels.at<int>(y, x), full.labels.at<int>(2 * y, 2 * x)) << x << "," << y;
  EXPECT_EQ(half.size[0], 4);               // a 4x4 block owns 2x2 sampled pixels
  EXPECT_EQ(half.size[9], 1 * 2);           // last column block: x 36 only, rows 0 and 2
  EXPECT_EQ(half.bbox[11], cv::Rect(2, 2, 2, 2));
  const auto quarter = reduceRegions(full, 2);
  EXPECT_EQ(quarter.labels.size(), cv::Size(10, 6));
  int nonEmpty = 0;
  for (int s : quarter.size) nonEmpty += s > 0;
  EXPECT_EQ(nonEmpty, full.count);  // one sampled pixel per 4x4 block
  cv::Mat grey(21, 37, CV_32F, cv::Scalar(0.5)), down;
  cv::pyrDown(grey, down);
  EXPECT_EQ(down.size(), half.labels.size());
  EXPECT_EQ(cv::countNonZero(reduceRegions(full, 0).labels != full.labels), 0);
  EXPECT_THROW(reduceRegions(full, -1), sylva::Error);
  EXPECT_THROW(reduceRegions(full, 9), sylva::Error);
  EXPECT_EQ(textureLevels(cv::Size(640, 480)), 0);
  EXPECT_EQ(textureLevels(cv::Size(1296, 966)), 1);  // CWFID
  EXPECT_EQ(textureLevels(cv::Size(2592, 1944)), 2);
  EXPECT_EQ(textureLevels(cv::Size(320, 240)), 0);
}

// Real data: CWFID (false colour; channel 1 = NIR, channel 2 = red; mask 0 = vegetation).
// Regions: 16x16 blocks labelled by the mask majority (>= 90 % one class; mixed blocks skipped).
TEST(TextureRealData, CwfidVegetationBlocksAreMoreUnstructuredInNir) {
  SYLVA_REQUIRE_DATA("cwfid");
  const auto dir = sylva::test::dataPath("cwfid");
  const UnstructuredTextureEstimator est(UnstructuredTextureParams{});
  int images = 0;
  double vegSum = 0, soilSum = 0;
  for (const char* id : {"005", "011", "018", "031", "042", "046", "053", "059"}) {
    const cv::Mat bgr = cv::imread((dir / "images" / (std::string(id) + "_image.png")).string());
    const cv::Mat mask =
        cv::imread((dir / "masks" / (std::string(id) + "_mask.png")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(bgr.empty()) << id;
    ASSERT_EQ(mask.size(), bgr.size()) << id;
    cv::Mat nir;
    cv::extractChannel(bgr, nir, 1);
    nir.convertTo(nir, CV_32F, 1.0 / 255);
    const auto regions = blockSegmentation(nir.size(), 16);
    const auto t = est.compute(nir, regions);
    std::vector<int> veg(static_cast<std::size_t>(regions.count), 0);
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x)
        if (mask.at<unsigned char>(y, x) == 0) ++veg[static_cast<std::size_t>(regions.labels.at<int>(y, x))];
    double v = 0, s = 0;
    int nv = 0, ns = 0;
    for (int r = 0; r < regions.count; ++r) {
      const double frac = static_cast<double>(veg[static_cast<std::size_t>(r)]) / regions.size[static_cast<std::size_t>(r)];
      if (frac >= 0.9) {
        v += t.confidence[static_cast<std::size_t>(r)];
        ++nv;
      } else if (frac <= 0.1) {
        s += t.confidence[static_cast<std::size_t>(r)];
        ++ns;
      }
    }
    if (nv < 10 || ns < 10) continue;
    ++images;
    vegSum += v / nv;
    soilSum += s / ns;
    EXPECT_GT(v / nv, s / ns + 0.02) << "image " << id;
  }
  ASSERT_GE(images, 6);
  EXPECT_GT(vegSum / images, soilSum / images + 0.06);
  EXPECT_GT(vegSum / images, 1.6 * (soilSum / images));
}

}  // namespace
