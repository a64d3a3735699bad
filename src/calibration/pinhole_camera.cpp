// Contract: include/sylva/calibration/pinhole_camera.hpp.
#include "sylva/calibration/pinhole_camera.hpp"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sylva/core/error.hpp"

namespace sylva::calibration {

double PinholeCamera::maxNormalisedRadius2() const {
  if (!hasDistortion() || width <= 0 || height <= 0) return std::numeric_limits<double>::infinity();
  // Undistort the image corners (OpenCV's iterative inverse) and keep a margin around them, so
  // points just outside the frame are still tested against the image bounds, but points far
  // outside, where the radial polynomial folds back into the image, never land.
  const std::vector<cv::Point2d> corners = {
      {-0.5, -0.5}, {width - 0.5, -0.5}, {-0.5, height - 0.5}, {width - 0.5, height - 0.5}};
  std::vector<cv::Point2d> undistorted;
  cv::undistortPoints(corners, undistorted, cv::Mat(matrix()), distortionCoefficients(),
                      cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-9));
  double r2 = 0;
  for (const cv::Point2d& p : undistorted) r2 = std::max(r2, p.x * p.x + p.y * p.y);
  return 1.44 * r2;
}

cv::Mat PinholeCamera::distortionCoefficients() const {
  return (cv::Mat_<double>(1, 5) << k1, k2, p1, p2, k3);
}

void PinholeCamera::validate(const std::string& subject) const {
  for (double v : {fx, fy, cx, cy, k1, k2, p1, p2, k3})
    if (!std::isfinite(v))
      throw Error(subject, "camera intrinsics or distortion hold a non-finite number");
  if (fx <= 0 || fy <= 0)
    throw Error(subject, "focal lengths must be > 0 (fx " + std::to_string(fx) + ", fy " +
                             std::to_string(fy) + ")");
  if (width < 0 || height < 0) throw Error(subject, "image size must not be negative");
}

}  // namespace sylva::calibration
