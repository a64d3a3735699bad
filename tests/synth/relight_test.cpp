#include "sylva/synth/relight.hpp"

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include <cmath>

#include "sylva/core/error.hpp"
#include "sylva/io/dataset.hpp"
#include "mat_compare.hpp"
#include "test_data.hpp"

namespace sylva::synth {
namespace {

// A constant image: every pixel of band b holds values[b] (sylva::Band order), 0 = band absent.
MultispectralImage constantImage(cv::Size size, double sourceMax, std::array<double, kBandCount> values) {
  MultispectralImage img(size, sourceMax);
  for (Band b : kAllBands)
    if (values[static_cast<int>(b)] > 0) img.setBand(b, cv::Mat(size, CV_32F, cv::Scalar(values[static_cast<int>(b)])));
  return img;
}

double variance(const cv::Mat& m, const cv::Mat& mask = {}) {
  cv::Scalar mean, sd;
  cv::meanStdDev(m, mean, sd, mask);
  return sd[0] * sd[0];
}

// Horizontal ramp 0..255 in red and, brighter, 0..255 * 1.6 (clipped) in NIR: 8-bit, integer.
MultispectralImage rampImage() {
  MultispectralImage img(cv::Size(256, 64), 255.0);
  cv::Mat red(64, 256, CV_32F), nir(64, 256, CV_32F);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 256; ++x) {
      red.at<float>(y, x) = static_cast<float>(x / 2);
      nir.at<float>(y, x) = static_cast<float>(std::min(255, x * 4 / 5));
    }
  img.setBand(Band::Red, red);
  img.setBand(Band::Nir, nir);
  return img;
}

double clippedShare(const cv::Mat& plane, double full) {
  cv::Mat at;
  cv::compare(plane, full, at, cv::CMP_GE);
  return static_cast<double>(cv::countNonZero(at)) / static_cast<double>(plane.total());
}

TEST(Relight, EffectNamesRoundTripAndMapToLightingGroups) {
  for (RelightEffect e : allRelightEffects()) {
    EXPECT_EQ(parseRelightEffect(relightEffectName(e)), e);
    EXPECT_EQ(parseRelightEffect(lightingName(relightLighting(e))), e);
  }
  EXPECT_EQ(relightLighting(RelightEffect::Under), Lighting::UnderExposure);
  EXPECT_FALSE(parseRelightEffect("sunset").has_value());
}

TEST(Relight, ValidateNamesTheField) {
  RelightParams p;
  p.underGain = 1.0;  // (0, 1): a gain of 1 is not under-exposure
  try {
    p.validate();
    FAIL() << "expected sylva::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "relight.underGain");
  }
  p = RelightParams{};
  p.shadowCoverage = std::nan("");
  EXPECT_THROW(p.validate(), Error);
  EXPECT_THROW(relight(MultispectralImage{}, RelightEffect::Under, RelightParams{}, 1), Error);
}

TEST(Relight, GoodIsAnExactCopy) {
  const MultispectralImage in = rampImage();
  const RelightResult r = relight(in, RelightEffect::Good, RelightParams{}, 3);
  EXPECT_TRUE(test::identical(in, r.image));
}

// 16-bit input so that quantisation is negligible against the noise being measured.
TEST(Relight, UnderExposureMeanIsGainTimesInputAndNoiseIsAShorterExposures) {
  RelightParams p;
  p.underGain = 0.25;
  const double full = 65535.0, level = 40000.0;
  const MultispectralImage in = constantImage({200, 200}, full, {level, 0, 0, level / 2});
  const RelightResult r = relight(in, RelightEffect::Under, p, 11);
  const double dnPerElectron = full / p.fullWellElectrons;
  for (Band b : {Band::Red, Band::Nir}) {
    const double input = b == Band::Red ? level : level / 2;
    const double electrons = input / dnPerElectron;
    const double g = p.underGain;
    // Top-up so the total is the shot + read noise of an exposure g (docs/methods.md).
    const double expectedVar =
        ((g - g * g) * electrons + (1 - g * g) * p.readNoiseElectrons * p.readNoiseElectrons) * dnPerElectron *
            dnPerElectron +
        g * g / 12.0 + 1.0 / 12.0;  // dither (scaled by g) and rounding
    const double mean = cv::mean(r.image.band(b))[0];
    EXPECT_NEAR(mean, g * input, 4.0 * std::sqrt(expectedVar / 40000.0) + 0.5) << bandName(b);
    EXPECT_NEAR(variance(r.image.band(b)) / expectedVar, 1.0, 0.04) << bandName(b);
  }
}

TEST(Relight, ReadNoiseVarianceIsMeasured) {
  const double full = 65535.0;
  const MultispectralImage in = constantImage({200, 200}, full, {20000, 0, 0, 0});
  RelightParams quiet, noisy;
  quiet.readNoiseElectrons = 0.0;
  noisy.readNoiseElectrons = 100.0;
  const double vQuiet = variance(relight(in, RelightEffect::Under, quiet, 5).image.band(Band::Red));
  const double vNoisy = variance(relight(in, RelightEffect::Under, noisy, 5).image.band(Band::Red));
  const double g = quiet.underGain, dnPerElectron = full / quiet.fullWellElectrons;
  const double expected = (1 - g * g) * 100.0 * 100.0 * dnPerElectron * dnPerElectron;
  EXPECT_NEAR((vNoisy - vQuiet) / expected, 1.0, 0.06);
}

TEST(Relight, UnderExposureOf8BitIsQuantisedAndDark) {
  const MultispectralImage in = rampImage();
  const RelightResult r = relight(in, RelightEffect::Under, RelightParams{}, 2);
  const cv::Mat& red = r.image.band(Band::Red);
  for (int y = 0; y < red.rows; ++y)
    for (int x = 0; x < red.cols; ++x) {
      const float v = red.at<float>(y, x);
      ASSERT_EQ(v, std::nearbyint(v));
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, 255.0f * 0.25f + 6.0f);
    }
  EXPECT_NEAR(cv::mean(red)[0], 0.25 * cv::mean(in.band(Band::Red))[0], 0.3);
}

TEST(Relight, OverExposureClippingGrowsWithGainAndBrighterBandsClipFirst) {
  const MultispectralImage in = rampImage();
  double lastRed = -1, lastNir = -1;
  for (double gain : {1.5, 2.5, 4.0}) {
    RelightParams p;
    p.overGain = gain;
    const RelightResult r = relight(in, RelightEffect::Over, p, 9);
    const double red = clippedShare(r.image.band(Band::Red), 255.0);
    const double nir = clippedShare(r.image.band(Band::Nir), 255.0);
    EXPECT_GT(red, lastRed) << gain;
    EXPECT_GT(nir, lastNir) << gain;
    EXPECT_GT(nir, red) << "NIR is the brighter band here, it must clip on more pixels (gain " << gain << ")";
    // Analytic share for the ramp: red = x/2 clips where x/2 * gain >= 255 (within a dither step).
    const double expectedRed = std::max(0.0, 1.0 - std::ceil(2.0 * 254.5 / gain) / 256.0);
    EXPECT_NEAR(red, expectedRed, 0.02) << gain;
    // Below clipping the mean is gain x input.
    cv::Mat unclipped;
    cv::compare(r.image.band(Band::Red), 250.0, unclipped, cv::CMP_LT);
    EXPECT_NEAR(cv::mean(r.image.band(Band::Red), unclipped)[0], gain * cv::mean(in.band(Band::Red), unclipped)[0],
                0.1 * gain);
    lastRed = red;
    lastNir = nir;
  }
}

TEST(Relight, ShadowTransmissionFollowsTheIlluminationModel) {
  RelightParams p;
  const auto t = shadowTransmission(p);
  const int red = static_cast<int>(Band::Red), nir = static_cast<int>(Band::Nir), blue = static_cast<int>(Band::Blue);
  for (double v : t) {
    EXPECT_GT(v, 0.0);
    EXPECT_LT(v, 1.0);
  }
  EXPECT_LT(t[red], t[nir]) << "light scattered by sunlit vegetation is NIR-rich";
  EXPECT_LT(t[red], t[blue]) << "skylight is blue-rich";
  // Open sky, opaque occluder: skylight alone is NIR-poor, so NIR falls more than red.
  RelightParams openSky = p;
  openSky.shadowVegetationLight = 0.0;
  const auto o = shadowTransmission(openSky);
  EXPECT_LT(o[nir], o[red]);
  // A deeper shadow is darker in every band.
  RelightParams deeper = p;
  deeper.shadowDepth = 1.0;
  const auto d = shadowTransmission(deeper);
  for (int b = 0; b < kBandCount; ++b) EXPECT_LT(d[b], t[b]);
}

TEST(Relight, ShadowLowersRedMoreThanNirAndLeavesSunlitPixelsUnchanged) {
  const MultispectralImage in = constantImage({320, 240}, 65535.0, {12000, 14000, 10000, 30000});
  RelightParams p;
  const RelightResult r = relight(in, RelightEffect::Shadow, p, 21);
  ASSERT_FALSE(r.lightMap.empty());
  cv::Mat umbra, sunlit;
  cv::compare(r.lightMap, 0.999, umbra, cv::CMP_GE);
  cv::compare(r.lightMap, 0.0, sunlit, cv::CMP_LE);
  ASSERT_GT(cv::countNonZero(umbra), 1000);
  ASSERT_GT(cv::countNonZero(sunlit), 1000);
  // Coverage: half-shadow level near the requested share (soft edges move it a little).
  cv::Mat half;
  cv::compare(r.lightMap, 0.5, half, cv::CMP_GE);
  EXPECT_NEAR(static_cast<double>(cv::countNonZero(half)) / static_cast<double>(half.total()), p.shadowCoverage, 0.05);
  const auto t = shadowTransmission(p);
  double ratio[kBandCount]{};
  for (Band b : kAllBands) {
    const int i = static_cast<int>(b);
    ratio[i] = cv::mean(r.image.band(b), umbra)[0] / cv::mean(in.band(b))[0];
    EXPECT_NEAR(ratio[i], t[i], 0.01) << bandName(b);
    cv::Mat diff;
    cv::compare(r.image.band(b), in.band(b), diff, cv::CMP_NE);
    cv::bitwise_and(diff, sunlit, diff);
    EXPECT_EQ(cv::countNonZero(diff), 0) << bandName(b) << ": sunlit pixels must be bit-exact copies";
  }
  EXPECT_LT(ratio[static_cast<int>(Band::Red)], ratio[static_cast<int>(Band::Nir)]);
}

TEST(Relight, GlintsAreSpectrallyFlatAndLowerNdvi) {
  // Vegetation-like 16-bit pixels: red low, NIR high (NDVI 0.6).
  const double red = 5000, nir = 20000;
  const MultispectralImage in = constantImage({320, 240}, 65535.0, {red, 0, 0, nir});
  RelightParams p;
  p.glintCoverage = 0.05;
  const RelightResult r = relight(in, RelightEffect::Shining, p, 4);
  ASSERT_FALSE(r.glints.empty());
  // Glints outside the sun patches, below saturation: the added signal is the same in both bands.
  cv::Mat glint, outside, use, unsaturated;
  cv::compare(r.glints, 0.2, glint, cv::CMP_GT);
  cv::compare(r.lightMap, 0.0, outside, cv::CMP_LE);
  cv::compare(r.image.band(Band::Nir), 65000.0, unsaturated, cv::CMP_LT);
  cv::bitwise_and(glint, outside, use);
  cv::bitwise_and(use, unsaturated, use);
  ASSERT_GT(cv::countNonZero(use), 200);
  const double addedRed = cv::mean(r.image.band(Band::Red), use)[0] - red;
  const double addedNir = cv::mean(r.image.band(Band::Nir), use)[0] - nir;
  EXPECT_GT(addedRed, 1000.0);
  EXPECT_NEAR(addedRed / addedNir, 1.0, 0.03);
  const double ndviIn = (nir - red) / (nir + red);
  const double outRed = addedRed + red, outNir = addedNir + nir;
  EXPECT_LT((outNir - outRed) / (outNir + outRed), ndviIn - 0.1);
  // Sun patches brighten both bands, by the direct-sun share of each.
  cv::Mat patch, noGlint, core;
  cv::compare(r.lightMap, 0.999, patch, cv::CMP_GE);
  cv::compare(r.glints, 0.0, noGlint, cv::CMP_LE);
  cv::bitwise_and(patch, noGlint, core);
  ASSERT_GT(cv::countNonZero(core), 1000);
  const auto share = directShare();
  EXPECT_NEAR(cv::mean(r.image.band(Band::Red), core)[0] / red, 1 + p.sunBoost * share[static_cast<int>(Band::Red)],
              0.01);
}

TEST(Relight, ShiningSaturatesWhereGlintsExceedFullScale) {
  const MultispectralImage in = rampImage();
  RelightParams p;
  p.glintStrength = 3.0;
  const RelightResult r = relight(in, RelightEffect::Shining, p, 8);
  cv::Mat strong;
  cv::compare(r.glints, 2.9, strong, cv::CMP_GE);
  ASSERT_GT(cv::countNonZero(strong), 10);
  cv::Mat clipped;
  cv::compare(r.image.band(Band::Red), 255.0, clipped, cv::CMP_EQ);
  cv::bitwise_and(clipped, strong, clipped);
  EXPECT_EQ(cv::countNonZero(clipped), cv::countNonZero(strong));
}

TEST(Relight, SameSeedSameOutputOtherSeedOtherOutputAnyThreadCount) {
  const MultispectralImage in = rampImage();
  for (RelightEffect e : {RelightEffect::Under, RelightEffect::Over, RelightEffect::Shadow, RelightEffect::Shining}) {
    const RelightResult a = relight(in, e, RelightParams{}, 17);
    const int threads = cv::getNumThreads();
    cv::setNumThreads(1);
    const RelightResult b = relight(in, e, RelightParams{}, 17);
    cv::setNumThreads(threads);
    const RelightResult c = relight(in, e, RelightParams{}, 18);
    EXPECT_TRUE(test::identical(a.image, b.image)) << relightEffectName(e);
    EXPECT_FALSE(test::identical(a.image, c.image)) << relightEffectName(e);
  }
}

TEST(Relight, SrgbTransferDarkensTheLinearSignal) {
  // sRGB code 128 is 21.6 % of full-scale light; a quarter of it re-encodes to ~ 0.26 * 255.
  const MultispectralImage in = constantImage({64, 64}, 255.0, {128, 128, 128, 0});
  RelightParams p;
  p.transfer = TransferCurve::Srgb;
  const RelightResult r = relight(in, RelightEffect::Under, p, 1);
  const double linear = std::pow((128.0 / 255.0 + 0.055) / 1.055, 2.4) * 0.25;
  const double expected = 255.0 * (1.055 * std::pow(linear, 1.0 / 2.4) - 0.055);
  EXPECT_NEAR(cv::mean(r.image.band(Band::Green))[0], expected, 1.0);
}

TEST(Relight, RealCwfidShadowLowersRedMoreThanNir) {
  SYLVA_REQUIRE_DATA("cwfid");
  const io::Dataset ds = io::openDataset("cwfid:" + test::dataPath("cwfid").string());
  const MultispectralImage in = io::loadItemImage(ds.items.front());
  const RelightResult r = relight(in, RelightEffect::Shadow, RelightParams{}, 1);
  cv::Mat umbra, sunlit;
  cv::compare(r.lightMap, 0.999, umbra, cv::CMP_GE);
  cv::compare(r.lightMap, 0.0, sunlit, cv::CMP_LE);
  const double redRatio = cv::mean(r.image.band(Band::Red), umbra)[0] / cv::mean(in.band(Band::Red), umbra)[0];
  const double nirRatio = cv::mean(r.image.band(Band::Nir), umbra)[0] / cv::mean(in.band(Band::Nir), umbra)[0];
  EXPECT_LT(redRatio, nirRatio);
  for (Band b : {Band::Red, Band::Nir}) {
    cv::Mat diff;
    cv::compare(r.image.band(b), in.band(b), diff, cv::CMP_NE);
    cv::bitwise_and(diff, sunlit, diff);
    EXPECT_EQ(cv::countNonZero(diff), 0);
  }
}

}  // namespace
}  // namespace sylva::synth
