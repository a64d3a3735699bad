// The fusion classifier on the RELLIS-3D frame (../shared/data/rellis3d-example: 1920 x 1200
// camera, Ouster OS1-64 scan, the class image as truth through the rellis-vegetation grouping:
// grass, tree, bush; void and sky not counted). Spatial split inside the frame: trained on the
// left half of the image, scored on the right half. Vegetation IoU inside the image of interest
// of the right half, against ExG + Otsu on exactly the same pixels (Otsu's threshold computed on
// those pixels), and against calling every pixel vegetation (the share of vegetation).
#include <gtest/gtest.h>

#include <cstdio>

#include "sylva/calibration/rig.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/spectral/threshold.hpp"
#include "sylva/vegetation/fusion_classifier.hpp"
#include "test_data.hpp"

namespace sylva::vegetation {
namespace {

struct Counts {
  double tp = 0, fp = 0, fn = 0, tn = 0;
  double iou() const { return tp / (tp + fp + fn); }
  double total() const { return tp + fp + fn + tn; }
  double balanced() const { return 0.5 * (tp / (tp + fn) + tn / (tn + fp)); }
};

Counts countOn(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& counted) {
  Counts c;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      if (counted.at<std::uint8_t>(y, x) == 0) continue;
      const bool p = predicted.at<std::uint8_t>(y, x) != 0, t = truth.at<std::uint8_t>(y, x) != 0;
      (p ? (t ? c.tp : c.fp) : (t ? c.fn : c.tn)) += 1;
    }
  return c;
}

TEST(FusionRellis, RightHalfVegetationIouAgainstExgOtsu) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const io::FrameDataset ds = io::openFrameDataset("rellis:" + test::dataPath("rellis3d-example").string());
  ASSERT_FALSE(ds.items.empty());
  Frame f = io::loadFrame(ds, ds.items.front(), Sensor::Camera | Sensor::Lidar | Sensor::Calibration | Sensor::Truth);
  ASSERT_NE(f.camera(), nullptr);
  ASSERT_TRUE(f.camera()->truth && !f.camera()->truth->classes.empty());
  calibration::attachRig(f);
  // Truth: grass / tree / bush = vegetation; ignored ids (void, sky) are not counted.
  const io::LabelGrouping g = io::builtinGrouping("rellis-vegetation");
  const io::GroupedPixels grouped = io::groupPixels(f.camera()->truth->classes, g, 0);
  const cv::Mat veg = grouped.mask, valid = grouped.counted;
  f.cameras.front().truth->vegetation = veg;
  const int half = veg.cols / 2;
  cv::Mat left = valid.clone(), right = valid.clone();
  left.colRange(half, veg.cols).setTo(0);
  right.colRange(0, half).setTo(0);

  const FusionClassifier c = FusionClassifier::train({f}, FusionParams{}, {left});
  const FusionResult r = c.classify(f);
  const cv::Mat counted = right & r.known;
  ASSERT_GT(cv::countNonZero(counted), 100000);
  const Counts fusion = countOn(r.mask, veg, counted);

  const cv::Mat exg = spectral::computeIndex(spectral::IndexKind::ExG, f.camera()->image);
  const double t = spectral::otsuThreshold(exg, counted);
  const cv::Mat exgMask = exg >= t;
  const Counts exgOtsu = countOn(exgMask, veg, counted);
  // "Everything is vegetation" scores the vegetation share of the pixels: the floor to beat.
  const cv::Mat all(veg.size(), CV_8UC1, cv::Scalar(255));
  const Counts everything = countOn(all, veg, counted);
  std::printf("[ fusion   ] RELLIS right half: %d pixels in the IoI (%.1f %% vegetation); vegetation IoU / balanced "
              "accuracy: fusion %.4f / %.4f (%zu training regions), ExG + Otsu %.4f / %.4f (threshold %.4f), "
              "all-vegetation %.4f / 0.5\n",
              cv::countNonZero(counted), 100 * (everything.tp) / everything.total(), fusion.iou(), fusion.balanced(),
              c.trainingRegions(), exgOtsu.iou(), exgOtsu.balanced(), t, everything.iou());
  // Fusion, trained on the other half of the frame, beats the colour index on the same pixels on
  // both measures, and beats any constant answer on balanced accuracy (IoU does not separate it
  // from "all vegetation" here: most of the scored pixels are vegetation).
  EXPECT_GT(fusion.iou(), exgOtsu.iou());
  EXPECT_GT(fusion.balanced(), exgOtsu.balanced());
  EXPECT_GT(fusion.balanced(), 0.6);
}

}  // namespace
}  // namespace sylva::vegetation
