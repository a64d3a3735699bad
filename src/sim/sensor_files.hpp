// Internal helpers shared by the MultiCam and stereo writers (not installed): frame tags and the
// colour-image + truth files of a sim::CameraFrame.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "sylva/sim/camera.hpp"

namespace sylva::sim::detail {

inline std::string frameTag(int k) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", k);
  return buf;
}

inline std::string yamlNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// "[fx, 0, cx, 0, fy, cy, 0, 0, 1]" of a camera model.
std::string yamlCameraMatrix(const CameraModel& c);

// dir/rgbName (BGR, 8/16-bit as the frame), and unless truthPrefix is empty: <truthPrefix>_labels.png,
// _class.png, _instance.png (16-bit), _depth.tiff (float32 z-depth, +inf sky). Atomic writes.
void writeColourFiles(const std::filesystem::path& dir, const std::string& rgbName, const std::string& truthPrefix,
                      const CameraFrame& frame);

}  // namespace sylva::sim::detail
