// SpreadingDetector on real data: CWFID (40 images, red + NIR, passive light), with the shipped
// parameter file data/params/spreading_cwfid.json (thresholds chosen and w1, w2 learned on the
// even-numbered half — docs/methods.md —, fixed before this evaluation; no per-image tuning).
//
// The full 40-image floor runs in normal builds. Under AddressSanitizer (3-5x slower) four images
// are used and the detector must not fall behind the fixed NDVI >= 0.3 baseline on them.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <vector>

#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/spectral/threshold.hpp"
#include "sylva/vegetation/spreading_detector.hpp"
#include "shipped_params.hpp"
#include "test_data.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define SYLVA_SPREADING_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SYLVA_SPREADING_SANITIZED 1
#endif
#endif

namespace sylva::vegetation {
namespace {

// The floor for the mean pixel IoU over the 40 images (issue 4: 0.87; issue 11: 0.92 after the
// exposure normalisation).
constexpr double kMeanIouFloor = 0.92;

TEST(SpreadingCwfid, ShippedParametersLoad) {
  const SpreadingParams p = test::cwfidSpreadingParams();
  EXPECT_NO_THROW(p.validate());
  EXPECT_NEAR(p.w1 + p.w2, 1.0, 1e-9);
}

TEST(SpreadingCwfid, MeanPixelIouFloor) {
  SYLVA_REQUIRE_DATA("cwfid");
  const io::Dataset ds = io::openDataset("cwfid:" + test::dataPath("cwfid").string());
  ASSERT_EQ(ds.items.size(), 40u);
  const SpreadingDetector det(test::cwfidSpreadingParams());
  std::vector<std::size_t> which;
#ifdef SYLVA_SPREADING_SANITIZED
  which = {0, 13, 26, 39};
#else
  for (std::size_t i = 0; i < ds.items.size(); ++i) which.push_back(i);
#endif
  // Images in parallel (the detector is const and thread-safe); sums in index order afterwards.
  std::vector<eval::BinaryConfusion> conf(which.size());
  std::vector<double> ndviIou(which.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(which.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const io::DatasetItem& item = ds.items[which[static_cast<std::size_t>(k)]];
      const MultispectralImage img = io::loadItemImage(item);
      const cv::Mat truth = io::loadItemTruth(item, img.size());
      conf[static_cast<std::size_t>(k)] = eval::comparePixels(det.detect(img).mask, truth);
      const cv::Mat ndvi = spectral::computeIndex(spectral::IndexKind::Ndvi, img);
      ndviIou[static_cast<std::size_t>(k)] = eval::comparePixels(spectral::thresholdMask(ndvi, 0.3), truth).iou();
    }
  });
  double sumIou = 0.0, sumNdvi = 0.0;
  eval::BinaryConfusion pooled;
  for (std::size_t k = 0; k < which.size(); ++k) {
    pooled += conf[k];
    sumIou += conf[k].iou();
    sumNdvi += ndviIou[k];
    EXPECT_GT(conf[k].iou(), 0.6) << ds.items[which[k]].id;
  }
  const double n = static_cast<double>(which.size());
  const double mean = sumIou / n;
  RecordProperty("mean_iou", std::to_string(mean));
  RecordProperty("pooled_iou", std::to_string(pooled.iou()));
  EXPECT_GE(mean, sumNdvi / n) << "must not fall behind the fixed NDVI >= 0.3 baseline";
#ifndef SYLVA_SPREADING_SANITIZED
  EXPECT_GE(mean, kMeanIouFloor) << "pooled " << pooled.iou();
#endif
}

}  // namespace
}  // namespace sylva::vegetation
