// Robustness of the spreading detector on re-lit real CWFID frames (issue 11): under-exposure,
// over-exposure, shadow and shining versions (synth::relight, the model of `sylva relight`) of
// frames of the odd-numbered half of CWFID (the shipped parameters were learned on the even half),
// at `sylva relight`'s default strengths (under 0.25, over 2.5, shadow 0.9, shining 1) with seeds
// of its own, and at the stronger held-out set (second test). Floors at the defaults: the
// issue's 0.80 in every group (measured on these 3 frames x 2 seeds: 0.90 / 0.83 / 0.86 / 0.82;
// before the clipping and shadow work over-exposure and shadow were 0.73 / 0.77).
// Per group: spreading's mean pixel IoU >= the group floor and >= NDVI >= 0.3 on the same frames.
// The normal-light floor over all 40 images is SpreadingCwfid.MeanPixelIouFloor.
//
// Named CwfidRelit* so the sanitizer pass of .ci/run excludes it (three frames, two seeds each; 24 detector runs).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/spectral/threshold.hpp"
#include "sylva/synth/relight.hpp"
#include "sylva/vegetation/spreading_detector.hpp"
#include "test_data.hpp"

namespace sylva::vegetation {
namespace {

struct GroupScore {
  double spreading = 0, ndvi = 0;
};

using Relight = std::function<MultispectralImage(const MultispectralImage&, std::uint64_t seed)>;

// Mean IoU over the odd-half frames listed, each re-lit with two seeds.
GroupScore scoreGroup(const io::Dataset& ds, const std::vector<std::size_t>& which, const Relight& relight,
                      const SpreadingDetector& det) {
  const int n = static_cast<int>(which.size()) * 2;
  std::vector<double> sp(static_cast<std::size_t>(n)), nd(static_cast<std::size_t>(n));
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const io::DatasetItem& item = ds.items[which[static_cast<std::size_t>(k / 2)]];
      const MultispectralImage img = io::loadItemImage(item);
      const cv::Mat truth = io::loadItemTruth(item, img.size());
      const MultispectralImage lit = relight(img, 101 + static_cast<std::uint64_t>(k));
      sp[static_cast<std::size_t>(k)] = eval::comparePixels(det.detect(lit).mask, truth).iou();
      const cv::Mat ndvi = spectral::computeIndex(spectral::IndexKind::Ndvi, lit);
      nd[static_cast<std::size_t>(k)] = eval::comparePixels(spectral::thresholdMask(ndvi, 0.3), truth).iou();
    }
  });
  GroupScore g;
  for (int k = 0; k < n; ++k) {
    g.spreading += sp[static_cast<std::size_t>(k)] / n;
    g.ndvi += nd[static_cast<std::size_t>(k)] / n;
  }
  return g;
}

// One effect of synth::relight at one strength.
Relight relitBy(synth::RelightEffect e, double strength) {
  return [e, strength](const MultispectralImage& m, std::uint64_t seed) {
    synth::RelightParams rp;
    rp.setStrength(e, strength);
    return synth::relight(m, e, rp, seed).image;
  };
}

struct Group {
  std::string name;
  double floor;
  Relight relight;
};

// Every group on three frames of the odd (held-out) half: spreading with the shipped CWFID file
// >= the group's floor and >= NDVI >= 0.3 on the same frames.
void expectGroups(const std::vector<Group>& groups, const io::Dataset& ds) {
  const std::vector<std::size_t> which = {1, 15, 29};
  const SpreadingDetector det(loadSpreadingParams(test::sourceDir() / "data/params/spreading_cwfid.json"));
  for (const Group& g : groups) {
    const GroupScore s = scoreGroup(ds, which, g.relight, det);
    ::testing::Test::RecordProperty(g.name + "_spreading", std::to_string(s.spreading));
    ::testing::Test::RecordProperty(g.name + "_ndvi", std::to_string(s.ndvi));
    EXPECT_GE(s.spreading, g.floor) << g.name;
    EXPECT_GE(s.spreading, s.ndvi) << g.name << ": must not fall behind NDVI >= 0.3";
  }
}

TEST(CwfidRelit, SpreadingHoldsItsFloorAndBeatsNdviInEveryGroup) {
  SYLVA_REQUIRE_DATA("cwfid");
  const io::Dataset ds = io::openDataset("cwfid:" + test::dataPath("cwfid").string());
  ASSERT_EQ(ds.items.size(), 40u);
  const std::vector<Group> groups = {
      {"under-exposure", 0.80, relitBy(synth::RelightEffect::Under, 0.25)},
      {"over-exposure", 0.80, relitBy(synth::RelightEffect::Over, 2.5)},
      {"shining", 0.80, relitBy(synth::RelightEffect::Shining, 1.0)},
      {"shadow", 0.80, relitBy(synth::RelightEffect::Shadow, 0.9)},
  };
  expectGroups(groups, ds);
}

// Strong re-lighting at strengths the method was not developed on (development: over 3, shadow
// 0.95, shining 1.5 on the even half; docs/methods.md "Clipped bands, shadows and sun patches"):
// over-exposure 3.5 (the plants' NIR clips on ~95 % of their pixels), full-umbra shadow 1 and two
// extra suns, the same three odd-half frames, two seeds each. The 0.80 is not met there
// (20-image held-out study: 0.606 / 0.755 / 0.814; these frames: 0.50 / 0.77 / 0.81), so the floors
// are regression floors above the detector before the clipping and shadow work (study: 0.406 /
// 0.689 / 0.751): 0.45 / 0.72 / 0.78, and spreading >= NDVI >= 0.3 (0.15 / 0.19 / 0.69 here).
TEST(CwfidRelit, StrongHeldOutStrengthsKeepTheirFloorsAndBeatNdvi) {
  SYLVA_REQUIRE_DATA("cwfid");
  const io::Dataset ds = io::openDataset("cwfid:" + test::dataPath("cwfid").string());
  ASSERT_EQ(ds.items.size(), 40u);
  const std::vector<Group> groups = {
      {"over-exposure_3.5", 0.45, relitBy(synth::RelightEffect::Over, 3.5)},
      {"shadow_1", 0.72, relitBy(synth::RelightEffect::Shadow, 1.0)},
      {"shining_2", 0.78, relitBy(synth::RelightEffect::Shining, 2.0)},
  };
  expectGroups(groups, ds);
}

}  // namespace
}  // namespace sylva::vegetation
