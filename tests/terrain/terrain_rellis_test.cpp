// The ch. 9 terrain classifier on the RELLIS-3D frame (1920 x 1200 camera + Ouster OS1-64, class
// image truth through rellis-terrain: person, building / fence / barrier, sky, grass / tree / bush,
// asphalt / concrete; RELLIS has no trunk class). Spatial split inside the frame: trained on the
// left half of the image, scored per pixel on the right half. Printed per class (the RELLIS-3D
// paper's HRNet image IoUs are quoted in docs/benchmarks.md for context); asserted: the sky is found
// (recall > 0.4; the all-vegetation guess finds none) and a pixel called vegetation is vegetation
// more often than the share of vegetation (85 % of the counted right-half pixels) — floors that
// fail if regions, features or the learner break, not a claim of quality.
#include <gtest/gtest.h>

#include <cstdio>

#include "sylva/calibration/rig.hpp"
#include "sylva/eval/multiclass_metrics.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/terrain/terrain_classifier.hpp"
#include "test_data.hpp"

namespace sylva::terrain {
namespace {

TEST(TerrainRellis, RightHalfPerClassAfterTrainingOnTheLeftHalf) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const io::FrameDataset ds = io::openFrameDataset("rellis:" + test::dataPath("rellis3d-example").string());
  ASSERT_FALSE(ds.items.empty());
  Frame f = io::loadFrame(ds, ds.items.front(), Sensor::Camera | Sensor::Lidar | Sensor::Calibration | Sensor::Truth);
  calibration::attachRig(f);
  const io::LabelGrouping g = io::builtinGrouping("rellis-terrain");
  cv::Mat ids;
  f.camera()->truth->classes.convertTo(ids, CV_32S);
  cv::Mat cls(ids.size(), CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x) {
      const int c = g.classOf(static_cast<std::uint32_t>(ids.at<int>(y, x)));
      if (c >= 0) cls.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(c);
    }
  const int half = cls.cols / 2;
  TerrainTruth left;
  left.pixelClasses = cls.clone();
  left.pixelClasses.colRange(half, cls.cols).setTo(255);
  TerrainParams p;
  p.learner = TerrainLearner::MultiClass;
  p.grid.log2C = {1, 9, 4};
  p.grid.log2Gamma = {-5, -1, 2};
  const TerrainClassifier m = TerrainClassifier::train({f}, {left}, p);
  const TerrainResult r = m.classify(f);
  eval::MulticlassConfusion c(terrainClassNames());
  for (int y = 0; y < cls.rows; ++y)
    for (int x = half; x < cls.cols; ++x) {
      const int t = cls.at<std::uint8_t>(y, x), q = r.classes.at<std::uint8_t>(y, x);
      if (t < 7 && q < 7) c.add(t, q);
    }
  for (int k = 0; k < c.classCount(); ++k)
    std::printf("rellis right half %-14s precision %.3f recall %.3f iou %.3f support %llu\n",
                c.classNames()[static_cast<std::size_t>(k)].c_str(), c.precision(k), c.recall(k), c.iou(k),
                static_cast<unsigned long long>(c.truthCount(k)));
  const double vegShare = static_cast<double>(c.truthCount(4)) / static_cast<double>(c.total());
  std::printf("rellis right half overall accuracy %.3f (all-vegetation %.3f), balanced accuracy %.3f\n",
              c.overallAccuracy(), vegShare, c.balancedAccuracy());
  EXPECT_GT(c.recall(3), 0.4);
  EXPECT_GT(c.precision(4), vegShare + 0.03);
}

}  // namespace
}  // namespace sylva::terrain
