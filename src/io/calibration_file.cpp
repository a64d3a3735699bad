// Contract: include/sylva/io/calibration_file.hpp.
#include "sylva/io/calibration_file.hpp"

#include "frame_files.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"

namespace sylva::io {
namespace {

bool hasKeyEndingWith(const CalibrationTable& t, const std::string& tail) {
  for (const auto& entry : t.values)
    if (entry.first.size() >= tail.size() &&
        entry.first.compare(entry.first.size() - tail.size(), tail.size(), tail) == 0)
      return true;
  return false;
}

std::string formatOf(const CalibrationTable& t) {
  if (t.find("P2") != nullptr && t.find("Tr_velo_to_cam") != nullptr) return "kitti-object";
  if (t.find("P2") != nullptr && t.find("Tr") != nullptr) return "kitti-odometry";
  if (t.find("camera_matrix.data") != nullptr) return "ros-camera-info";
  if (const auto* v = t.find("values"); v != nullptr && v->size() == 4 && t.values.size() == 1)
    return "rellis-camera-info";
  if (hasKeyEndingWith(t, "q.w")) {
    if (t.text.find("os1_cloud_node") != std::string::npos) return "rellis-transforms";
    if (t.text.find("lidar-camera:") != std::string::npos) return "sim-transforms";
    return "transforms";
  }
  return "unknown";
}

}  // namespace

CalibrationTable readCalibrationFile(const std::filesystem::path& path) {
  const std::string ext = toLowerAscii(path.extension().string());
  CalibrationTable t;
  if (ext == ".yaml" || ext == ".yml") {
    t = detail::readYamlCalibration(path, "unknown");
  } else {
    try {
      t = detail::readTextCalibration(path, "unknown");
    } catch (const Error& textError) {
      // A YAML camera_info saved as .txt: accept it when the YAML reader finds numbers.
      try {
        t = detail::readYamlCalibration(path, "unknown");
      } catch (const Error&) {
        throw textError;
      }
    }
  }
  t.format = formatOf(t);
  return t;
}

}  // namespace sylva::io
