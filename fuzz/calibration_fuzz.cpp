// libFuzzer target: arbitrary bytes as a calibration file (io::readCalibrationFile), turned into a
// rig (calibration::rigFromTables) alone and together with a valid camera_info, then used to
// project a few points. The first byte picks the file name (calib.txt, camera_info.txt,
// transforms.yaml, camera_info.yaml); the rest is the file.
// Every outcome must be a rig whose camera and transform validate, or a sylva::Error; a projection
// never writes outside its image. Build and run: see fuzz/README.md.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_temp.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/calibration_file.hpp"

namespace {

const char* const kNames[] = {"calib.txt", "camera_info.txt", "transforms.yaml",
                              "camera_info.yaml"};

const sylva::CalibrationTable& validCameraInfo() {
  static const sylva::CalibrationTable t = [] {
    const std::string text =
        "image_width: 64\nimage_height: 48\ncamera_matrix:\n  data: [50, 0, 32, 0, 50, 24, 0, 0, "
        "1]\n"
        "distortion_coefficients:\n  data: [-0.2, 0.05, 0, 0, 0]\n";
    const auto p = sylva::fuzz::writeInput(
        "valid_camera_info.yaml", reinterpret_cast<const uint8_t*>(text.data()), text.size());
    return sylva::io::readCalibrationFile(p);
  }();
  return t;
}

void useRig(const sylva::calibration::Rig& rig) {
  rig.camera.validate("fuzz");
  rig.lidarToCamera.validate("fuzz");
  if (rig.camera.width <= 0 || rig.camera.height <= 0) std::abort();
  sylva::PointCloud cloud;
  for (int i = 0; i < 50; ++i)
    cloud.push(static_cast<float>(i % 7 - 3), static_cast<float>(i % 5 - 2),
               static_cast<float>(i % 11 - 5));
  const sylva::calibration::CloudProjection p = sylva::calibration::projectCloud(cloud, rig);
  const std::int32_t pixels = rig.camera.width * rig.camera.height;
  for (std::int32_t px : p.pixel)
    if (px < -1 || px >= pixels) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0 || size > 4096) return 0;
  const auto path = sylva::fuzz::writeInput(kNames[data[0] % 4], data + 1, size - 1);
  try {
    const sylva::CalibrationTable t = sylva::io::readCalibrationFile(path);
    for (const bool withInfo : {false, true}) {
      try {
        std::vector<const sylva::CalibrationTable*> tables{&t};
        if (withInfo) tables.push_back(&validCameraInfo());
        useRig(sylva::calibration::rigFromTables(tables, {64, 48}));
      } catch (const sylva::Error&) {
      }
    }
  } catch (const sylva::Error&) {
  }
  return 0;
}
