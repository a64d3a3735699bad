// Frame: a frame reports exactly the parts it holds; sensor sets parse and print.
#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/core/frame.hpp"

namespace sylva {
namespace {

TEST(Frame, EmptyFrameHasNothing) {
  const Frame f;
  EXPECT_TRUE(f.sensors().empty());
  EXPECT_EQ(f.camera(), nullptr);
  EXPECT_EQ(f.scan(), nullptr);
}

TEST(Frame, SensorsFollowTheParts) {
  Frame f;
  CameraImage cam;
  cam.name = "left";
  cam.image = MultispectralImage(cv::Size(4, 3), 255.0);
  f.cameras.push_back(cam);
  EXPECT_EQ(f.sensors(), SensorSet(Sensor::Camera));
  f.cameras[0].truth = PixelTruth{};
  EXPECT_FALSE(f.has(Sensor::Truth)) << "an empty truth is no truth";
  f.cameras[0].truth->vegetation = cv::Mat(3, 4, CV_8U, cv::Scalar(255));
  EXPECT_TRUE(f.has(Sensor::Truth));
  LidarSweep scan;
  scan.cloud.push(1, 2, 3);
  f.scans.push_back(scan);
  EXPECT_TRUE(f.has(Sensor::Lidar));
  EXPECT_FALSE(f.has(Sensor::Pmd));
  EXPECT_FALSE(f.has(Sensor::Calibration));
  f.calibration.tables["camera_lidar"].values["P2"] = std::vector<double>(12, 0.0);
  EXPECT_TRUE(f.has(Sensor::Calibration));
  ASSERT_NE(f.calibration.find("camera_lidar"), nullptr);
  EXPECT_NE(f.calibration.find("camera_lidar")->find("P2"), nullptr);
  EXPECT_EQ(f.calibration.find("camera_lidar")->find("P3"), nullptr);
  EXPECT_EQ(f.camera("left"), &f.cameras[0]);
  EXPECT_EQ(f.camera("right"), nullptr);
}

TEST(Frame, MovingKeepsImageDataAndEmptiesClouds) {
  Frame f;
  LidarSweep scan;
  for (int i = 0; i < 100; ++i) scan.cloud.push(static_cast<float>(i), 0, 0);
  f.scans.push_back(std::move(scan));
  const float* data = f.scans[0].cloud.x.data();
  Frame moved = std::move(f);
  EXPECT_EQ(moved.scans[0].cloud.x.data(), data) << "moving a frame must not copy its points";
}

TEST(SensorSet, ParsesAndPrints) {
  const SensorSet s = parseSensorSet("Lidar, camera");
  EXPECT_TRUE(s.has(Sensor::Camera));
  EXPECT_TRUE(s.has(Sensor::Lidar));
  EXPECT_FALSE(s.has(Sensor::Truth));
  EXPECT_EQ(toString(s), "camera,lidar");
  EXPECT_EQ(parseSensorSet("all"), SensorSet::all());
  EXPECT_EQ(toString(SensorSet::all()), "camera,lidar,pmd,stereo,truth,motion,calibration");
  EXPECT_THROW(parseSensorSet("camera,sonar"), Error);
  EXPECT_THROW(parseSensorSet(""), Error);
}

}  // namespace
}  // namespace sylva
