// The 2D/3D fusion classifier (ch. 4) on simulator scenes: trained on seeds 21-22 and tested on
// seed 23 of all four presets (320 x 240 camera, HDL-64E), per-pixel balanced accuracy inside the
// image of interest, in one run: the depth-only regions of §4.3 (before), the joint depth + colour
// regions (the default), and the two ablations on the joint regions (2D features only, 3D only),
// each beside the ceiling of its regions (every region given its own truth majority).
// Asserted: the joint regions raise the ceiling by >= 10 points and the balanced accuracy by >= 5,
// the classifier lands within 8 points of its ceiling and >= 5 points above 3D alone. The issue's
// bar (>= 0.92, >= 3 points above the better ablation) is reported in docs/methods.md, not asserted
// here (the numbers say whether it holds).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "../io/io_test_util.hpp"
#include "sylva/calibration/rig.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/vegetation/fusion_classifier.hpp"
#include "sylva/vegetation/remission_classifier.hpp"
#include "test_data.hpp"

namespace sylva::vegetation {
namespace {

std::vector<Frame> simFrames(const test::ScratchDir& dir, const std::vector<int>& seeds) {
  std::vector<Frame> frames;
  for (const char* preset : {"forest-trail", "corn-field", "campus", "off-road-tall-grass"})
    for (int seed : seeds) {
      const std::string out = (dir / (std::string(preset) + "_" + std::to_string(seed))).string();
      const std::string cmd =
          test::cliPath().string() + " synth scene --quiet --threads 2 --size 320x240 --seed " +
          std::to_string(seed) + " --preset " + preset + " --out '" + out + "' > /dev/null 2>&1";
      EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
      const io::FrameDataset ds = io::openFrameDataset("sim:" + out);
      Frame f = io::loadFrame(ds, ds.items.at(0));
      calibration::attachRig(f);
      f.id = std::string(preset) + "/" + std::to_string(seed);
      frames.push_back(std::move(f));
    }
  return frames;
}

struct Confusion {
  double tp = 0, fp = 0, fn = 0, tn = 0;
  double balanced() const { return 0.5 * (tp / (tp + fn) + tn / (tn + fp)); }
};

void score(const FusionResult& r, const cv::Mat& truth, Confusion& c) {
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      if (r.known.at<std::uint8_t>(y, x) == 0) continue;
      const bool p = r.mask.at<std::uint8_t>(y, x) != 0, t = truth.at<std::uint8_t>(y, x) != 0;
      (p ? (t ? c.tp : c.fp) : (t ? c.fn : c.tn)) += 1;
    }
}

// The best any region classifier can do on these regions: each region labelled with its own truth
// majority (the ceiling set by segmenting depth alone).
void scoreOracle(const FusionResult& r, const cv::Mat& truth, Confusion& c) {
  std::vector<double> veg(static_cast<std::size_t>(r.regions), 0), all(veg);
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const int l = r.regionLabels.at<int>(y, x);
      if (l < 0) continue;
      all[static_cast<std::size_t>(l)] += 1;
      veg[static_cast<std::size_t>(l)] += truth.at<std::uint8_t>(y, x) != 0 ? 1 : 0;
    }
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const int l = r.regionLabels.at<int>(y, x);
      if (l < 0) continue;
      const bool p = 2 * veg[static_cast<std::size_t>(l)] > all[static_cast<std::size_t>(l)];
      const bool t = truth.at<std::uint8_t>(y, x) != 0;
      (p ? (t ? c.tp : c.fp) : (t ? c.fn : c.tn)) += 1;
    }
}

struct RunScore {
  double balanced = 0, ceiling = 0, pointBalanced = 0;
};

// Per visible point (2 vegetation / 1 other / 0 unknown on both sides): points both label.
void scorePoints(const std::vector<std::uint8_t>& predicted, const std::vector<std::uint8_t>& truth, Confusion& c) {
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == 0 || predicted[i] == 0) continue;
    const bool p = predicted[i] == 2, t = truth[i] == 2;
    (p ? (t ? c.tp : c.fp) : (t ? c.fn : c.tn)) += 1;
  }
}

RunScore trainAndTest(const std::vector<Frame>& train, const std::vector<Frame>& test, const FusionParams& p,
                      const char* name) {
  const FusionClassifier c = FusionClassifier::train(train, p);
  Confusion conf, oracle, points;
  double known = 0, pixels = 0;
  int regions = 0;
  for (const Frame& f : test) {
    const FusionResult r = c.classify(f);
    scorePoints(r.pointLabels, visiblePointTruth(f), points);
    score(r, f.camera()->truth->vegetation, conf);
    scoreOracle(r, f.camera()->truth->vegetation, oracle);
    known += cv::countNonZero(r.known);
    pixels += static_cast<double>(r.known.total());
    regions += r.regions;
    EXPECT_EQ(r.pointLabels.size(), f.scan()->cloud.size());
  }
  std::printf(
      "[ fusion   ] %-34s %4zu training regions, C %g gamma %g (CV %.3f); test: %4d regions, balanced "
      "accuracy %.4f in the IoI (%.1f %% of the pixels); region-majority ceiling %.4f; per visible point %.4f\n",
      name, c.trainingRegions(), c.gridSearch().bestC, c.gridSearch().bestGamma, c.gridSearch().bestScore, regions,
      conf.balanced(), 100 * known / pixels, oracle.balanced(), points.balanced());
  return {conf.balanced(), oracle.balanced(), points.balanced()};
}

TEST(FusionClassifier, SimulatorFusionAgainstItsAblations) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "12 rendered scenes and four grid searches: runs in the Release build";
#endif
  test::ScratchDir dir;
  const std::vector<Frame> train = simFrames(dir, {21, 22});
  const std::vector<Frame> test = simFrames(dir, {23});
  // Before: the depth-only regions of §4.3 at the text's S_min ratio.
  FusionParams depthOnly;
  depthOnly.colourWeight = 0;
  depthOnly.minSizeFraction = 750.0 / 6437.0;
  const RunScore before = trainAndTest(train, test, depthOnly, "depth-only regions, 6 features");
  RunScore after[3];
  const char* names[3] = {"depth + colour regions, 6 features", "depth + colour regions, 2D only",
                          "depth + colour regions, 3D only"};
  const FusionFeatureSet sets[3] = {FusionFeatureSet::All, FusionFeatureSet::TwoD, FusionFeatureSet::ThreeD};
  for (int s = 0; s < 3; ++s) {
    FusionParams p;
    p.features = sets[s];
    after[s] = trainAndTest(train, test, p, names[s]);
  }
  // The laser-remission baseline (Wurm et al. 2009) on the same visible points.
  const RemissionClassifier remission = RemissionClassifier::train(train);
  Confusion remissionPoints;
  for (const Frame& f : test) scorePoints(remission.classify(f), visiblePointTruth(f), remissionPoints);
  std::printf("[ fusion   ] %-34s %4zu training points, C %g gamma %g (CV %.3f); test: per visible point %.4f\n",
              "remission + range (Wurm 2009)", remission.trainingPoints(), remission.gridSearch().bestC,
              remission.gridSearch().bestGamma, remission.gridSearch().bestScore, remissionPoints.balanced());
  EXPECT_GT(remissionPoints.balanced(), 0.5);  // the baseline learns something from remission
  // The joint depth + colour graph lifts the ceiling of the regions well above depth alone.
  EXPECT_GE(after[0].ceiling, before.ceiling + 0.1);
  EXPECT_GE(after[0].balanced, before.balanced + 0.05);
  // The classifier gets near that ceiling, and 3D features alone stay clearly below fusion.
  EXPECT_GE(after[0].balanced, after[0].ceiling - 0.08);
  EXPECT_GE(after[0].balanced, after[2].balanced + 0.05);
}

TEST(FusionClassifier, ParametersAreDocumentedAndValidated) {
  std::ifstream in(std::string(SYLVA_SOURCE_DIR) + "/docs/methods.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string table = FusionParams::table().markdownTable("fusion");
  EXPECT_NE(ss.str().find(table), std::string::npos) << "regenerate with build/bin/sylva_param_tables:\n" << table;
  FusionParams p;
  p.minSizeFraction = 2;
  try {
    p.validate();
    FAIL() << "minSizeFraction 2 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "fusion.minSizeFraction");
  }
  // A frame without a rig names the frame, for fusion and for the remission baseline.
  Frame f;
  f.id = "scene/7";
  try {
    FusionClassifier::train({f});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "scene/7");
  }
  try {
    RemissionClassifier::train({f});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "scene/7");
  }
  RemissionParams rp;
  rp.maxSamplesPerClass = 1;
  try {
    rp.validate();
    FAIL() << "maxSamplesPerClass 1 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "remission.maxSamplesPerClass");
  }
}

}  // namespace
}  // namespace sylva::vegetation
