// The sylva_ros node against a real rosmaster: a master on a free port, the node started as a
// process, a synthetic colour frame and scan published from this test; the node's mask, score,
// labelled cloud and grid map come back with the input headers; an image with an unsupported
// encoding and a cloud without x/y/z are logged and skipped while the node keeps serving; every
// process is stopped at the end (also when a check fails).
#include <gtest/gtest.h>

#include <ros/ros.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "sylva_ros/grid_map_message.hpp"
#include "sylva_ros/message_conversions.hpp"
#include "sylva_ros/ros_messages.hpp"
#include "sylva_ros/ros_processes.hpp"
#include "test_data.hpp"

namespace sylva::ros1 {
namespace {

namespace fs = std::filesystem;

std::string readLog(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A ground plane with a box and a pole: enough structure for a cloud model to label.
PointCloud syntheticScan() {
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  PointCloud c;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) c.push(-6.0f + 0.2f * static_cast<float>(i), -6.0f + 0.2f * static_cast<float>(j), -1.5f + noise(rng));
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 20; ++k) c.push(3.0f + noise(rng), -1.0f + 0.05f * static_cast<float>(i), -1.5f + 0.08f * static_cast<float>(k));
  for (int k = 0; k < 60; ++k) c.push(-2.0f + noise(rng), 2.0f + noise(rng), -1.5f + 0.05f * static_cast<float>(k));
  return c;
}

class RosNode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    logDir_ = fs::temp_directory_path() / ("sylva_ros_node_" + std::to_string(::getpid()));
    fs::create_directories(logDir_);
    const int port = freeTcpPort();
    uri_ = "http://127.0.0.1:" + std::to_string(port);
    master_ = spawnProcess({"rosmaster", "--core", "-p", std::to_string(port)}, logDir_ / "master.log");
    std::map<std::string, std::string> remappings = {{"__master", uri_}};
    ::ros::init(remappings, "sylva_ros_test", ::ros::init_options::NoSigintHandler | ::ros::init_options::AnonymousName |
                                                  ::ros::init_options::NoRosout);
    for (int i = 0; i < 1000 && !::ros::master::check(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const fs::path model = fs::path(SYLVA_SOURCE_DIR) / "data" / "models" / "oakland-structure" / "model.json";
    node_ = spawnProcess({SYLVA_ROS_NODE_PATH, "__master:=" + uri_, "__name:=sylva_test", "_method:=index:exg@0.05",
                          "_model:=" + model.string(), "_queue:=10", "image:=/t/image", "points:=/t/points", "camera_info:=/t/info"},
                         logDir_ / "node.log");
  }
  static void TearDownTestSuite() {
    if (::ros::isStarted()) ::ros::shutdown();
    stopProcess(node_);
    stopProcess(master_);
    fs::remove_all(logDir_);
  }
  static std::string nodeLog() { return readLog(logDir_ / "node.log"); }

  static inline fs::path logDir_;
  static inline std::string uri_;
  static inline pid_t master_ = -1, node_ = -1;
};

template <class M>
struct Inbox {
  std::vector<boost::shared_ptr<const M>> got;
  void take(const boost::shared_ptr<const M>& m) { got.push_back(m); }
};

// Spins until `done` or a generous deadline (not a timing assertion: a hung node fails here).
template <class F>
bool spinUntil(F done) {
  for (int i = 0; i < 3000; ++i) {
    ::ros::spinOnce();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST_F(RosNode, PublishesMaskScoreCloudAndGridMapWithTheInputHeaders) {
  if (std::system("command -v rosmaster >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "rosmaster is not installed (python3-rosmaster, scripts/setup-debian.sh)";
  ASSERT_TRUE(::ros::master::check()) << readLog(logDir_ / "master.log");
  ::ros::NodeHandle nh;
  Inbox<msg::Image> masks, scores;
  Inbox<msg::PointCloud2> clouds;
  Inbox<GridMapMessage> maps;
  auto s1 = nh.subscribe<msg::Image>("/sylva_test/mask", 10, &Inbox<msg::Image>::take, &masks);
  auto s2 = nh.subscribe<msg::Image>("/sylva_test/score", 10, &Inbox<msg::Image>::take, &scores);
  auto s3 = nh.subscribe<msg::PointCloud2>("/sylva_test/cloud", 10, &Inbox<msg::PointCloud2>::take, &clouds);
  auto s4 = nh.subscribe<GridMapMessage>("/sylva_test/grid_map", 10, &Inbox<GridMapMessage>::take, &maps);
  auto imagePub = nh.advertise<msg::Image>("/t/image", 10);
  auto cloudPub = nh.advertise<msg::PointCloud2>("/t/points", 10);
  ASSERT_TRUE(spinUntil([&] {
    return imagePub.getNumSubscribers() > 0 && cloudPub.getNumSubscribers() > 0 && s1.getNumPublishers() > 0 &&
           s3.getNumPublishers() > 0 && s4.getNumPublishers() > 0;
  })) << nodeLog();

  // Bad messages first: the node logs them and keeps running.
  msg::Header bad;
  bad.stamp = ::ros::Time(5, 0);
  bad.frame_id = "camera";
  imagePub.publish(imageMessage(cv::Mat(8, 8, CV_8UC2, cv::Scalar(1, 2)), "yuv422", bad));
  msg::PointCloud2 noXyz = cloudMessage(syntheticScan(), bad);
  for (auto& f : noXyz.fields) f.name = f.name == "x" ? "u" : f.name;
  cloudPub.publish(noXyz);

  cv::Mat rgb(120, 160, CV_8UC3, cv::Scalar(120, 90, 60));
  cv::circle(rgb, {80, 60}, 30, cv::Scalar(40, 170, 40), -1);  // green disc (RGB order)
  msg::Header h;
  h.stamp = ::ros::Time(7, 250);
  h.frame_id = "camera";
  h.seq = 42;
  imagePub.publish(imageMessage(rgb, "rgb8", h));
  msg::Header hc;
  hc.stamp = ::ros::Time(7, 300);
  hc.frame_id = "lidar";
  hc.seq = 43;
  const PointCloud scan = syntheticScan();
  cloudPub.publish(cloudMessage(scan, hc));

  ASSERT_TRUE(spinUntil([&] { return !masks.got.empty() && !clouds.got.empty() && !maps.got.empty() && !scores.got.empty(); }))
      << nodeLog();
  ASSERT_EQ(masks.got.size(), 1u);  // the bad image gave none
  const msg::Image& mask = *masks.got[0];
  EXPECT_EQ(mask.header.stamp, h.stamp);
  EXPECT_EQ(toStd(mask.header.frame_id), "camera");
  // (seq is renumbered by every publisher, as roscpp does for all stamped messages.)
  EXPECT_EQ(toStd(mask.encoding), "mono8");
  const cv::Mat m = matFromImageMessage(mask);
  ASSERT_EQ(m.size(), cv::Size(160, 120));
  EXPECT_EQ(m.at<unsigned char>(60, 80), 255);  // the green disc
  EXPECT_EQ(m.at<unsigned char>(5, 5), 0);      // the brown background
  EXPECT_EQ(toStd(scores.got[0]->encoding), "32FC1");
  EXPECT_EQ(scores.got[0]->header.stamp, h.stamp);

  const msg::PointCloud2& cloud = *clouds.got[0];
  EXPECT_EQ(cloud.header.stamp, hc.stamp);
  EXPECT_EQ(toStd(cloud.header.frame_id), "lidar");
  EXPECT_EQ(static_cast<std::size_t>(cloud.width) * cloud.height, scan.size());
  bool hasLabel = false;
  for (const auto& f : cloud.fields) hasLabel = hasLabel || (toStd(f.name) == "label" && f.datatype == msg::PointField::UINT32);
  EXPECT_TRUE(hasLabel);
  const mapping::GridMap map = fromGridMapMessage(*maps.got[0]);
  EXPECT_EQ(map.geometry().frameId, "lidar");
  EXPECT_EQ(maps.got[0]->info.header.stamp, hc.stamp);
  EXPECT_TRUE(map.has("structure"));

  // The two bad messages were one log line each.
  const std::string log = nodeLog();
  EXPECT_NE(log.find("encoding 'yuv422' is not supported"), std::string::npos) << log;
  EXPECT_NE(log.find("no x, y, z fields"), std::string::npos) << log;
  int status = 0;
  EXPECT_EQ(::waitpid(node_, &status, WNOHANG), 0) << "the node exited: " << log;
}

}  // namespace
}  // namespace sylva::ros1
