// Frame accessors and sensor-set names. Contract: include/sylva/core/frame.hpp.
#include "sylva/core/frame.hpp"

#include <string>

#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"

namespace sylva {
namespace {

constexpr std::array<Sensor, 7> kSensors = {Sensor::Camera, Sensor::Lidar,  Sensor::Pmd,
                                            Sensor::Stereo, Sensor::Truth,  Sensor::Motion,
                                            Sensor::Calibration};

std::string_view trimSpaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::string_view sensorName(Sensor sensor) noexcept {
  switch (sensor) {
    case Sensor::Camera: return "camera";
    case Sensor::Lidar: return "lidar";
    case Sensor::Pmd: return "pmd";
    case Sensor::Stereo: return "stereo";
    case Sensor::Truth: return "truth";
    case Sensor::Motion: return "motion";
    case Sensor::Calibration: return "calibration";
  }
  return "unknown";
}

std::string toString(SensorSet set) {
  std::string out;
  for (Sensor s : kSensors)
    if (set.has(s)) out += (out.empty() ? "" : ",") + std::string(sensorName(s));
  return out;
}

SensorSet parseSensorSet(std::string_view list) {
  SensorSet out;
  std::string_view rest = list;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string name = toLowerAscii(trimSpaces(rest.substr(0, comma)));
    if (name == "all") {
      out |= SensorSet::all();
    } else {
      bool found = false;
      for (Sensor s : kSensors) {
        if (name == sensorName(s)) {
          out |= s;
          found = true;
        }
      }
      if (!found)
        throw Error("sensors", "unknown sensor '" + name +
                                   "' (known: all, camera, lidar, pmd, stereo, truth, motion, calibration)");
    }
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return out;
}

std::string_view scanOrderName(ScanOrder order) noexcept {
  switch (order) {
    case ScanOrder::Unknown: return "unknown";
    case ScanOrder::Organised: return "organised";
    case ScanOrder::OusterColumnMajor: return "ouster-column-major";
    case ScanOrder::KittiLaserOrder: return "kitti-laser-order";
  }
  return "unknown";
}

const std::vector<double>* CalibrationTable::find(const std::string& key) const noexcept {
  const auto it = values.find(key);
  return it == values.end() ? nullptr : &it->second;
}

const CalibrationTable* Calibration::find(const std::string& role) const noexcept {
  const auto it = tables.find(role);
  return it == tables.end() ? nullptr : &it->second;
}

SensorSet Frame::sensors() const {
  SensorSet out;
  bool truth = false;
  for (const CameraImage& c : cameras) {
    out |= Sensor::Camera;
    if (c.truth && !c.truth->empty()) truth = true;
    if (c.motion && !c.motion->empty()) out |= Sensor::Motion;
  }
  for (const LidarSweep& s : scans) {
    out |= Sensor::Lidar;
    if (s.cloud.hasLabels()) truth = true;
  }
  if (pmd) {
    out |= Sensor::Pmd;
    if (pmd->truth) truth = true;
  }
  if (stereo) {
    out |= Sensor::Stereo;
    if (stereo->truth) truth = true;
  }
  if (truth) out |= Sensor::Truth;
  if (!calibration.empty()) out |= Sensor::Calibration;
  return out;
}

const CameraImage* Frame::camera(std::string_view name) const noexcept {
  for (const CameraImage& c : cameras)
    if (name.empty() || c.name == name) return &c;
  return nullptr;
}

const LidarSweep* Frame::scan(std::string_view name) const noexcept {
  for (const LidarSweep& s : scans)
    if (name.empty() || s.name == name) return &s;
  return nullptr;
}

}  // namespace sylva
