// Helpers for the calibration tests: the io tests' scratch folder and error helper, a text file
// written into a scratch folder, and a small forward-looking rig.
#pragma once

#include <filesystem>
#include <string>

#include "../io/frame_test_util.hpp"
#include "../io/io_test_util.hpp"
#include "sylva/calibration/rig.hpp"

namespace sylva::test {

inline std::filesystem::path writeCalib(const ScratchDir& dir, const std::string& name,
                                        const std::string& text) {
  writeText(dir / name, text);
  return dir / name;
}

// A camera looking along the lidar's x axis (lidar x forward, y left, z up -> camera z, -x, -y).
inline calibration::Rig forwardRig(int width, int height, double f) {
  calibration::Rig rig;
  rig.camera.width = width;
  rig.camera.height = height;
  rig.camera.fx = rig.camera.fy = f;
  rig.camera.cx = (width - 1) / 2.0;
  rig.camera.cy = (height - 1) / 2.0;
  rig.lidarToCamera.R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return rig;
}

}  // namespace sylva::test
