// Method specs (vegetation/detector.hpp): grammar, defaults, canonical names, errors, and that
// each spec detects what its index and threshold say.
#include <gtest/gtest.h>

#include <cmath>

#include "sylva/core/error.hpp"
#include "sylva/spectral/threshold.hpp"
#include "sylva/vegetation/detector.hpp"

namespace sylva::vegetation {
namespace {

// Three vertical strips of a 6x12 image (8-bit red, green, blue, nir):
//   cols 0-3  plant   red 20, green 90, blue 15, nir 180 (NDVI 0.8, normalised red 0.08)
//   cols 4-7  bright  red 200, green 210, blue 190, nir 250 (NDVI 0.11, red 0.78: MNDVI branch,
//             MNDVI (250 - ln 201) / (250 + ln 201) = 0.9585)
//   cols 8-11 soil    red 100, green 90, blue 80, nir 110 (NDVI 0.048)
MultispectralImage strips() {
  cv::Mat r(6, 12, CV_8U), g(6, 12, CV_8U), b(6, 12, CV_8U), n(6, 12, CV_8U);
  const int vals[3][4] = {{20, 90, 15, 180}, {200, 210, 190, 250}, {100, 90, 80, 110}};
  for (int s = 0; s < 3; ++s) {
    const cv::Rect cols(4 * s, 0, 4, 6);
    r(cols).setTo(vals[s][0]);
    g(cols).setTo(vals[s][1]);
    b(cols).setTo(vals[s][2]);
    n(cols).setTo(vals[s][3]);
  }
  MultispectralImage img({12, 6}, 255);
  img.setBand(Band::Red, r);
  img.setBand(Band::Green, g);
  img.setBand(Band::Blue, b);
  img.setBand(Band::Nir, n);
  return img;
}

int vegIn(const cv::Mat& mask, int strip) { return cv::countNonZero(mask(cv::Rect(4 * strip, 0, 4, 6))); }

TEST(DetectorSpec, DefaultsAndCanonicalNames) {
  EXPECT_EQ(makeDetector("index:ndvi")->name(), "index:ndvi@0.3");
  EXPECT_EQ(makeDetector("index:MNDVI")->name(), "index:mndvi@0.956");
  EXPECT_EQ(makeDetector("index:vinorm")->name(), "index:vinorm@0.956/0.3");
  EXPECT_EQ(makeDetector("index:exg")->name(), "index:exg@otsu");
  EXPECT_EQ(makeDetector("index:exgr")->name(), "index:exgr@0");
  EXPECT_EQ(makeDetector("index:ndvi@0.25")->name(), "index:ndvi@0.25");
  EXPECT_EQ(makeDetector("index:ndvi@Otsu")->name(), "index:ndvi@otsu");
  EXPECT_EQ(makeDetector("index:vi_norm@0.9")->name(), "index:vinorm@0.9");
  EXPECT_EQ(makeDetector("seed")->name(), "seed@0.429/0.961");
  EXPECT_EQ(makeDetector("seed@0.5/0.97")->name(), "seed@0.5/0.97");
  // Every index of spectral/indices.hpp has a spec.
  for (spectral::IndexKind k : spectral::allIndices())
    EXPECT_NO_THROW(makeDetector("index:" + std::string(spectral::indexName(k)))) << spectral::indexName(k);
}

TEST(DetectorSpec, ParametersDescribeTheMethod) {
  const nlohmann::json p = makeDetector("index:ndvi@0.25")->parameters();
  EXPECT_EQ(p["method"], "index");
  EXPECT_EQ(p["mode"], "fixed");
  EXPECT_DOUBLE_EQ(p["threshold"].get<double>(), 0.25);
  EXPECT_TRUE(p.contains("index_params"));
  EXPECT_EQ(makeDetector("seed")->parameters()["mode"], "seed");
}

TEST(DetectorSpec, FixedThresholdsDetectWhatTheIndexSays) {
  const MultispectralImage img = strips();
  const VegetationDetection d = makeDetector("index:ndvi@0.3")->detect(img);
  ASSERT_EQ(d.mask.type(), CV_8UC1);
  EXPECT_EQ(vegIn(d.mask, 0), 24);
  EXPECT_EQ(vegIn(d.mask, 1), 0);
  EXPECT_EQ(vegIn(d.mask, 2), 0);
  EXPECT_NEAR(d.score.at<float>(0, 0), 160.0 / 200.0, 1e-6);
  EXPECT_DOUBLE_EQ(d.info["threshold"].get<double>(), 0.3);
  // NDVI >= 0.1 also takes the bright strip (0.111) but not the soil (0.048).
  const VegetationDetection low = makeDetector("index:ndvi@0.1")->detect(img);
  EXPECT_EQ(vegIn(low.mask, 1), 24);
  EXPECT_EQ(vegIn(low.mask, 2), 0);
}

TEST(DetectorSpec, ViNormUsesOneThresholdPerBranch) {
  const MultispectralImage img = strips();
  const double brightMndvi = (250.0 - std::log(201.0)) / (250.0 + std::log(201.0));
  // Bright strip takes the MNDVI branch (red 0.78 > 0.3): 0.9585 >= 0.95 -> vegetation; plant and
  // soil take the NDVI branch: 0.8 >= 0.3 yes, 0.048 no.
  const VegetationDetection d = makeDetector("index:vinorm@0.95/0.3")->detect(img);
  EXPECT_NEAR(d.score.at<float>(0, 5), brightMndvi, 1e-5);
  EXPECT_EQ(vegIn(d.mask, 0), 24);
  EXPECT_EQ(vegIn(d.mask, 1), 24);
  EXPECT_EQ(vegIn(d.mask, 2), 0);
  // Raising only the MNDVI-branch threshold above 0.9585 drops the bright strip alone.
  const VegetationDetection e = makeDetector("index:vinorm@0.96/0.3")->detect(img);
  EXPECT_EQ(vegIn(e.mask, 0), 24);
  EXPECT_EQ(vegIn(e.mask, 1), 0);
  // One threshold for both branches (plain IndexDetector): 0.9 takes only the bright strip.
  const VegetationDetection f = makeDetector("index:vinorm@0.9")->detect(img);
  EXPECT_EQ(vegIn(f.mask, 0), 0);
  EXPECT_EQ(vegIn(f.mask, 1), 24);
}

TEST(DetectorSpec, OtsuAndSeedMatchTheIndexDetector) {
  const MultispectralImage img = strips();
  const VegetationDetection o = makeDetector("index:ndvi@otsu")->detect(img);
  const cv::Mat ndvi = spectral::computeIndex(spectral::IndexKind::Ndvi, img);
  EXPECT_DOUBLE_EQ(o.info["threshold"].get<double>(), spectral::otsuThreshold(ndvi));
  EXPECT_EQ(vegIn(o.mask, 0), 24);
  EXPECT_EQ(vegIn(o.mask, 2), 0);
  // Seed rule: plant strip NDVI 0.8, MNDVI (180 - ln 21) / (180 + ln 21) = 0.967 -> seed.
  const VegetationDetection s = makeDetector("seed")->detect(img);
  EXPECT_EQ(vegIn(s.mask, 0), 24);
  EXPECT_EQ(cv::countNonZero(s.mask), 24);
  EXPECT_EQ(cv::countNonZero(makeDetector("seed@0.9/0.9")->detect(img).mask), 0);
}

TEST(DetectorSpec, IndexParamsFromTheConfigApply) {
  // T_expo 0.9: no pixel takes the MNDVI branch, so the bright strip (NDVI 0.11) is lost at N 0.3.
  DetectorConfig c;
  c.indexParams.viNormTexpo = 0.9;
  EXPECT_EQ(vegIn(makeDetector("index:vinorm@0.95/0.3", c)->detect(strips()).mask, 1), 0);
  c.indexParams.viNormTexpo = 2.0;  // invalid
  EXPECT_THROW(makeDetector("index:vinorm", c), Error);
  EXPECT_THROW(makeDetector("index:ndvi", c), Error);
}

TEST(DetectorSpec, BadSpecsNameTheSpecAndListTheGrammar) {
  for (const char* bad : {"ndvi", "index", "index:", "index:foo", "index:ndvi@", "index:ndvi@x",
                          "index:ndvi@0.3/0.2", "seed@0.4", "seed0.4/0.9", "", "spreadin"}) {
    try {
      makeDetector(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.subject(), bad);
      EXPECT_NE(e.problem().find("valid:"), std::string::npos) << e.what();
      EXPECT_NE(e.problem().find("index:NAME@otsu"), std::string::npos) << e.what();
      EXPECT_NE(e.problem().find("vinorm"), std::string::npos) << e.what();
    }
  }
}

TEST(DetectorSpec, ListsParseInOrderAndRejectDuplicatesAndEmptyEntries) {
  const auto ds = makeDetectors("index:ndvi,index:mndvi@otsu,seed");
  ASSERT_EQ(ds.size(), 3u);
  EXPECT_EQ(ds[0]->name(), "index:ndvi@0.3");
  EXPECT_EQ(ds[1]->name(), "index:mndvi@otsu");
  EXPECT_EQ(ds[2]->name(), "seed@0.429/0.961");
  EXPECT_THROW(makeDetectors("index:ndvi,index:ndvi@0.3"), Error);
  EXPECT_THROW(makeDetectors("index:ndvi,,seed"), Error);
  EXPECT_THROW(makeDetectors(""), Error);
  try {
    makeDetectors("index:ndvi,index:bogus");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "index:bogus");
  }
}

TEST(DetectorSpec, SpreadingWithInlineOverrides) {
  EXPECT_EQ(makeDetector("spreading")->name(), "spreading");
  const auto d = makeDetector("spreading@useMndvi=false/spreading.spreadScale=1.8");
  EXPECT_EQ(d->name(), "spreading@useMndvi=false/spreadScale=1.8");
  const nlohmann::json p = d->parameters();
  EXPECT_EQ(p["method"], "spreading");
  EXPECT_FALSE(p["spreading"]["useMndvi"].get<bool>());
  EXPECT_DOUBLE_EQ(p["spreading"]["spreadScale"].get<double>(), 1.8);
  // Overrides sit on top of the configuration's parameters.
  DetectorConfig c;
  c.spreading.tauUp = 0.5;
  EXPECT_DOUBLE_EQ(makeDetector("spreading@useMndvi=false", c)->parameters()["spreading"]["tauUp"].get<double>(), 0.5);
  // Both variants can run side by side (distinct names).
  EXPECT_EQ(makeDetectors("spreading,spreading@useMndvi=false").size(), 2u);
  for (const char* bad : {"spreading@", "spreading@useMndvi", "spreading@noSuchKey=1", "spreading@w1=0.9",
                          "spreading@tauUp=high"}) {
    try {
      makeDetector(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.subject(), bad);
    }
  }
}

TEST(DetectorSpec, MissingBandIsAnErrorFromDetect) {
  MultispectralImage rgb({4, 4}, 255);
  for (Band b : {Band::Red, Band::Green, Band::Blue}) rgb.setBand(b, cv::Mat(4, 4, CV_8U, cv::Scalar(50)));
  EXPECT_THROW(makeDetector("index:ndvi")->detect(rgb), Error);
  EXPECT_THROW(makeDetector("index:vinorm@0.9/0.3")->detect(rgb), Error);
  EXPECT_NO_THROW(makeDetector("index:exgr")->detect(rgb));
}

}  // namespace
}  // namespace sylva::vegetation
