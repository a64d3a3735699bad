#include "sylva/synth/scene.hpp"

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <set>

#include "sylva/core/error.hpp"
#include "mat_compare.hpp"
#include "test_data.hpp"

namespace sylva::synth {
namespace {

SceneParams small(std::uint64_t seed, Lighting l = Lighting::Good, bool led = false) {
  SceneParams p;
  p.width = 320;
  p.height = 240;
  p.seed = seed;
  p.lighting = l;
  p.activeNir = led;
  return p;
}

double meanOf(const Scene& s, Band b, const cv::Mat& mask = {}) { return cv::mean(s.image.band(b), mask)[0]; }

TEST(SceneParams, ValidateNamesTheField) {
  SceneParams p;
  p.bitDepth = 12;
  try {
    p.validate();
    FAIL() << "expected sylva::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "synth.bitDepth");
  }
  p = SceneParams{};
  p.width = 0;
  EXPECT_THROW(p.validate(), Error);
  p = SceneParams{};
  p.ledReferenceDistanceM = -1.0;
  EXPECT_THROW(generateScene(p), Error);
}

TEST(Lighting, NamesRoundTrip) {
  ASSERT_EQ(allLightings().size(), 5u);
  for (Lighting l : allLightings()) EXPECT_EQ(parseLighting(lightingName(l)), l);
  EXPECT_EQ(lightingName(Lighting::UnderExposure), "under-exposure");
  EXPECT_FALSE(parseLighting("dusk").has_value());
}

TEST(Scene, OutputsHaveTheContractShapes) {
  const Scene s = generateScene(small(3));
  EXPECT_EQ(s.image.size(), cv::Size(320, 240));
  EXPECT_EQ(s.image.sourceMax(), 255.0);
  for (Band b : kAllBands) {
    ASSERT_TRUE(s.image.has(b));
    double lo = 0, hi = 0;
    cv::minMaxLoc(s.image.band(b), &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 255.0);
    cv::Mat rounded;
    s.image.band(b).convertTo(rounded, CV_32S);
    cv::Mat back;
    rounded.convertTo(back, CV_32F);
    EXPECT_TRUE(test::identical(back, s.image.band(b))) << "values must be integers (quantised)";
  }
  EXPECT_EQ(s.classLabels.type(), CV_8UC1);
  EXPECT_EQ(s.vegetationMask.type(), CV_8UC1);
  EXPECT_EQ(s.depth.type(), CV_32FC1);
  ASSERT_EQ(s.classNames.size(), static_cast<std::size_t>(kMaterialCount));
  EXPECT_EQ(s.classNames[static_cast<int>(Material::GreenGrass)], "green_grass");
  // Vegetation mask = labels of vegetation materials, exactly (bark is not vegetation).
  for (int y = 0; y < s.classLabels.rows; ++y)
    for (int x = 0; x < s.classLabels.cols; ++x) {
      const auto m = static_cast<Material>(s.classLabels.at<std::uint8_t>(y, x));
      ASSERT_EQ(s.vegetationMask.at<std::uint8_t>(y, x), isVegetation(m) ? 255 : 0);
    }
  // Sky on top, ground at the bottom; depth infinite only for sky.
  EXPECT_EQ(s.classLabels.at<std::uint8_t>(0, 0), static_cast<int>(Material::Sky));
  EXPECT_TRUE(std::isinf(s.depth.at<float>(0, 0)));
  EXPECT_LT(s.depth.at<float>(239, 160), 5.0f);
}

TEST(Scene, DeterministicForASeedAndThreadCount) {
  const SceneParams p = small(11, Lighting::Shining, true);
  const Scene a = generateScene(p);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const Scene b = generateScene(p);
  cv::setNumThreads(threads);
  for (Band band : kAllBands) EXPECT_TRUE(test::identical(a.image.band(band), b.image.band(band)));
  EXPECT_TRUE(test::identical(a.classLabels, b.classLabels));
  const Scene c = generateScene(small(12, Lighting::Shining, true));
  EXPECT_FALSE(test::identical(a.classLabels, c.classLabels));
}

TEST(Scene, SixteenBitMatchesEightBitScale) {
  SceneParams p = small(5);
  const Scene s8 = generateScene(p);
  p.bitDepth = 16;
  const Scene s16 = generateScene(p);
  EXPECT_EQ(s16.image.sourceMax(), 65535.0);
  EXPECT_TRUE(test::identical(s8.classLabels, s16.classLabels));
  // Same electrons, finer quantisation: normalised means agree closely.
  for (Band b : kAllBands)
    EXPECT_NEAR(meanOf(s16, b) / 65535.0, meanOf(s8, b) / 255.0, 0.01) << bandName(b);
}

TEST(Scene, EveryMaterialAppearsOverAFewSeeds) {
  std::set<int> seen;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    SceneParams p = small(seed);
    p.width = 160;  // layout is resolution-independent; small frames keep the sanitizer run short
    p.height = 120;
    const Scene s = generateScene(p);
    for (int y = 0; y < s.classLabels.rows; ++y)
      for (int x = 0; x < s.classLabels.cols; ++x) seen.insert(s.classLabels.at<std::uint8_t>(y, x));
  }
  for (int m = 0; m < kMaterialCount; ++m)
    EXPECT_TRUE(seen.count(m)) << materialInfos()[m].name << " never appears";
}

TEST(Scene, VegetationIsNirBrightAndRedDarkUnderGoodLight) {
  const Scene s = generateScene(small(21));
  cv::Mat veg = s.vegetationMask, green;
  cv::compare(s.classLabels, static_cast<int>(Material::GreenGrass), green, cv::CMP_EQ);
  cv::Mat leaves;
  cv::compare(s.classLabels, static_cast<int>(Material::GreenLeaves), leaves, cv::CMP_EQ);
  green |= leaves;
  ASSERT_GT(cv::countNonZero(green), 100);
  const double r = meanOf(s, Band::Red, green), n = meanOf(s, Band::Nir, green);
  EXPECT_GT((n - r) / (n + r), 0.5);
  cv::Mat sky;
  cv::compare(s.classLabels, static_cast<int>(Material::Sky), sky, cv::CMP_EQ);
  EXPECT_GT(meanOf(s, Band::Blue, sky), meanOf(s, Band::Red, sky));
  EXPECT_LT(meanOf(s, Band::Nir, sky), meanOf(s, Band::Red, sky));
}

TEST(Scene, ExposureGroupsScaleTheSignal) {
  const Scene good = generateScene(small(8));
  const Scene under = generateScene(small(8, Lighting::UnderExposure));
  const Scene over = generateScene(small(8, Lighting::OverExposure));
  EXPECT_TRUE(test::identical(good.classLabels, under.classLabels));  // same layout, other exposure
  for (Band b : kAllBands) {
    // Under-exposure is exposure x0.2: the mean follows it (clipping is rare in "good").
    EXPECT_NEAR(meanOf(under, b) / meanOf(good, b), lightingSetup(Lighting::UnderExposure).exposure, 0.03)
        << bandName(b);
  }
  auto clipped = [](const Scene& s) {
    cv::Mat m;
    cv::compare(s.image.band(Band::Red), 255.0, m, cv::CMP_GE);
    return cv::countNonZero(m);
  };
  EXPECT_GT(clipped(over), 20 * std::max(1, clipped(good)));
}

TEST(Scene, ShadowGroupHasLargeDiffuseOnlyAreas) {
  const Scene good = generateScene(small(4));
  const Scene shadow = generateScene(small(4, Lighting::Shadow));
  cv::Mat ground;
  cv::compare(shadow.classLabels, static_cast<int>(Material::Sky), ground, cv::CMP_NE);
  auto shadedFraction = [&](const Scene& s) {
    cv::Mat shaded;
    cv::compare(s.sunlit, 0.5, shaded, cv::CMP_LT);
    return static_cast<double>(cv::countNonZero(shaded & ground)) / cv::countNonZero(ground);
  };
  EXPECT_GT(shadedFraction(shadow), 0.55);
  EXPECT_LT(shadedFraction(good), 0.4);
  // Lit only by the (bluish) sky, shaded pixels are bluer than sunlit ones of the same material.
  double ratio[2] = {0, 0};
  int count[2] = {0, 0};
  for (int y = 0; y < shadow.classLabels.rows; ++y)
    for (int x = 0; x < shadow.classLabels.cols; ++x) {
      const auto m = static_cast<Material>(shadow.classLabels.at<std::uint8_t>(y, x));
      if (m != Material::Concrete && m != Material::Asphalt && m != Material::DrySoil && m != Material::Sand)
        continue;
      const float sl = shadow.sunlit.at<float>(y, x);
      if (sl > 0.05f && sl < 0.95f) continue;
      const int k = sl < 0.5f ? 1 : 0;
      ratio[k] += (shadow.image.band(Band::Blue).at<float>(y, x) + 1.0) /
                  (shadow.image.band(Band::Red).at<float>(y, x) + 1.0);
      ++count[k];
    }
  ASSERT_GT(count[0], 50);
  ASSERT_GT(count[1], 50);
  EXPECT_GT(ratio[1] / count[1], 1.2 * ratio[0] / count[0]);
}

TEST(Scene, ActiveNirAddsLedToNirOnlyFallingWithDistance) {
  const Scene off = generateScene(small(9));
  const Scene on = generateScene(small(9, Lighting::Good, true));
  for (Band b : {Band::Red, Band::Green, Band::Blue}) EXPECT_TRUE(test::identical(off.image.band(b), on.image.band(b)));
  // LED/sun NIR ratio per pixel row band: near the camera (bottom) the LED dominates, far away
  // (just below the horizon) it is negligible, so the NIR gain reduction makes far rows darker.
  auto rowsMean = [](const Scene& s, int y0, int y1) {
    return cv::mean(s.image.band(Band::Nir).rowRange(y0, y1))[0];
  };
  const double nearGain = rowsMean(on, 220, 240) / rowsMean(off, 220, 240);
  EXPECT_GT(nearGain, 1.2);
  cv::Mat sky;
  cv::compare(on.classLabels, static_cast<int>(Material::Sky), sky, cv::CMP_EQ);
  // Sky gets no LED: its NIR is exactly the gain-reduced sunlight NIR (within noise).
  EXPECT_NEAR(meanOf(on, Band::Nir, sky), meanOf(off, Band::Nir, sky) * SceneParams{}.nirExposureWithLed, 1.0);
}

TEST(Scene, WorksFromSpectraFolderLikeBakedTable) {
  SYLVA_REQUIRE_DATA("spectra");
  const Scene baked = generateScene(small(2));
  const Scene fresh = generateScene(small(2), test::dataPath("spectra").string());
  for (Band b : kAllBands) {
    cv::Mat diff;
    cv::absdiff(baked.image.band(b), fresh.image.band(b), diff);
    double hi = 0;
    cv::minMaxLoc(diff, nullptr, &hi);
    EXPECT_LE(hi, 1.0) << bandName(b);  // 1e-4 table agreement: at most one rounding step
  }
}

TEST(SceneOntology, CoversEveryClass) {
  const Ontology& o = sceneOntology();
  ASSERT_EQ(o.size(), static_cast<std::size_t>(kMaterialCount));
  for (const MaterialInfo& info : materialInfos())
    EXPECT_EQ(o.idOf(info.name), static_cast<int>(info.material));
}

}  // namespace
}  // namespace sylva::synth
