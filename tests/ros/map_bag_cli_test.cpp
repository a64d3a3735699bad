// `sylva map --bag`: the RELLIS-3D scan's map as one grid_map_msgs/GridMap message; read back with
// librosbag, its geometry, layout and every layer's values equal the TIFFs the same run wrote
// (cell (i, j) = TIFF row i, column j; NaN where the TIFF has NaN). Bad --topic: one error line,
// nothing written.
#include <gtest/gtest.h>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "../cli/cli_support.hpp"
#include "sylva_ros/grid_map_message.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using MapBagCli = CliTest;

TEST_F(MapBagCli, GridMapMessageHoldsTheLayersOfTheTiffs) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const fs::path d = dataPath("rellis3d-example");
  const CliResult r = run({"map", "--cloud", (d / "000104.bin").string(), "--labels", (d / "000104.label").string(), "--grouping",
                           "rellis-structure", "--frame-id", "os1_lidar", "--stamp", "1581624663.149", "--out", path("m"),
                           "--bag", path("map.bag"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(path("map.bag.partial")));
  rosbag::Bag bag(path("map.bag"), rosbag::bagmode::Read);
  rosbag::View view(bag);
  ASSERT_EQ(view.size(), 1u);
  const rosbag::View::iterator first = view.begin();
  const rosbag::MessageInstance mi = *first;
  EXPECT_EQ(mi.getTopic(), "/sylva/grid_map");
  EXPECT_EQ(mi.getDataType(), "grid_map_msgs/GridMap");
  EXPECT_EQ(mi.getMD5Sum(), ros1::kGridMapPublishedMd5);
  const auto m = mi.instantiate<ros1::GridMapMessage>();
  ASSERT_TRUE(m);
  EXPECT_EQ(ros1::toStd(m->info.header.frame_id), "os1_lidar");
  EXPECT_NEAR(m->info.header.stamp.toSec(), 1581624663.149, 1e-6);
  EXPECT_DOUBLE_EQ(m->info.resolution, 0.2);
  EXPECT_DOUBLE_EQ(m->info.length_x, 40.0);
  EXPECT_DOUBLE_EQ(m->info.length_y, 40.0);
  const mapping::GridMap map = ros1::fromGridMapMessage(*m);
  ASSERT_EQ(map.layers().size(), 6u);
  for (const std::string& name : map.layers()) {
    const cv::Mat tiff = cv::imread(path("m/" + name + ".tiff"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(tiff.size(), cv::Size(200, 200)) << name;
    int mismatches = 0;
    for (int i = 0; i < 200; ++i)
      for (int j = 0; j < 200; ++j) {
        const float a = map.layer(name)(i, j), b = tiff.at<float>(i, j);
        if (!(a == b || (std::isnan(a) && std::isnan(b)))) ++mismatches;
      }
    EXPECT_EQ(mismatches, 0) << name;
  }
  const nlohmann::json rep = readJson(dir() / "m" / "report.json");
  EXPECT_NE(rep.dump().find("grid_map_bag"), std::string::npos);
}

TEST_F(MapBagCli, BadTopicIsOneErrorLineAndNothingWritten) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const CliResult r = run({"map", "--cloud", (dataPath("rellis3d-example") / "000104.bin").string(), "--out", path("m"), "--bag",
                           path("map.bag"), "--topic", "no_slash"});
  EXPECT_NE(r.code, 0);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("--topic"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("map.bag")));
  EXPECT_TRUE(!fs::exists(path("m")) || fs::is_empty(path("m")));
}

}  // namespace
}  // namespace sylva::test
