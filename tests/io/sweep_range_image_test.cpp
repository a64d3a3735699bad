// rangeImageOf: the frame's scan order picks the projection; real RELLIS and KITTI scans fill
// most of their grid, and an unorganised sweep is refused with the file named.
#include <gtest/gtest.h>

#include "frame_test_util.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/io/sweep_range_image.hpp"
#include "test_data.hpp"

namespace sylva::io {
namespace {

TEST(SweepRangeImage, RellisOusterScanIsItsRangeImage) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const FrameDataset ds = openFrameDataset("rellis:" + test::dataPath("rellis3d-example").string());
  const Frame f = loadFrame(ds, ds.items[0], Sensor::Lidar | Sensor::Truth);
  const RangeImage ri = rangeImageOf(*f.scan());
  EXPECT_EQ(ri.range.size(), cv::Size(2048, 64));
  EXPECT_EQ(ri.collisions, 0u);
  // The README: 53364 of 131072 returns are missing.
  EXPECT_EQ(ri.noReturn, 53364u);
  EXPECT_EQ(ri.organised.labels.size(), ri.organised.size());
}

TEST(SweepRangeImage, KittiLaserOrderAndRefusals) {
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  const FrameDataset ds = openFrameDataset("kitti:" + test::dataPath("kitti-object-samples").string());
  const Frame f = loadFrame(ds, ds.items[0], Sensor::Lidar);
  const RangeImage ri = rangeImageOf(*f.scan());
  EXPECT_EQ(ri.range.rows, 64);
  EXPECT_GT(ri.validFraction(), 0.8) << "an HDL-64E scan fills most of its 64 x 2048 grid";
  LidarSweep unknown = *f.scan();
  unknown.order = ScanOrder::Unknown;
  const std::string err = test::errorOf([&] { rangeImageOf(unknown); });
  EXPECT_NE(err.find("velodyne/000000.bin: the sweep's ring / column order is unknown"), std::string::npos) << err;
  LidarSweep ouster = *f.scan();
  ouster.order = ScanOrder::OusterColumnMajor;
  EXPECT_THROW(rangeImageOf(ouster), Error) << "an HDL-64E point count is no 64 x 2048 Ouster scan";
}

TEST(SweepRangeImage, OrganisedCloudKeepsItsCells) {
  LidarSweep s;
  s.order = ScanOrder::Organised;
  s.cloud.grid = {2, 2};
  for (int i = 0; i < 4; ++i) s.cloud.push(static_cast<float>(i + 1), 0, 0);
  s.cloud.valid = {1, 0, 1, 1};
  s.cloud.x[1] = s.cloud.y[1] = s.cloud.z[1] = std::numeric_limits<float>::quiet_NaN();
  const RangeImage ri = rangeImageOf(s);
  EXPECT_FLOAT_EQ(ri.range.at<float>(1, 1), 4.0f);
  EXPECT_EQ(ri.index.at<int>(0, 1), -1);
  EXPECT_EQ(ri.noReturn, 1u);
}

}  // namespace
}  // namespace sylva::io
