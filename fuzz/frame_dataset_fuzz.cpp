// libFuzzer target: arbitrary bytes as one file of a frame dataset (io/frame_dataset.hpp). The
// first byte picks the file: 0 KITTI calib.txt (loadFrame calibration), 1 Middlebury .flo of a
// simulator camera (loadFrame camera + motion), 2 the simulator's ontology.csv (open), 3 its
// multicam_calib.yaml (loadFrame PMD), 4 SemanticKITTI's semantic-kitti.yaml (open). The rest of
// the dataset is small and valid, so the bytes decide the outcome: a frame or a sylva::Error.
// Checks: a loaded flow has the camera's size; a loaded calibration has at least one row.
// Build and run: see fuzz/README.md.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "fuzz_temp.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/frame_dataset.hpp"

namespace {

namespace fs = std::filesystem;

void writeBytes(const fs::path& p, const uint8_t* data, size_t size) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

void writeText(const fs::path& p, const std::string& text) {
  writeBytes(p, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

// A 4 x 3 simulator camera frame (rgb + nir) and PMD samples, valid.
void writeSimRun(const fs::path& dir) {
  fs::create_directories(dir);
  cv::imwrite((dir / "camera_0000_rgb.png").string(), cv::Mat(3, 4, CV_8UC3, cv::Scalar(10, 20, 30)));
  cv::imwrite((dir / "camera_0000_nir.png").string(), cv::Mat(3, 4, CV_8UC1, cv::Scalar(40)));
  for (int k = 1; k <= 4; ++k)
    cv::imwrite((dir / ("multicam_0000_pmd_a" + std::to_string(k) + ".tiff")).string(),
                cv::Mat(3, 4, CV_32FC1, cv::Scalar(100.0 * k)));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const int which = data[0] % 5;
  ++data;
  --size;
  const fs::path root = sylva::fuzz::scratchDir() / "frames";
  fs::remove_all(root);
  try {
    if (which == 0) {
      writeBytes(root / "calib" / "000000.txt", data, size);
      const auto ds = sylva::io::openFrameDataset("kitti:" + root.string());
      const sylva::Frame f = sylva::io::loadFrame(ds, ds.items.front(), sylva::Sensor::Calibration);
      if (f.calibration.find("camera_lidar") == nullptr || f.calibration.find("camera_lidar")->values.empty()) std::abort();
    } else if (which == 1) {
      writeSimRun(root);
      writeBytes(root / "camera_0000_flow.flo", data, size);
      const auto ds = sylva::io::openFrameDataset("sim:" + root.string());
      const sylva::Frame f = sylva::io::loadFrame(ds, ds.items.front(), sylva::Sensor::Camera | sylva::Sensor::Motion);
      if (!f.cameras.at(0).motion || f.cameras[0].motion->flow.size() != cv::Size(4, 3)) std::abort();
    } else if (which == 2) {
      writeSimRun(root);
      writeBytes(root / "ontology.csv", data, size);
      const auto ds = sylva::io::openFrameDataset("sim:" + root.string());
      if (ds.items.size() != 1) std::abort();
    } else if (which == 3) {
      writeSimRun(root);
      writeBytes(root / "multicam_calib.yaml", data, size);
      const auto ds = sylva::io::openFrameDataset("sim:" + root.string());
      const sylva::Frame f = sylva::io::loadFrame(ds, ds.items.front(), sylva::Sensor::Pmd);
      if (!f.pmd || f.pmd->size() != cv::Size(4, 3)) std::abort();
    } else {
      writeText(root / "sequences" / "00" / "velodyne" / "000000.bin", std::string(16, '\0'));
      writeBytes(root / "semantic-kitti.yaml", data, size);
      const auto ds = sylva::io::openFrameDataset("semantickitti:" + root.string());
      if (ds.items.size() != 1) std::abort();
    }
  } catch (const sylva::Error&) {
    return 0;  // rejected with a clear error: fine
  }
  return 0;
}
