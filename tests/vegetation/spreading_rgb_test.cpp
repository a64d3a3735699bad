// RGB-only spreading (issue 11 part 3): the learned colour index (Fisher LDA of r, g and the
// relative brightness) separates two constructed colour classes, does not change under a global
// gain, and the shipped data/params/spreading_rgb.json — learned on the even-position half of
// weednet-rgb — reaches mean IoU >= 0.80 on the odd half, at least 0.05 above ExG − ExR >= 0
// (Meyer & Camargo Neto 2008) on the same images.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>

#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/spectral/threshold.hpp"
#include "sylva/vegetation/spreading_colour_index.hpp"
#include "sylva/io/labelled_images.hpp"
#include "sylva/vegetation/spreading_detector.hpp"
#include "test_data.hpp"

namespace sylva::vegetation {
namespace {

namespace fs = std::filesystem;

// Left half "plant" (green, noisy), right half "soil" (brown, noisy), 8-bit BGR; truth 255 left.
void writeTwoClassItem(const fs::path& dir, const std::string& id, std::uint64_t seed, io::DatasetItem& item) {
  cv::RNG rng(seed);
  cv::Mat bgr(40, 60, CV_8UC3), truth(40, 60, CV_8U, cv::Scalar(0));
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const bool plant = x < 30;
      const double r = plant ? 60 : 120, g = plant ? 140 : 90, b = plant ? 50 : 60;
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(b + rng.gaussian(8)),
                                          cv::saturate_cast<uchar>(g + rng.gaussian(8)),
                                          cv::saturate_cast<uchar>(r + rng.gaussian(8)));
      if (plant) truth.at<uchar>(y, x) = 255;
    }
  cv::imwrite((dir / (id + ".png")).string(), bgr);
  cv::imwrite((dir / (id + "_truth.png")).string(), truth);
  item.id = id;
  item.layout = "rgb";
  item.files = {dir / (id + ".png")};
  item.truth = dir / (id + "_truth.png");
  item.truthEncoding = io::TruthEncoding::VegIs255;
}

TEST(SpreadingColourIndex, LearnedIndexSeparatesTwoColourClassesAndIgnoresGain) {
  const fs::path dir = fs::temp_directory_path() / "sylva_colour_index_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<io::DatasetItem> items(2);
  writeTwoClassItem(dir, "a", 1, items[0]);
  writeTwoClassItem(dir, "b", 2, items[1]);
  const ColourIndexLearningResult r = learnColourIndex(io::labelledImages(items), 1);
  EXPECT_EQ(r.plantSamples, 2u * 40u * 30u);
  EXPECT_EQ(r.backgroundSamples, 2u * 40u * 30u);
  const MultispectralImage img = io::loadItemImage(items[0]);
  const cv::Mat truth = io::loadItemTruth(items[0], img.size());
  const cv::Mat index = colourIndex(img, r.weights);
  EXPECT_GE(eval::comparePixels(spectral::thresholdMask(index, 0.0), truth).iou(), 0.99);
  // A global gain changes neither the chromaticities nor S / S_med.
  MultispectralImage dark(img.size(), img.sourceMax());
  for (Band b : img.bands()) dark.setBand(b, img.band(b) * 0.3);
  EXPECT_LE(cv::norm(colourIndex(dark, r.weights), index, cv::NORM_INF), 1e-4);
  // Error paths: no items, an item without truth.
  EXPECT_THROW(learnColourIndex({}), Error);
  io::DatasetItem noTruth = items[0];
  noTruth.truth.clear();
  EXPECT_THROW(learnColourIndex(io::labelledImages({noTruth})), Error);
  fs::remove_all(dir);
}

TEST(SpreadingRgbWeednet, HeldOutHalfBeatsExgExrByFivePoints) {
  SYLVA_REQUIRE_DATA("weednet-rgb");
  const io::Dataset ds = io::openDataset("weednet:" + test::dataPath("weednet-rgb").string());
  ASSERT_EQ(ds.items.size(), 26u);
  const SpreadingParams p = loadSpreadingParams(test::sourceDir() / "data/params/spreading_rgb.json");
  ASSERT_TRUE(p.rgbColourIndex);
  const SpreadingDetector det(p);
  std::vector<std::size_t> odd;
  for (std::size_t i = 1; i < ds.items.size(); i += 2) odd.push_back(i);
  std::vector<double> sp(odd.size()), exgr(odd.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(odd.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const io::DatasetItem& item = ds.items[odd[static_cast<std::size_t>(k)]];
      const MultispectralImage img = io::loadItemImage(item);
      const cv::Mat truth = io::loadItemTruth(item, img.size());
      const SpreadingResult r = det.detect(img);
      EXPECT_TRUE(r.rgbOnly);
      sp[static_cast<std::size_t>(k)] = eval::comparePixels(r.mask, truth).iou();
      const cv::Mat index = spectral::computeIndex(spectral::IndexKind::ExGR, img);
      exgr[static_cast<std::size_t>(k)] = eval::comparePixels(spectral::thresholdMask(index, 0.0), truth).iou();
    }
  });
  double meanSp = 0, meanExgr = 0;
  for (std::size_t k = 0; k < odd.size(); ++k) {
    meanSp += sp[k] / static_cast<double>(odd.size());
    meanExgr += exgr[k] / static_cast<double>(odd.size());
  }
  RecordProperty("spreading_mean_iou", std::to_string(meanSp));
  RecordProperty("exgr_mean_iou", std::to_string(meanExgr));
  EXPECT_GE(meanSp, 0.80);
  EXPECT_GE(meanSp, meanExgr + 0.05);
}

}  // namespace
}  // namespace sylva::vegetation
