// RigidTransform — a rotation and translation, p' = R p + t (metres), used for lidar -> camera.
//
// Contract
// - R is a proper rotation: validate(subject) rejects non-finite entries and a matrix that is not
//   orthonormal with determinant +1 (tolerance 1e-3 on R^T R - I, enough for the 6-7 significant
//   digits of KITTI / RELLIS files) — a singular or scaled "rotation" is an error naming subject.
// - fromQuaternion(w, x, y, z, t): Hamilton convention (the one of ROS / Eigen / RELLIS-3D's
//   transforms.yaml); the quaternion is normalised; a zero or non-finite one is an error.
// - fromRowMajor34(12 numbers): [R | t] row by row (KITTI Tr_velo_to_cam, Tr).
// - a * b applies b first: (a * b).apply(p) = a.apply(b.apply(p)).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sylva::calibration {

struct RigidTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  static RigidTransform fromQuaternion(double w, double x, double y, double z,
                                       const Eigen::Vector3d& t, const std::string& subject);
  static RigidTransform fromRowMajor34(const std::vector<double>& m, const std::string& subject);

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return R * p + t; }
  RigidTransform inverse() const;
  RigidTransform operator*(const RigidTransform& b) const { return {R * b.R, R * b.t + t}; }

  void validate(const std::string& subject) const;
};

}  // namespace sylva::calibration
