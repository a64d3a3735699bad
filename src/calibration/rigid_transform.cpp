// Contract: include/sylva/calibration/rigid_transform.hpp.
#include "sylva/calibration/rigid_transform.hpp"

#include <Eigen/Geometry>

#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva::calibration {

RigidTransform RigidTransform::fromQuaternion(double w, double x, double y, double z,
                                              const Eigen::Vector3d& t,
                                              const std::string& subject) {
  const double norm = std::sqrt(w * w + x * x + y * y + z * z);
  if (!std::isfinite(norm) || norm < 1e-9) throw Error(subject, "quaternion is zero or not finite");
  RigidTransform T;
  T.R = Eigen::Quaterniond(w / norm, x / norm, y / norm, z / norm).toRotationMatrix();
  T.t = t;
  T.validate(subject);
  return T;
}

RigidTransform RigidTransform::fromRowMajor34(const std::vector<double>& m,
                                              const std::string& subject) {
  if (m.size() != 12)
    throw Error(subject,
                "expected 12 numbers for a 3x4 [R | t], found " + std::to_string(m.size()));
  RigidTransform T;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.R(r, c) = m[static_cast<std::size_t>(4 * r + c)];
    T.t(r) = m[static_cast<std::size_t>(4 * r + 3)];
  }
  T.validate(subject);
  return T;
}

RigidTransform RigidTransform::inverse() const {
  const Eigen::Matrix3d Rt = R.transpose();
  return {Rt, -(Rt * t)};
}

void RigidTransform::validate(const std::string& subject) const {
  if (!R.allFinite() || !t.allFinite()) throw Error(subject, "transform holds a non-finite number");
  const double orthoError = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  if (orthoError > 1e-3 || std::abs(det - 1.0) > 1e-3)
    throw Error(subject, "rotation is not a rotation matrix (singular or not orthonormal: det " +
                             std::to_string(det) + ")");
}

}  // namespace sylva::calibration
