// Projection with analytic answers: the optical axis lands on (cx, cy), plumb_bob distortion
// agrees with cv::projectPoints, points behind the camera never land, the z-buffer keeps the near
// point, densification interpolates a plane and keeps depth edges, the KITTI composition
// P2 · R0_rect · Tr equals the rig's projection on the real calib files.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <random>

#include "calibration_test_util.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/io/calibration_file.hpp"
#include "test_data.hpp"

namespace sylva::calibration {
namespace {

PointCloud cloudOf(const std::vector<std::array<float, 3>>& pts) {
  PointCloud c;
  for (const auto& p : pts) c.push(p[0], p[1], p[2]);
  return c;
}

TEST(PinholeCamera, OpticalAxisLandsOnPrincipalPoint) {
  Rig rig = test::forwardRig(641, 481, 500);
  rig.camera.cx = 320.25;
  rig.camera.cy = 239.75;
  rig.camera.k1 = -0.3;
  rig.camera.p2 = 0.01;
  const cv::Point2d p = rig.camera.pixelOf(0, 0);
  EXPECT_DOUBLE_EQ(p.x, 320.25);
  EXPECT_DOUBLE_EQ(p.y, 239.75);
  // Lidar point 7 m ahead on the lidar's x axis = the camera's optical axis.
  const CloudProjection proj = projectCloud(cloudOf({{7.f, 0.f, 0.f}}), rig);
  ASSERT_EQ(proj.landed, 1u);
  EXPECT_EQ(proj.pixel[0], 240 * 641 + 320);
  EXPECT_FLOAT_EQ(proj.depth[0], 7.f);
  EXPECT_FLOAT_EQ(proj.depthImage().at<float>(240, 320), 7.f);
}

TEST(PinholeCamera, DistortionMatchesOpenCvProjectPoints) {
  PinholeCamera cam;
  cam.width = 1920;
  cam.height = 1200;
  cam.fx = 1400;
  cam.fy = 1390;
  cam.cx = 955;
  cam.cy = 610;
  cam.k1 = -0.28;
  cam.k2 = 0.09;
  cam.p1 = 0.0012;
  cam.p2 = -0.0007;
  cam.k3 = -0.012;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xy(-0.6, 0.6), z(1.0, 30.0);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 500; ++i) {
    const double zz = z(rng);
    pts.emplace_back(xy(rng) * zz, xy(rng) * zz, zz);
  }
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(cam.matrix()),
                    cam.distortionCoefficients(), ref);
  double worst = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const cv::Point2d p = cam.pixelOf(pts[i].x / pts[i].z, pts[i].y / pts[i].z);
    worst = std::max(worst, cv::norm(p - ref[i]));
  }
  EXPECT_LT(worst, 1e-6);
  // Round trip: undistorting our pixels gives back the normalised coordinates.
  std::vector<cv::Point2d> pix, back;
  for (const auto& q : pts) pix.push_back(cam.pixelOf(q.x / q.z, q.y / q.z));
  cv::undistortPoints(
      pix, back, cv::Mat(cam.matrix()), cam.distortionCoefficients(), cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_NEAR(back[i].x, pts[i].x / pts[i].z, 1e-6);
    EXPECT_NEAR(back[i].y, pts[i].y / pts[i].z, 1e-6);
  }
}

TEST(ProjectCloud, PointsBehindOrBesideTheCameraNeverLand) {
  Rig rig = test::forwardRig(320, 240, 200);
  rig.camera.k1 =
      -0.4;  // barrel: r (1 + k1 r^2) folds far-off-axis rays back into the image unless guarded
  std::vector<std::array<float, 3>> pts;
  for (int i = 0; i < 200; ++i) {
    const float a = static_cast<float>(i) * 0.0314f;
    pts.push_back({-5.f - a, std::sin(a) * 0.5f, std::cos(a) * 0.5f});  // behind: lidar x < 0
    pts.push_back({0.05f, std::sin(a) * 3.f, std::cos(a) * 3.f});  // camera z = 0.05 < minDepth
    pts.push_back({1.f, 30.f * std::sin(a), 30.f * std::cos(a)});  // 88 degrees off axis
  }
  const CloudProjection proj = projectCloud(cloudOf(pts), rig);
  EXPECT_EQ(proj.landed, 0u);
  for (int p : proj.pixel) EXPECT_EQ(p, -1);
  EXPECT_EQ(cv::countNonZero(proj.pointOfPixel() >= 0), 0);
}

TEST(ProjectCloud, ZBufferKeepsTheNearPoint) {
  const Rig rig = test::forwardRig(101, 101, 100);
  // Same ray, far point first in file order, then the near one, then a farther one again.
  const CloudProjection proj =
      projectCloud(cloudOf({{20.f, 2.f, 1.f}, {5.f, 0.5f, 0.25f}, {40.f, 4.f, 2.f}}), rig);
  ASSERT_EQ(proj.landed, 3u);
  EXPECT_EQ(proj.kept, 1u);
  EXPECT_EQ(proj.pixel[0], proj.pixel[1]);
  EXPECT_EQ(proj.pixel[2], proj.pixel[1]);
  EXPECT_TRUE(proj.visible(1));
  EXPECT_FALSE(proj.visible(0));
  EXPECT_FALSE(proj.visible(2));
  EXPECT_FLOAT_EQ(proj.depthImage().ptr<float>()[proj.pixel[1]], 5.f);
  EXPECT_EQ(proj.pointOfPixel().ptr<std::int32_t>()[proj.pixel[1]], 1);
  EXPECT_EQ(proj.pointAt(proj.pixel[1]), 1);
}

TEST(ProjectCloud, InvalidAndNanPointsAreSkipped) {
  const Rig rig = test::forwardRig(64, 48, 50);
  PointCloud c = cloudOf({{5.f, 0.f, 0.f}, {NAN, 0.f, 0.f}, {5.f, 0.2f, 0.f}});
  c.grid = {1, 3};
  c.valid = {1, 1, 0};
  const CloudProjection proj = projectCloud(c, rig);
  EXPECT_EQ(proj.landed, 1u);
  EXPECT_GE(proj.pixel[0], 0);
  EXPECT_EQ(proj.pixel[1], -1);
  EXPECT_EQ(proj.pixel[2], -1);
  EXPECT_TRUE(std::isnan(proj.depth[1]));
}

TEST(Densify, InterpolatesAPlaneAndKeepsDepthEdges) {
  // Hits every 4th row of every 3rd column on a tilted plane z = 5 + 0.01 row, and a step to 20 m
  // from column 30 on: inside each half the fill is linear; across the step (hits at columns 27
  // and 30) each pixel takes its nearer end's depth, never a value in between.
  cv::Mat sparse(40, 60, CV_32FC1, cv::Scalar(INFINITY));
  for (int r = 0; r < 40; r += 4)
    for (int c = 0; c < 60; c += 3) sparse.at<float>(r, c) = (c < 30 ? 5.f : 20.f) + 0.01f * r;
  const cv::Mat dense = densifyDepth(sparse);
  const cv::Mat ioi = imageOfInterest(dense);
  for (int r = 0; r <= 36; ++r)
    for (int c = 0; c <= 57; ++c) {
      ASSERT_EQ(ioi.at<std::uint8_t>(r, c), 255) << r << "," << c;
      const float d = dense.at<float>(r, c);
      EXPECT_NEAR(d, (c <= 28 ? 5.f : 20.f) + 0.01f * r, 1e-4) << r << "," << c;
    }
  // Beyond the last row / column of hits nothing is invented.
  EXPECT_EQ(ioi.at<std::uint8_t>(39, 10), 0);
  EXPECT_EQ(ioi.at<std::uint8_t>(10, 59), 0);
}

TEST(KittiRig, ObjectCalibEqualsTheMatrixProduct) {
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  const auto dir = test::dataPath("kitti-object-samples/calib");
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const CalibrationTable t = io::readCalibrationFile(entry.path());
    EXPECT_EQ(t.format, "kitti-object");
    const Rig rig = rigFromTables({&t}, {1242, 375});
    // x ~ P2 · R0_rect · Tr_velo_to_cam · X, written out with cv::Matx.
    const auto& P = *t.find("P2");
    const auto& R0 = *t.find("R0_rect");
    const auto& Tr = *t.find("Tr_velo_to_cam");
    cv::Matx34d P2(P.data());
    cv::Matx44d Rr = cv::Matx44d::eye(), Tv = cv::Matx44d::eye();
    for (int i = 0; i < 9; ++i) Rr(i / 3, i % 3) = R0[static_cast<std::size_t>(i)];
    for (int i = 0; i < 12; ++i) Tv(i / 4, i % 4) = Tr[static_cast<std::size_t>(i)];
    const cv::Matx34d M = P2 * Rr * Tv;
    for (const cv::Vec4d& X :
         {cv::Vec4d(10, 2, -1, 1), cv::Vec4d(25, -6, 0.5, 1), cv::Vec4d(6, 0.3, -1.5, 1)}) {
      const cv::Vec3d x = M * X;
      const Eigen::Vector3d pc = rig.lidarToCamera.apply({X[0], X[1], X[2]});
      const cv::Point2d ours = rig.camera.pixelOf(pc.x() / pc.z(), pc.y() / pc.z());
      EXPECT_NEAR(ours.x, x[0] / x[2], 1e-6);
      EXPECT_NEAR(ours.y, x[1] / x[2], 1e-6);
    }
  }
}

TEST(KittiRig, OdometryCalibUsesP2TimesTr) {
  SYLVA_REQUIRE_DATA("semantickitti-mini");
  const CalibrationTable t =
      io::readCalibrationFile(test::dataPath("semantickitti-mini/sequences/00/calib.txt"));
  EXPECT_EQ(t.format, "kitti-odometry");
  const Rig rig = rigFromTables({&t}, {1241, 376});
  const auto& P = *t.find("P2");
  const auto& Tr = *t.find("Tr");
  cv::Matx34d P2(P.data());
  cv::Matx44d Tv = cv::Matx44d::eye();
  for (int i = 0; i < 12; ++i) Tv(i / 4, i % 4) = Tr[static_cast<std::size_t>(i)];
  const cv::Vec3d x = P2 * Tv * cv::Vec4d(12, -3, -1, 1);
  const Eigen::Vector3d pc = rig.lidarToCamera.apply({12, -3, -1});
  const cv::Point2d ours = rig.camera.pixelOf(pc.x() / pc.z(), pc.y() / pc.z());
  EXPECT_NEAR(ours.x, x[0] / x[2], 1e-6);
  EXPECT_NEAR(ours.y, x[1] / x[2], 1e-6);
}

}  // namespace
}  // namespace sylva::calibration
