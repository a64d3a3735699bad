// grid_map_msgs/GridMap without the grid_map_msgs package: MD5 against RFC 1321's test suite; the
// genmsg md5 of our definition texts against Debian's generated std_msgs / geometry_msgs headers
// and against grid_map_msgs/GridMap's published md5; the full definition's shape; a map written
// into a bag through rosbag and read back with rosbag::View (connection type, md5, definition,
// fields, layout and every value, NaN included); bad messages rejected by name.
#include <gtest/gtest.h>

#include <rosbag/view.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva_ros/bag_file.hpp"
#include "sylva_ros/grid_map_message.hpp"
#include "sylva_ros/md5.hpp"
#include "sylva_ros/message_definition.hpp"
#include "sylva_ros/ros_messages.hpp"

namespace sylva::ros1 {
namespace {

namespace fs = std::filesystem;

TEST(Md5, Rfc1321TestSuite) {
  EXPECT_EQ(md5Hex(""), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(md5Hex("a"), "0cc175b9c0f1b6a831c399e269772661");
  EXPECT_EQ(md5Hex("abc"), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(md5Hex("message digest"), "f96b697d7cb7938d525a2f31aaf161d0");
  EXPECT_EQ(md5Hex("abcdefghijklmnopqrstuvwxyz"), "c3fcd3d76192e4007dfb496cca67e13b");
  EXPECT_EQ(md5Hex("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"), "d174ab98d277d9f5a5611c2c9f419d9f");
  EXPECT_EQ(md5Hex("12345678901234567890123456789012345678901234567890123456789012345678901234567890"),
            "57edf4a22be3c955ac49da2e2107b67a");
  EXPECT_EQ(md5Hex(std::string(1000000, 'a')), "7707d6ae4e027c70eea2a935c2296f21");
}

// Our definition texts give the md5s that Debian's genmsg-generated headers carry.
TEST(GenmsgMd5, MatchesDebiansGeneratedMessages) {
  using ros::message_traits::MD5Sum;
  EXPECT_EQ(genmsgMd5("std_msgs/Header"), MD5Sum<msg::Header>::value());
  EXPECT_EQ(genmsgMd5("geometry_msgs/Point"), MD5Sum<msg::Point>::value());
  EXPECT_EQ(genmsgMd5("geometry_msgs/Quaternion"), MD5Sum<msg::Quaternion>::value());
  EXPECT_EQ(genmsgMd5("geometry_msgs/Pose"), MD5Sum<msg::Pose>::value());
  EXPECT_EQ(genmsgMd5("std_msgs/MultiArrayDimension"), MD5Sum<msg::MultiArrayDimension>::value());
  EXPECT_EQ(genmsgMd5("std_msgs/MultiArrayLayout"), MD5Sum<msg::MultiArrayLayout>::value());
  EXPECT_EQ(genmsgMd5("std_msgs/Float32MultiArray"), MD5Sum<msg::Float32MultiArray>::value());
}

TEST(GenmsgMd5, GridMapHasThePublishedMd5) {
  EXPECT_EQ(genmsgMd5("grid_map_msgs/GridMap"), std::string(kGridMapPublishedMd5));
  EXPECT_EQ(std::string(ros::message_traits::MD5Sum<GridMapMessage>::value()), kGridMapPublishedMd5);
  EXPECT_EQ(std::string(ros::message_traits::DataType<GridMapMessage>::value()), "grid_map_msgs/GridMap");
}

// genmsg's rule spelled out: builtin fields as written, message fields as "<md5> name" without
// array brackets, constants first, no trailing newline.
TEST(GenmsgMd5, TextFollowsGenmsgsRule) {
  EXPECT_EQ(genmsgMd5Text("std_msgs/MultiArrayLayout"),
            genmsgMd5("std_msgs/MultiArrayDimension") + " dim\nuint32 data_offset");
  EXPECT_EQ(genmsgMd5Text("grid_map_msgs/GridMap"),
            genmsgMd5("grid_map_msgs/GridMapInfo") + " info\nstring[] layers\nstring[] basic_layers\n" +
                genmsgMd5("std_msgs/Float32MultiArray") + " data\nuint16 outer_start_index\nuint16 inner_start_index");
  MessageDefinitions defs = {{"a/B", "# comment only\n  int32 X=3 # trailing\nfloat64[4] v\nHeader header\n"},
                             {"std_msgs/Header", knownDefinitions().at("std_msgs/Header")}};
  EXPECT_EQ(genmsgMd5Text("a/B", defs), "int32 X=3\nfloat64[4] v\n" + genmsgMd5("std_msgs/Header") + " header");
}

TEST(GenmsgMd5, CommentsDoNotMatterFieldsDo) {
  MessageDefinitions defs = knownDefinitions();
  defs["std_msgs/MultiArrayDimension"] = "string label\nuint32 size\n\n# another comment\nuint32 stride   \n";
  EXPECT_EQ(genmsgMd5("grid_map_msgs/GridMap", defs), kGridMapPublishedMd5);
  defs["std_msgs/MultiArrayDimension"] = "string label\nuint32 size\nuint64 stride\n";
  EXPECT_NE(genmsgMd5("grid_map_msgs/GridMap", defs), kGridMapPublishedMd5);
}

TEST(GenmsgMd5, MissingTypesMalformedLinesAndCyclesAreErrors) {
  MessageDefinitions defs = {{"a/A", "B b\n"}, {"a/B", "A a\n"}, {"a/C", "Missing m\n"}, {"a/D", "int32\n"}};
  EXPECT_THROW(genmsgMd5("a/A", defs), Error);
  EXPECT_THROW(fullDefinition("a/A", defs), Error);
  try {
    genmsgMd5("a/C", defs);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "a/Missing");
  }
  EXPECT_THROW(genmsgMd5("a/D", defs), Error);
  EXPECT_THROW(genmsgMd5("x/Unknown"), Error);
}

TEST(FullDefinition, EmbedsEveryDependencyOnceAfterTheTopLevelText) {
  const std::string full = fullDefinition("grid_map_msgs/GridMap");
  EXPECT_EQ(full.rfind(knownDefinitions().at("grid_map_msgs/GridMap"), 0), 0u);
  EXPECT_NE(full.back(), '\n');
  const std::string sep = std::string(80, '=') + "\nMSG: ";
  for (const char* dep : {"grid_map_msgs/GridMapInfo", "std_msgs/Header", "geometry_msgs/Pose", "geometry_msgs/Point",
                          "geometry_msgs/Quaternion", "std_msgs/Float32MultiArray", "std_msgs/MultiArrayLayout",
                          "std_msgs/MultiArrayDimension"}) {
    const std::string marker = sep + dep + "\n";
    const auto at = full.find(marker);
    ASSERT_NE(at, std::string::npos) << dep;
    EXPECT_EQ(full.find(marker, at + 1), std::string::npos) << dep << " twice";
  }
  std::size_t blocks = 0;
  for (auto at = full.find(sep); at != std::string::npos; at = full.find(sep, at + 1)) ++blocks;
  EXPECT_EQ(blocks, 8u);
}

mapping::GridMap patternMap() {
  mapping::GridGeometry g;
  g.resolution = 0.5;
  g.lengthX = 2.0;  // 4 rows
  g.lengthY = 1.5;  // 3 cols
  g.centreX = 10.0;
  g.centreY = -2.0;
  g.frameId = "odom";
  mapping::GridMap map(g);
  Eigen::MatrixXf& e = map.add("elevation");
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) e(i, j) = static_cast<float>(10 * i + j);
  e(2, 1) = std::numeric_limits<float>::quiet_NaN();
  map.add("points", 7.0f);
  return map;
}

TEST(GridMapMessage, LayoutIsGridMapsColumnMajor) {
  const mapping::GridMap map = patternMap();
  const GridMapMessage m = toGridMapMessage(map, ros::Time(12, 34));
  EXPECT_EQ(toStd(m.info.header.frame_id), "odom");
  EXPECT_EQ(m.info.header.stamp, ros::Time(12, 34));
  EXPECT_DOUBLE_EQ(m.info.resolution, 0.5);
  EXPECT_DOUBLE_EQ(m.info.length_x, 2.0);
  EXPECT_DOUBLE_EQ(m.info.length_y, 1.5);
  EXPECT_DOUBLE_EQ(m.info.pose.position.x, 10.0);
  EXPECT_DOUBLE_EQ(m.info.pose.position.y, -2.0);
  EXPECT_DOUBLE_EQ(m.info.pose.orientation.w, 1.0);
  ASSERT_EQ(m.layers.size(), 2u);
  EXPECT_EQ(toStd(m.layers[0]), "elevation");
  EXPECT_EQ(toStd(m.layers[1]), "points");
  ASSERT_EQ(m.data.size(), 2u);
  const auto& a = m.data[0];
  ASSERT_EQ(a.layout.dim.size(), 2u);
  EXPECT_EQ(a.layout.dim[0].label, "column_index");
  EXPECT_EQ(a.layout.dim[0].size, 3u);
  EXPECT_EQ(a.layout.dim[0].stride, 12u);
  EXPECT_EQ(a.layout.dim[1].label, "row_index");
  EXPECT_EQ(a.layout.dim[1].size, 4u);
  EXPECT_EQ(a.layout.dim[1].stride, 4u);
  ASSERT_EQ(a.data.size(), 12u);
  // Column-major: element (i, j) at j * rows + i.
  EXPECT_EQ(a.data[0 * 4 + 3], 30.0f);
  EXPECT_EQ(a.data[2 * 4 + 1], 12.0f);
  EXPECT_TRUE(std::isnan(a.data[1 * 4 + 2]));
}

class GridMapBag : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sylva_gridmap_bag_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(GridMapBag, RoundTripThroughRosbag) {
  const mapping::GridMap map = patternMap();
  const fs::path bagPath = dir_ / "map.bag";
  writeBagAtomically(bagPath, [&](rosbag::Bag& bag) { bag.write("/sylva/grid_map", ros::Time(5), toGridMapMessage(map, ros::Time(5))); });
  ASSERT_TRUE(fs::exists(bagPath));
  EXPECT_FALSE(fs::exists(bagPath.string() + ".partial"));

  rosbag::Bag bag(bagPath.string(), rosbag::bagmode::Read);
  rosbag::View view(bag);
  ASSERT_EQ(view.size(), 1u);
  const rosbag::View::iterator first = view.begin();  // *begin() refers into the iterator: keep it
  const rosbag::MessageInstance mi = *first;
  EXPECT_EQ(mi.getTopic(), "/sylva/grid_map");
  EXPECT_EQ(mi.getDataType(), "grid_map_msgs/GridMap");
  EXPECT_EQ(mi.getMD5Sum(), kGridMapPublishedMd5);
  EXPECT_EQ(mi.getMessageDefinition(), fullDefinition("grid_map_msgs/GridMap"));
  const auto back = mi.instantiate<GridMapMessage>();
  ASSERT_TRUE(back);
  const mapping::GridMap read = fromGridMapMessage(*back);
  EXPECT_EQ(read.geometry().rows(), 4);
  EXPECT_EQ(read.geometry().cols(), 3);
  EXPECT_EQ(read.geometry().frameId, "odom");
  EXPECT_DOUBLE_EQ(read.geometry().centreX, 10.0);
  ASSERT_EQ(read.layers(), map.layers());
  for (const std::string& name : map.layers())
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 3; ++j) {
        const float want = map.layer(name)(i, j), got = read.layer(name)(i, j);
        if (std::isnan(want))
          EXPECT_TRUE(std::isnan(got)) << name << " " << i << "," << j;
        else
          EXPECT_EQ(got, want) << name << " " << i << "," << j;
      }
  // Serialised size: info (header 4 + 8 + 4 + 4 chars, 3 float64, pose 7 float64), 2 layer names,
  // no basic layers, 2 arrays (2 dims each + offset + 12 floats), 2 uint16.
  const std::size_t header = 4 + 8 + 4 + 4;
  const std::size_t info = header + 3 * 8 + 7 * 8;
  const std::size_t layers = 4 + (4 + 9) + (4 + 6);
  const std::size_t dims = (4 + 12 + 4 + 4) + (4 + 9 + 4 + 4);
  const std::size_t array = 4 + dims + 4 + 4 + 12 * 4;
  EXPECT_EQ(mi.size(), info + layers + 4 + 4 + 2 * array + 2 + 2);
}

TEST_F(GridMapBag, FailedFillLeavesNoFile) {
  const fs::path bagPath = dir_ / "fail.bag";
  EXPECT_THROW(writeBagAtomically(bagPath, [](rosbag::Bag&) { throw Error("x", "fail on purpose"); }), Error);
  EXPECT_FALSE(fs::exists(bagPath));
  EXPECT_FALSE(fs::exists(bagPath.string() + ".partial"));
  EXPECT_THROW(writeBagAtomically(dir_ / "no" / "such" / "dir.bag", [](rosbag::Bag&) {}), Error);
}

TEST(GridMapMessage, MalformedMessagesAreRejected) {
  const GridMapMessage good = toGridMapMessage(patternMap(), ros::Time(1));
  GridMapMessage m = good;
  m.layers.pop_back();
  EXPECT_THROW(fromGridMapMessage(m), Error);
  m = good;
  std::swap(m.data[0].layout.dim[0].label, m.data[0].layout.dim[1].label);  // row-major
  EXPECT_THROW(fromGridMapMessage(m), Error);
  m = good;
  m.data[1].data.pop_back();
  EXPECT_THROW(fromGridMapMessage(m), Error);
  m = good;
  m.outer_start_index = 1;
  EXPECT_THROW(fromGridMapMessage(m), Error);
  m = good;
  m.info.resolution = -1;
  EXPECT_THROW(fromGridMapMessage(m), Error);
}

}  // namespace
}  // namespace sylva::ros1
