// weednet:<dir> (io/weednet_dataset.hpp): the real weedNet subset in ../shared/data/weednet-rgb is
// found whole (26 images, crop and weed kinds, RGB layout), its labels are read as plant = label > 0
// the right way round — checked through physics: plants are greener than the background, so the
// excess-green chromaticity 2g − r − b is higher on truth-plant pixels — and bad folders are errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sylva/core/error.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/io/weednet_dataset.hpp"
#include "test_data.hpp"

namespace sylva::io {
namespace {

TEST(WeednetDataset, RealSubsetLoadsWithPlantTruth) {
  SYLVA_REQUIRE_DATA("weednet-rgb");
  const Dataset ds = openDataset("weednet:" + test::dataPath("weednet-rgb").string());
  EXPECT_EQ(ds.kind, "weednet");
  ASSERT_EQ(ds.items.size(), 26u);
  EXPECT_EQ(ds.items.front().id, "crop_0000");
  EXPECT_EQ(ds.items[13].id, "weed_0000");
  for (const DatasetItem& item : {ds.items.front(), ds.items.back()}) {
    const MultispectralImage img = loadItemImage(item);
    EXPECT_EQ(img.size(), cv::Size(640, 480));
    ASSERT_TRUE(img.has(Band::Red) && img.has(Band::Green) && img.has(Band::Blue));
    EXPECT_FALSE(img.has(Band::Nir));
    const cv::Mat truth = loadItemTruth(item, img.size());
    const int plant = cv::countNonZero(truth);
    ASSERT_GT(plant, 0) << item.id;
    ASSERT_LT(plant, truth.rows * truth.cols) << item.id;
    double exg[2] = {0, 0};
    long n[2] = {0, 0};
    for (int y = 0; y < img.rows(); ++y)
      for (int x = 0; x < img.cols(); ++x) {
        const float r = img.band(Band::Red).at<float>(y, x), g = img.band(Band::Green).at<float>(y, x),
                    b = img.band(Band::Blue).at<float>(y, x);
        if (r + g + b <= 0) continue;
        const int k = truth.at<unsigned char>(y, x) ? 1 : 0;
        exg[k] += (2 * g - r - b) / (r + g + b);
        ++n[k];
      }
    EXPECT_GT(exg[1] / static_cast<double>(n[1]), exg[0] / static_cast<double>(n[0]) + 0.05) << item.id;
  }
}

TEST(WeednetDataset, BadFoldersAreErrors) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sylva_weednet_test";
  std::filesystem::remove_all(dir);
  EXPECT_THROW(openDataset("weednet:" + dir.string()), Error);  // missing
  std::filesystem::create_directories(dir);
  EXPECT_THROW(openWeednet(dir), Error);  // no images/
  std::filesystem::create_directories(dir / "images");
  std::ofstream(dir / "images" / "notes.txt") << "x";
  EXPECT_THROW(openWeednet(dir), Error);  // no NNNN_rgb_<kind>.png
  EXPECT_THROW(openDataset("weednet:"), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sylva::io
