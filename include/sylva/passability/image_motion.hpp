// Rigid image motion of eq. 7.4 (§7.4): the shift (dx, dy) and rotation theta that the running
// engine's vibration gives a frame relative to a reference frame.
//
// Contract
// - Coordinates: pixels, x right, y down, measured from the image centre c = ((w-1)/2, (h-1)/2)
//   (the text leaves the origin of eq. 7.4 open; the centre keeps dx, dy and theta decoupled).
// - Model (eq. 7.4, exact form): the scene point seen at p in the reference frame is seen at
//       p' = R(theta) (p - c + d) + c,  R(theta) = [[cos, sin], [-sin, cos]],  d = (dx, dy)
//   in the moved frame, i.e. I_moved(p') = I_ref(p). theta in radians.
// - alignToReference(moved, m) resamples the moved frame at p'(p): the result is the moved frame
//   seen in the reference frame's pixel grid (bilinear; pixels whose p' falls outside the frame
//   are 0 and are 0 in the optional validity mask).
// - endpointErrorPx(a, b, size): mean over the frame's pixels of |p'_a(p) - p'_b(p)| (pixels), the
//   error measure of the compensation tests.
// - fitRigidMotion(ref, moved): least-squares (dx, dy, theta) of the linearised model from point
//   correspondences (at least 2), used for feature tracks and for turning an IMU's camera rotation
//   into image motion.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace sylva::passability {

struct RigidImageMotion {
  double dx = 0, dy = 0;  // pixels
  double theta = 0;       // radians, positive = the scene turns clockwise on screen (x' gets +y theta)
  bool operator==(const RigidImageMotion&) const = default;
};

// p' of p for motion m in a frame of `size` (see the contract).
cv::Point2d movedPosition(const RigidImageMotion& m, cv::Point2d p, cv::Size size) noexcept;

// 2 x 3 matrix mapping reference pixels p to moved pixels p' (CV_64F).
cv::Mat motionMatrix(const RigidImageMotion& m, cv::Size size);

// The moved frame resampled into the reference grid (any type cv::warpAffine accepts). When
// `valid` is given it receives a CV_8U mask, 255 where p' lies inside the moved frame.
cv::Mat alignToReference(const cv::Mat& moved, const RigidImageMotion& m, cv::Mat* valid = nullptr);

// Mean |p'_a - p'_b| over the pixels of a frame of `size` (pixels).
double endpointErrorPx(const RigidImageMotion& a, const RigidImageMotion& b, cv::Size size);

// Least-squares (dx, dy, theta) of the linearised eq. 7.4 from correspondences ref[i] -> moved[i]
// (pixels, same count, >= 2; optional weights >= 0). Throws sylva::Error("fitRigidMotion", ...) on
// mismatched or too few points.
RigidImageMotion fitRigidMotion(const std::vector<cv::Point2d>& ref, const std::vector<cv::Point2d>& moved,
                                cv::Size size, const std::vector<double>& weights = {});

// The image motion of a pure camera rotation (an IMU's attitude, or the simulator's pose file
// standing in for one): R0 / Rk = rotations camera -> world of the reference and the moved frame
// (camera axes x right, y down, z forward), K = pinhole intrinsics. A reference pixel's ray d is
// seen along Rk^T R0 d in the moved frame; the rigid motion is the least-squares fit of the
// resulting p -> p' over a 5 x 5 grid of the frame. Translation is ignored (vibration moves the
// camera by millimetres: parallax far below a pixel for a scene metres away).
RigidImageMotion motionFromCameraRotation(const cv::Matx33d& R0, const cv::Matx33d& Rk, const cv::Matx33d& K,
                                          cv::Size size);

}  // namespace sylva::passability
