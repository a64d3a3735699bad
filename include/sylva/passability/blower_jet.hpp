// The blower's jet strength at a point (§7.3): the robot knows its own blower, so the resistance of
// a plant can be normalised by how much air reaches it (a far plant is not stiff just because
// less air arrives).
//
// Contract
// - Blower frame: origin at the centre of the outlet array, x along the blow axis, y left, z up
//   (metres). Outlet array of half width halfWidthM and half height halfHeightM (AMOR: six 7 cm
//   pipes 30 cm apart at ~0.85 m, some bent down 30°).
// - Relative strength of the plane turbulent jet (dynamic pressure falls as 1 / x, the jet widens
//   linearly with half-angle spreadDeg):
//     g = 1 / (1 + x / referenceM) * exp(-ey^2 / 2 s^2) * exp(-ez^2 / 2 s^2),  s = 0.05 m + x tan(spreadDeg),
//     ey / ez = how far |y| / |z| lies beyond the array's half width / half height (0 inside);
//   g = 0 behind the outlets (x < 0). 1 at the outlets.
// - jetStrengthMap: per pixel of a camera with depth, g at the surface point the pixel sees; 0
//   where the depth is not finite or > 0.
#pragma once

#include <opencv2/core.hpp>

#include "sylva/core/param_table.hpp"

namespace sylva::passability {

struct BlowerJetParams {
  double halfWidthM = 0.75;
  double halfHeightM = 0.3;
  double spreadDeg = 12.0;
  double referenceM = 1.0;
  static const ParamTable<BlowerJetParams>& table();
};

double jetStrength(const BlowerJetParams& jet, const cv::Vec3d& pointInBlowerFrame) noexcept;

// depth: CV_32F z along the optical axis (metres, NaN / <= 0 = none); K: intrinsics;
// cameraToBlower: 3 x 4 rigid transform (camera frame x right, y down, z forward -> blower frame).
cv::Mat jetStrengthMap(const BlowerJetParams& jet, const cv::Mat& depth, const cv::Matx33d& K,
                       const cv::Matx34d& cameraToBlower);

}  // namespace sylva::passability
