#include "sylva/passability/image_motion.hpp"

#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva::passability {

cv::Point2d movedPosition(const RigidImageMotion& m, cv::Point2d p, cv::Size size) noexcept {
  const double cx = (size.width - 1) * 0.5, cy = (size.height - 1) * 0.5;
  const double c = std::cos(m.theta), s = std::sin(m.theta);
  const double u = p.x - cx + m.dx, v = p.y - cy + m.dy;
  return {c * u + s * v + cx, -s * u + c * v + cy};
}

cv::Mat motionMatrix(const RigidImageMotion& m, cv::Size size) {
  const double cx = (size.width - 1) * 0.5, cy = (size.height - 1) * 0.5;
  const double c = std::cos(m.theta), s = std::sin(m.theta);
  // p' = R (p - cen + d) + cen = R p + (R (d - cen) + cen)
  const double tx = c * (m.dx - cx) + s * (m.dy - cy) + cx;
  const double ty = -s * (m.dx - cx) + c * (m.dy - cy) + cy;
  return (cv::Mat_<double>(2, 3) << c, s, tx, -s, c, ty);
}

cv::Mat alignToReference(const cv::Mat& moved, const RigidImageMotion& m, cv::Mat* valid) {
  const cv::Mat a = motionMatrix(m, moved.size());
  cv::Mat out;
  cv::warpAffine(moved, out, a, moved.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 cv::Scalar::all(0));
  if (valid) {
    // A pixel is valid when its whole bilinear footprint is inside the moved frame.
    const cv::Mat ones(moved.size(), CV_8UC1, cv::Scalar(255));
    cv::warpAffine(ones, *valid, a, moved.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                   cv::Scalar(0));
    cv::erode(*valid, *valid, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  return out;
}

double endpointErrorPx(const RigidImageMotion& a, const RigidImageMotion& b, cv::Size size) {
  // Both are affine in p, so the error field is affine too; a coarse grid gives its mean closely.
  constexpr int kGrid = 16;
  double sum = 0;
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      const cv::Point2d p((i + 0.5) * size.width / kGrid - 0.5, (j + 0.5) * size.height / kGrid - 0.5);
      const cv::Point2d d = movedPosition(a, p, size) - movedPosition(b, p, size);
      sum += std::hypot(d.x, d.y);
    }
  return sum / (kGrid * kGrid);
}

RigidImageMotion fitRigidMotion(const std::vector<cv::Point2d>& ref, const std::vector<cv::Point2d>& moved,
                                cv::Size size, const std::vector<double>& weights) {
  if (ref.size() != moved.size()) throw Error("fitRigidMotion", "reference and moved point counts differ");
  if (ref.size() < 2) throw Error("fitRigidMotion", "needs at least 2 correspondences");
  if (!weights.empty() && weights.size() != ref.size()) throw Error("fitRigidMotion", "one weight per point expected");
  const double cx = (size.width - 1) * 0.5, cy = (size.height - 1) * 0.5;
  // Linearised eq. 7.4 in centred coordinates: x' - x = dx + y theta, y' - y = dy - x theta.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const double x = ref[i].x - cx, y = ref[i].y - cy;
    const Eigen::Vector3d rx(1, 0, y), ry(0, 1, -x);
    ata += w * (rx * rx.transpose() + ry * ry.transpose());
    atb += w * (rx * (moved[i].x - ref[i].x) + ry * (moved[i].y - ref[i].y));
  }
  const Eigen::Vector3d sol = ata.ldlt().solve(atb);
  if (!sol.allFinite()) throw Error("fitRigidMotion", "degenerate correspondences");
  return {sol[0], sol[1], sol[2]};
}

RigidImageMotion motionFromCameraRotation(const cv::Matx33d& R0, const cv::Matx33d& Rk, const cv::Matx33d& K,
                                          cv::Size size) {
  const cv::Matx33d toMoved = K * Rk.t() * R0 * K.inv();
  std::vector<cv::Point2d> ref, moved;
  constexpr int kGrid = 5;
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      const cv::Vec3d p((size.width - 1) * i / double(kGrid - 1), (size.height - 1) * j / double(kGrid - 1), 1.0);
      const cv::Vec3d q = toMoved * p;
      if (!(q[2] > 0)) throw Error("motionFromCameraRotation", "the rotation turns the view by 90 degrees or more");
      ref.emplace_back(p[0], p[1]);
      moved.emplace_back(q[0] / q[2], q[1] / q[2]);
    }
  return fitRigidMotion(ref, moved, size);
}

}  // namespace sylva::passability
