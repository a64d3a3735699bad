// Contract: include/sylva/calibration/rig.hpp.
#include "sylva/calibration/rig.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "sylva/core/error.hpp"

namespace sylva::calibration {
namespace {

const std::vector<double>& requireValues(const CalibrationTable& t, const std::string& key,
                                         std::size_t count) {
  const std::vector<double>* v = t.find(key);
  if (v == nullptr) throw Error(t.source, "missing " + key);
  if (v->size() != count)
    throw Error(t.source, key + ": expected " + std::to_string(count) + " numbers, found " +
                              std::to_string(v->size()));
  for (double d : *v)
    if (!std::isfinite(d)) throw Error(t.source, key + " holds a non-finite number");
  return *v;
}

double requireScalar(const CalibrationTable& t, const std::string& key) {
  return requireValues(t, key, 1)[0];
}

// P = [K | k] of a rectified KITTI camera: K must be upper triangular with K(2,2) = 1.
struct KittiProjection {
  PinholeCamera camera;
  Eigen::Vector3d offset;  // K^-1 k: the camera's position term in the rectified frame
};

KittiProjection kittiProjection(const CalibrationTable& t, const std::string& key) {
  const std::vector<double>& P = requireValues(t, key, 12);
  if (P[4] != 0 || P[8] != 0 || P[9] != 0 || std::abs(P[10] - 1.0) > 1e-9 || P[1] != 0)
    throw Error(
        t.source,
        key + " is not a rectified projection matrix [K | k] (K upper triangular, no skew)");
  KittiProjection out;
  out.camera.fx = P[0];
  out.camera.cx = P[2];
  out.camera.fy = P[5];
  out.camera.cy = P[6];
  out.camera.validate(t.source);
  const Eigen::Vector3d k(P[3], P[7], P[11]);
  // Solve K x = k for the upper-triangular K = [fx 0 cx; 0 fy cy; 0 0 1].
  out.offset.z() = k.z();
  out.offset.y() = (k.y() - out.camera.cy * out.offset.z()) / out.camera.fy;
  out.offset.x() = (k.x() - out.camera.cx * out.offset.z()) / out.camera.fx;
  return out;
}

bool isSimulator(const CalibrationTable& t) {
  return t.format.rfind("sim-", 0) == 0 || t.text.find("sylva_sim_camera") != std::string::npos;
}

// The key prefix of a "<pair>.q.w" entry, or nullopt.
std::optional<std::string> quaternionPrefix(const CalibrationTable& t) {
  for (const auto& [key, v] : t.values) {
    const std::string tail = "q.w";
    if (key.size() >= tail.size() && key.compare(key.size() - tail.size(), tail.size(), tail) == 0)
      return key.substr(0, key.size() - tail.size());
  }
  return std::nullopt;
}

struct Parts {
  std::optional<PinholeCamera> infoCamera, kittiCamera;
  std::string infoSource, kittiSource;
  std::optional<RigidTransform> yamlTransform, kittiTransform;
  std::string yamlSource;
  bool simulator = false;
};

void readTable(const CalibrationTable& t, const RigOptions& options, Parts& parts) {
  bool used = false;
  parts.simulator = parts.simulator || isSimulator(t);
  if (t.find("Tr_velo_to_cam") != nullptr || t.find("Tr") != nullptr || t.find("P2") != nullptr) {
    const KittiProjection p2 = kittiProjection(t, "P2");
    parts.kittiCamera = p2.camera;
    parts.kittiSource = t.source;
    RigidTransform offset;
    offset.t = p2.offset;
    if (t.find("Tr_velo_to_cam") != nullptr) {
      RigidTransform rect;
      if (t.find("R0_rect") != nullptr) {
        const std::vector<double>& r = requireValues(t, "R0_rect", 9);
        for (int i = 0; i < 9; ++i) rect.R(i / 3, i % 3) = r[static_cast<std::size_t>(i)];
        rect.validate(t.source + ": R0_rect");
      }
      parts.kittiTransform = offset * rect *
                             RigidTransform::fromRowMajor34(requireValues(t, "Tr_velo_to_cam", 12),
                                                            t.source + ": Tr_velo_to_cam");
    } else if (t.find("Tr") != nullptr) {
      parts.kittiTransform =
          offset * RigidTransform::fromRowMajor34(requireValues(t, "Tr", 12), t.source + ": Tr");
    }
    used = true;
  }
  if (t.find("camera_matrix.data") != nullptr) {
    const std::vector<double>& K = requireValues(t, "camera_matrix.data", 9);
    PinholeCamera c;
    c.fx = K[0];
    c.cx = K[2];
    c.fy = K[4];
    c.cy = K[5];
    if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
      throw Error(t.source, "camera_matrix is not [fx 0 cx; 0 fy cy; 0 0 1]");
    if (t.find("image_width") != nullptr)
      c.width = static_cast<int>(requireScalar(t, "image_width"));
    if (t.find("image_height") != nullptr)
      c.height = static_cast<int>(requireScalar(t, "image_height"));
    if (const std::vector<double>* d = t.find("distortion_coefficients.data")) {
      if (d->size() > 5 && std::any_of(d->begin() + 5, d->end(), [](double v) { return v != 0; }))
        throw Error(
            t.source,
            "distortion beyond plumb_bob's 5 coefficients (k1 k2 p1 p2 k3) is not supported");
      double* dst[5] = {&c.k1, &c.k2, &c.p1, &c.p2, &c.k3};
      for (std::size_t i = 0; i < d->size() && i < 5; ++i) *dst[i] = (*d)[i];
    }
    c.validate(t.source);
    parts.infoCamera = c;
    parts.infoSource = t.source;
    used = true;
  }
  if (const std::vector<double>* v = t.find("values");
      v != nullptr && v->size() == 4 && t.values.size() == 1) {
    PinholeCamera c;
    c.fx = (*v)[0];
    c.fy = (*v)[1];
    c.cx = (*v)[2];
    c.cy = (*v)[3];
    c.validate(t.source);
    parts.infoCamera = c;
    parts.infoSource = t.source;
    used = true;
  }
  if (const auto prefix = quaternionPrefix(t)) {
    const std::string& p = *prefix;
    // One key at a time, so the first missing key (in q w x y z, t x y z order) is the one named.
    double q[4], tr[3];
    const char* qKeys[4] = {"q.w", "q.x", "q.y", "q.z"};
    const char* tKeys[3] = {"t.x", "t.y", "t.z"};
    for (int i = 0; i < 4; ++i) q[i] = requireScalar(t, p + qKeys[i]);
    for (int i = 0; i < 3; ++i) tr[i] = requireScalar(t, p + tKeys[i]);
    RigidTransform T = RigidTransform::fromQuaternion(
        q[0], q[1], q[2], q[3], Eigen::Vector3d(tr[0], tr[1], tr[2]), t.source);
    const bool rellis =
        t.format == "rellis-transforms" || p.find("os1_cloud_node") != std::string::npos;
    if (rellis && options.rellisDirection == TransformDirection::Inverted) T = T.inverse();
    parts.yamlTransform = T;
    parts.yamlSource = t.source;
    used = true;
  }
  if (!used)
    throw Error(t.source,
                "not a camera or lidar calibration (expected KITTI P2 + Tr / Tr_velo_to_cam, a ROS "
                "camera_info, 'fx fy cx cy', or a q/t transforms.yaml)");
}

}  // namespace

Rig rigFromTables(const std::vector<const CalibrationTable*>& tables, cv::Size imageSize,
                  const std::string& imageSubject, const RigOptions& options) {
  if (tables.empty()) throw Error("calibration", "no calibration file");
  Parts parts;
  for (const CalibrationTable* t : tables) readTable(*t, options, parts);
  const std::string first = tables.front()->source;
  Rig rig;
  if (parts.infoCamera) {
    rig.camera = *parts.infoCamera;
    rig.cameraSource = parts.infoSource;
  } else if (parts.kittiCamera) {
    rig.camera = *parts.kittiCamera;
    rig.cameraSource = parts.kittiSource;
  } else {
    throw Error(first, "no camera intrinsics (add the camera_info file)");
  }
  if (parts.yamlTransform) {
    rig.lidarToCamera = *parts.yamlTransform;
    rig.transformSource = parts.yamlSource;
  } else if (parts.kittiTransform) {
    rig.lidarToCamera = *parts.kittiTransform;
    rig.transformSource = parts.kittiSource;
  } else {
    throw Error(first,
                "no lidar -> camera transform (expected Tr_velo_to_cam, Tr or a transforms.yaml)");
  }
  if (parts.simulator) {
    rig.camera.cx -= 0.5;
    rig.camera.cy -= 0.5;
  }
  if (imageSize.width > 0 && imageSize.height > 0) {
    if (rig.camera.width > 0 && rig.camera.size() != imageSize)
      throw Error(imageSubject, "image is " + std::to_string(imageSize.width) + "x" +
                                    std::to_string(imageSize.height) + " but " + rig.cameraSource +
                                    " says " + std::to_string(rig.camera.width) + "x" +
                                    std::to_string(rig.camera.height));
    rig.camera.width = imageSize.width;
    rig.camera.height = imageSize.height;
  }
  return rig;
}

void attachRig(Frame& frame, const RigOptions& options) {
  std::vector<const CalibrationTable*> tables;
  for (const char* role : {"camera_lidar", "camera", "lidar_to_camera"})
    if (const CalibrationTable* t = frame.calibration.find(role)) tables.push_back(t);
  if (tables.empty()) throw Error(frame.id, "frame has no camera + lidar calibration");
  cv::Size size;
  std::string subject = frame.id;
  if (const CameraImage* cam = frame.camera()) {
    size = cam->image.size();
    subject = cam->source;
  }
  frame.calibration.rig =
      std::make_shared<const Rig>(rigFromTables(tables, size, subject, options));
}

const char* directionName(TransformDirection d) noexcept {
  return d == TransformDirection::AsWritten ? "as-written" : "inverted";
}

TransformDirection parseDirection(const std::string& text, const std::string& subject) {
  if (text == "as-written") return TransformDirection::AsWritten;
  if (text == "inverted") return TransformDirection::Inverted;
  throw Error(subject, "expected as-written or inverted, got '" + text + "'");
}

}  // namespace sylva::calibration
