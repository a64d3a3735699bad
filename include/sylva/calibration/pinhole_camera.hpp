// PinholeCamera — a pinhole camera with the plumb_bob lens distortion (k1 k2 p1 p2 k3; the model
// of OpenCV's projectPoints and of ROS camera_info "plumb_bob").
//
// Contract
// - Camera frame: OpenCV axes, x right, y down, z forward (the optical axis), metres.
// - Pixel coordinates are continuous with pixel centres at integers (OpenCV / KITTI convention):
//   the point on the optical axis lands on (cx, cy); pixel (col, row) covers [col - 0.5, col +
//   0.5). pixelIndex() rounds to the nearest centre.
// - Distortion applies to the normalised coordinates (x, y) = (X / Z, Y / Z), r^2 = x^2 + y^2:
//     x' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
//     y' = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y
//   then u = fx x' + cx, v = fy y' + cy. The polynomial folds back far outside the field of view,
//   so pixelOf() is meaningful only for |(x, y)| inside maxNormalisedRadius2() (projectCloud drops
//   the others).
// - width / height: the image the intrinsics belong to; 0 = not stated by the calibration file
//   (RELLIS camera_info.txt, KITTI calib.txt): take the image's size (calibration::attachRig).
// - validate(subject): fx, fy > 0, every number finite, size >= 0 — else sylva::Error(subject,
// ...).
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace sylva::calibration {

struct PinholeCamera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  bool hasDistortion() const noexcept {
    return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0;
  }
  cv::Size size() const noexcept { return {width, height}; }

  // Normalised coordinates (X / Z, Y / Z) -> continuous pixel coordinates (distortion applied).
  cv::Point2d pixelOf(double xn, double yn) const noexcept {
    double xd = xn, yd = yn;
    if (hasDistortion()) {
      const double r2 = xn * xn + yn * yn;
      const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
      xd = xn * radial + 2.0 * p1 * xn * yn + p2 * (r2 + 2.0 * xn * xn);
      yd = yn * radial + p1 * (r2 + 2.0 * yn * yn) + 2.0 * p2 * xn * yn;
    }
    return {fx * xd + cx, fy * yd + cy};
  }

  // Squared normalised radius beyond which the distortion polynomial is not trusted: 1.2^2 times
  // the largest radius of the image corners (undistorted), or +inf for a camera without
  // distortion or without a size.
  double maxNormalisedRadius2() const;

  cv::Matx33d matrix() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }
  cv::Mat distortionCoefficients() const;  // 1 x 5 CV_64F: k1 k2 p1 p2 k3 (OpenCV order)

  void validate(const std::string& subject) const;
};

}  // namespace sylva::calibration
