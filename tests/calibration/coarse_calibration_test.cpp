// The coarse 2D/3D calibration (§9.3): L_size and the shift estimate have analytic answers; on the
// simulator (tilting LMS221, camera 5 cm below it with a parallel optical axis, as on the authors'
// robot) the coarse placement is measured against the full projection at 4, 8 and 15 m, with the
// shift estimated from four "target corners" at 8 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sylva/calibration/coarse_calibration.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/core/error.hpp"
#include "sylva/sim/frames.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::calibration {
namespace {

TEST(CoarseCalibration, GridSizeIsTheRatioOfApertureTangents) {
  CoarseCalibrationParams p;
  p.scannerLeftDeg = p.scannerRightDeg = 35.0;
  p.scannerUpDeg = p.scannerDownDeg = 27.7;
  EXPECT_EQ(coarseGridSize(p), cv::Size(640, 480));  // same apertures: the image itself
  p = CoarseCalibrationParams{};                     // the LMS221 of §8.3
  const double w = 640 * std::tan(41.25 * M_PI / 180) / std::tan(35 * M_PI / 180);
  const double h = 480 * std::tan(26.67 * M_PI / 180) / std::tan(27.7 * M_PI / 180);
  EXPECT_EQ(coarseGridSize(p),
            cv::Size(static_cast<int>(std::lround(w)), static_cast<int>(std::lround(h))));
  p.cameraHfovDeg = 0;
  EXPECT_THROW(coarseGridSize(p), Error);
}

TEST(CoarseCalibration, ShiftFromCornerPairsIsTheirMeanOffset) {
  CoarseCalibrationParams p;
  const cv::Size L = coarseGridSize(p);
  const double ox = 319.5 - (L.width - 1) / 2.0, oy = 239.5 - (L.height - 1) / 2.0;
  std::vector<CornerPair> pairs;
  const cv::Point2d grid[4] = {{300, 200}, {420, 200}, {300, 280}, {420, 280}};
  for (const cv::Point2d& g : grid)
    pairs.push_back({{g.x + ox + 19, g.y + oy - 74}, g});  // Fig. 4.3's shift
  ShiftEstimate e = estimateShift(pairs, p);
  EXPECT_NEAR(e.shiftX, 19, 1e-9);
  EXPECT_NEAR(e.shiftY, -74, 1e-9);
  EXPECT_NEAR(e.stdX, 0, 1e-6);
  pairs[0].image.x += 4;  // one corner found 4 px off: the mean moves by 1, the spread shows it
  e = estimateShift(pairs, p);
  EXPECT_NEAR(e.shiftX, 20, 1e-9);
  EXPECT_NEAR(e.stdX, std::sqrt(3.0), 1e-9);
  EXPECT_THROW(estimateShift({}, p), Error);
  // Placement: with that shift, grid cell g lands on image pixel g + origin.
  PointCloud c;
  c.grid = {2, 2};
  for (int i = 0; i < 4; ++i) c.push(5.f, 0.f, 0.f);
  p.shiftX = 19;
  p.shiftY = -74;
  p.placement = CoarsePlacement::EqualSteps;
  const CoarseProjection proj = coarseProject(c, p);
  EXPECT_NEAR(proj.imagePosition(3).x, (L.width - 1) + ox + 19, 1e-9);
  EXPECT_NEAR(proj.imagePosition(0).y, oy - 74, 1e-9);
  // Tangent placement: a point on the scanner's axis lands on the grid centre (L odd here or
  // rounded), one at the left aperture edge on column 0.
  p.placement = CoarsePlacement::Tangent;
  const double e0 = p.axisPitchDeg * M_PI / 180;
  PointCloud axis;
  axis.grid = {2, 2};
  axis.push(static_cast<float>(6 * std::cos(e0)), 0.f, static_cast<float>(6 * std::sin(e0)));
  axis.push(static_cast<float>(6 * std::cos(e0)), static_cast<float>(6 * std::tan(p.scannerLeftDeg * M_PI / 180)),
            static_cast<float>(6 * std::sin(e0)));
  axis.push(NAN, NAN, NAN);
  axis.push(NAN, NAN, NAN);
  const CoarseProjection onAxis = coarseProject(axis, p);
  EXPECT_EQ(onAxis.cell[0], cv::Point(static_cast<int>(std::lround((L.width - 1) / 2.0)),
                                      static_cast<int>(std::lround((L.height - 1) / 2.0))));
  EXPECT_EQ(onAxis.cell[1].x, 0);
  PointCloud unorganised;
  unorganised.push(1, 0, 0);
  EXPECT_THROW(coarseProject(unorganised, p), Error);
}

struct Errors {
  std::vector<double> px;
  double quantile(double q) {
    if (px.empty()) return NAN;
    std::sort(px.begin(), px.end());
    return px[static_cast<std::size_t>(q * (px.size() - 1))];
  }
};

TEST(CoarseCalibration, SimulatorLms221AgainstTheFullProjection) {
  sim::SimulationParams sp;
  sp.preset = "forest-trail";
  sp.seed = 5;
  sp.lidarModel = "lms221";
  sp.rig.lidarHeightM = 1.0;
  sp.rig.cameraHeightM = 0.95;  // 5 cm below the scanner (§4.2)
  sp.rig.cameraForwardM = 0.0;
  sp.rig.cameraPitchDeg = 16.67;  // parallel to the scanner's central beam (+10 .. -43.3 deg)
  const sim::Scene scene = sim::buildScene(sim::presetDescription(sp.preset), sp.seed);
  const sim::RigPoses poses = sim::rigPoses(scene, sp, 0);
  sim::LidarModel lidar = sim::LidarModel::preset("lms221");
  lidar.pose = poses.lidar;
  const sim::LidarScan scan = sim::renderLidar(scene, lidar, synth::bakedBandTable(), sp.seed);
  // The full calibration of this rig (the simulator's ground truth).
  const sim::Pose T = poses.camera.inverse() * poses.lidar;
  Rig rig;
  const sim::CameraModel cam = sim::CameraModel::fromFov(640, 480, 70.0);
  rig.camera.width = 640;
  rig.camera.height = 480;
  rig.camera.fx = cam.fx;
  rig.camera.fy = cam.fy;
  rig.camera.cx = cam.cx - 0.5;
  rig.camera.cy = cam.cy - 0.5;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rig.lidarToCamera.R(r, c) = T.R.m[r][c];
    rig.lidarToCamera.t(r) = T.t[r];
  }
  const PointCloud& cloud = scan.cloud;
  auto fullPixel = [&](std::size_t i) {
    const Eigen::Vector3d p = rig.lidarToCamera.apply({cloud.x[i], cloud.y[i], cloud.z[i]});
    return rig.camera.pixelOf(p.x() / p.z(), p.y() / p.z());
  };
  auto range = [&](std::size_t i) {
    return std::sqrt(cloud.x[i] * cloud.x[i] + cloud.y[i] * cloud.y[i] + cloud.z[i] * cloud.z[i]);
  };
  const CloudProjection full = projectCloud(cloud, rig);
  double medianAt[4] = {0, 0, 0, 0};
  for (const CoarsePlacement placement : {CoarsePlacement::EqualSteps, CoarsePlacement::Tangent}) {
    CoarseCalibrationParams p;
    p.placement = placement;
    p.cameraVfovDeg = 2 * std::atan(240.0 / cam.fy) * 180 / M_PI;
    // Four target corners at 8 m: among the points 7.5-8.5 m away (seen by both sensors, like the
    // orange box of Fig. 9.3 at the calibration distance), the extreme ones towards the four image
    // corners (largest +-u +-v).
    CoarseProjection coarse = coarseProject(cloud, p);
    std::vector<CornerPair> corners;
    for (const cv::Point2d s :
         {cv::Point2d(-1, -1), cv::Point2d(1, -1), cv::Point2d(-1, 1), cv::Point2d(1, 1)}) {
      double best = -1e18;
      CornerPair pick{{NAN, NAN}, {NAN, NAN}};
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (!full.visible(i) || std::abs(range(i) - 8.0) > 0.5) continue;
        const cv::Point2d f = fullPixel(i);
        const double score = s.x * f.x + s.y * f.y;
        if (score > best) {
          best = score;
          pick = {f, cv::Point2d(coarse.cell[i].x, coarse.cell[i].y)};
        }
      }
      corners.push_back(pick);
    }
    const ShiftEstimate shift = estimateShift(corners, p);
    p.shiftX = shift.shiftX;
    p.shiftY = shift.shiftY;
    coarse = coarseProject(cloud, p);
    const bool tangent = placement == CoarsePlacement::Tangent;
    std::printf(
        "[ coarse   ] %s: L_size %dx%d, shift (%.1f, %.1f) px, corner spread (%.1f, %.1f) px\n",
        tangent ? "tangent" : "equal-steps", coarse.gridSize.width, coarse.gridSize.height,
        shift.shiftX, shift.shiftY, shift.stdX, shift.stdY);
    const double bins[][2] = {{2.0, 3.0}, {3.5, 4.5}, {7.5, 8.5}, {14.0, 16.0}};
    double median[4] = {0, 0, 0, 0};
    for (int b = 0; b < 4; ++b) {
      Errors all, centre;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (!full.visible(i) || range(i) < bins[b][0] || range(i) > bins[b][1]) continue;
        const cv::Point2d f = fullPixel(i);
        const double e = cv::norm(coarse.imagePosition(i) - f);
        all.px.push_back(e);
        if (std::abs(f.x - 319.5) < 160 && std::abs(f.y - 239.5) < 120) centre.px.push_back(e);
      }
      const std::size_t n = all.px.size(), nc = centre.px.size();
      median[b] = all.quantile(0.5);
      if (tangent) medianAt[b] = median[b];
      std::printf(
          "[ coarse   ] %4.1f-%4.1f m: %5zu points, error median %.1f px, p90 %.1f px; central "
          "half of the image "
          "%5zu points, median %.1f px, p90 %.1f px\n",
          bins[b][0], bins[b][1], n, median[b], all.quantile(0.9), nc, centre.quantile(0.5),
          centre.quantile(0.9));
    }
  }
  // The text: under 5 px for objects 3.6 m or more away. With the tangent placement the error is
  // the parallax of the 5 cm baseline against the 8 m calibration distance, f b |1/d - 1/8|.
  EXPECT_LT(medianAt[1], 5.0);
  EXPECT_LT(medianAt[2], 2.0);
  EXPECT_LT(medianAt[3], 3.0);
}

}  // namespace
}  // namespace sylva::calibration
