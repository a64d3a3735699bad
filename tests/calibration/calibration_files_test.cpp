// Calibration files -> rigs: each format users hold, and bad files (missing keys, NaN, a singular
// rotation, an image of the wrong size) give one sylva::Error naming the file.
#include <gtest/gtest.h>

#include "calibration_test_util.hpp"
#include "sylva/calibration/rig.hpp"
#include "sylva/io/calibration_file.hpp"

namespace sylva::calibration {
namespace {

const char* kKittiObject =
    "P0: 700 0 600 0 0 700 180 0 0 0 1 0\n"
    "P1: 700 0 600 -380 0 700 180 0 0 0 1 0\n"
    "P2: 700 0 600 45 0 700 180 -0.3 0 0 1 0.004\n"
    "P3: 700 0 600 -340 0 700 180 2 0 0 1 0.003\n"
    "R0_rect: 1 0 0 0 1 0 0 0 1\n"
    "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 -0.08 1 0 0 -0.27\n"
    "Tr_imu_to_velo: 1 0 0 0 0 1 0 0 0 0 1 0\n";

const char* kCameraInfo =
    "image_width: 640\nimage_height: 480\ncamera_name: cam\n"
    "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [500, 0, 320, 0, 505, 240, 0, 0, 1]\n"
    "distortion_model: plumb_bob\n"
    "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.2, 0.05, 0.001, 0.002, 0]\n";

const char* kTransforms =
    "os1_cloud_node-pylon_camera_node:\n  q:\n    w: 0.5\n    x: -0.5\n    y: 0.5\n    z: -0.5\n"
    "  t:\n    x: 0.1\n    y: 0.2\n    z: 0.3\n";

Rig rigOfFiles(const std::vector<std::filesystem::path>& files, cv::Size size = {},
               const RigOptions& o = {}) {
  std::vector<CalibrationTable> tables;
  for (const auto& f : files) tables.push_back(io::readCalibrationFile(f));
  std::vector<const CalibrationTable*> ptrs;
  for (const auto& t : tables) ptrs.push_back(&t);
  return rigFromTables(ptrs, size, "img.png", o);
}

TEST(CalibrationFiles, FormatsAreRecognisedAndRead) {
  test::ScratchDir dir;
  const auto kitti = test::writeCalib(dir, "calib.txt", kKittiObject);
  const auto info = test::writeCalib(dir, "camera_info.yaml", kCameraInfo);
  const auto fxfy = test::writeCalib(dir, "camera_info.txt", "2813.6 2808.3 969.3 624.0\n");
  const auto tf = test::writeCalib(dir, "transforms.yaml", kTransforms);
  EXPECT_EQ(io::readCalibrationFile(kitti).format, "kitti-object");
  EXPECT_EQ(io::readCalibrationFile(info).format, "ros-camera-info");
  EXPECT_EQ(io::readCalibrationFile(fxfy).format, "rellis-camera-info");
  EXPECT_EQ(io::readCalibrationFile(tf).format, "rellis-transforms");

  const Rig k = rigOfFiles({kitti}, {1242, 375});
  EXPECT_EQ(k.camera.width, 1242);
  EXPECT_DOUBLE_EQ(k.camera.fx, 700);
  // P2's fourth column becomes the camera offset K^-1 k (z = 0.004, y = (-0.3 - 180 * 0.004) /
  // 700).
  EXPECT_NEAR(k.lidarToCamera.t.z(), -0.27 + 0.004, 1e-12);
  EXPECT_NEAR(k.lidarToCamera.t.y(), -0.08 + (-0.3 - 180 * 0.004) / 700, 1e-12);

  const Rig r = rigOfFiles({info, kitti});
  EXPECT_EQ(r.camera.size(), cv::Size(640, 480));  // camera_info wins for the camera
  EXPECT_DOUBLE_EQ(r.camera.k1, -0.2);
  EXPECT_DOUBLE_EQ(r.camera.p2, 0.002);
  EXPECT_EQ(r.cameraSource, info.string());

  // The RELLIS pair: as written vs inverted are exact inverses of each other.
  RigOptions asWritten;
  asWritten.rellisDirection = TransformDirection::AsWritten;
  RigOptions inverted;
  inverted.rellisDirection = TransformDirection::Inverted;
  const Rig a = rigOfFiles({fxfy, tf}, {1920, 1200}, asWritten);
  const Rig b = rigOfFiles({fxfy, tf}, {1920, 1200}, inverted);
  const Eigen::Vector3d p(4, -1, 2);
  EXPECT_LT((b.lidarToCamera.apply(a.lidarToCamera.apply(p)) - p).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(a.lidarToCamera.t.x(), 0.1);
}

TEST(CalibrationFiles, BadFilesNameTheFile) {
  test::ScratchDir dir;
  auto expectError = [&](const std::string& name, const std::string& text,
                         const std::string& what) {
    const auto f = test::writeCalib(dir, name, text);
    const std::string msg = test::errorOf([&] { rigOfFiles({f}, {1242, 375}); });
    EXPECT_EQ(msg.rfind(f.string(), 0), 0u) << name << ": " << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << name << ": " << msg;
  };
  // Missing keys.
  expectError("no_tr.txt", "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 1\n",
              "no lidar -> camera transform");
  expectError("no_p2.txt",
              "R0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n",
              "missing P2");
  expectError("short_tr.txt", "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0\n",
              "expected 12 numbers");
  expectError("not_calib.txt", "a: 1 2 3\n", "not a camera or lidar calibration");
  // NaN.
  expectError("nan.txt", "P2: 700 0 nan 0 0 700 180 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0 0\n",
              "non-finite");
  // Singular rotation (a zero row), and a scaled one.
  expectError("singular.txt", "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nTr: 0 -1 0 0 0 0 0 0 1 0 0 0\n",
              "not a rotation");
  expectError("scaled.txt", "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nTr: 0 -2 0 0 0 0 -2 0 2 0 0 0\n",
              "not a rotation");
  expectError("zero_f.txt", "P2: 0 0 600 0 0 700 180 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0 0\n",
              "focal lengths");
  // YAML: a transform without its translation, a zero quaternion.
  const auto info = test::writeCalib(dir, "info.yaml", kCameraInfo);
  const auto noT =
      test::writeCalib(dir, "no_t.yaml", "pair:\n  q:\n    w: 1\n    x: 0\n    y: 0\n    z: 0\n");
  std::string msg = test::errorOf([&] { rigOfFiles({info, noT}); });
  EXPECT_EQ(msg.rfind(noT.string(), 0), 0u) << msg;
  EXPECT_NE(msg.find("missing pair.t.x"), std::string::npos) << msg;
  const auto zeroQ = test::writeCalib(
      dir, "zero_q.yaml", "pair:\n  q: {w: 0, x: 0, y: 0, z: 0}\n  t: {x: 0, y: 0, z: 0}\n");
  msg = test::errorOf([&] { rigOfFiles({info, zeroQ}); });
  EXPECT_EQ(msg.rfind(zeroQ.string(), 0), 0u) << msg;
  // An image of the wrong size for its camera_info names the image and the camera_info.
  const auto tf = test::writeCalib(dir, "tf.yaml", kTransforms);
  msg = test::errorOf([&] { rigOfFiles({info, tf}, {320, 240}); });
  EXPECT_EQ(msg.rfind("img.png: image is 320x240 but " + info.string() + " says 640x480", 0), 0u)
      << msg;
  // A missing file and a YAML syntax error.
  msg = test::errorOf([&] { io::readCalibrationFile(dir / "absent.txt"); });
  EXPECT_EQ(msg, (dir / "absent.txt").string() + ": file not found");
  const auto broken = test::writeCalib(dir, "broken.yaml", "a: [1, 2\n");
  msg = test::errorOf([&] { io::readCalibrationFile(broken); });
  EXPECT_EQ(msg.rfind(broken.string() + ": YAML error", 0), 0u) << msg;
}

}  // namespace
}  // namespace sylva::calibration
