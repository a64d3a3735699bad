// Inputs of `sylva passable` / `eval passable` / `bench passable`: a folder of blow frames.
//
// - A simulator run (`sylva synth scene --wind K`, recognised by its motion.yaml): the frames are
//   camera_NNNN_rgb.png (+ _nir.png, _depth.tiff), the blow start and frame count come from
//   motion.yaml, the intrinsics from calib.txt (P2), the camera poses from poses.txt and the
//   blower's pose from motion.yaml's blower_to_world.
// - A plain folder: every image file (png, jpg, jpeg, bmp, tif, tiff) whose name, digits removed,
//   is the most common such stem (so Wallflower's b00000.bmp ... are the frames and its
//   hand_segmented_00247.BMP is not), in name order.
// - IMU file (--imu): a pose file of 12 numbers per line (camera -> world 3 x 4, row major: the
//   simulator's poses.txt stands in for an IMU; needs the intrinsics of calib.txt in the frames
//   folder) or a CSV with a header naming dx, dy, theta (our motion.csv); one entry per frame of
//   the folder, else Error(file, "... entries for ... frames").
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sylva/passability/image_motion.hpp"

namespace sylva::cli {

struct BlowFolder {
  std::filesystem::path dir;
  std::vector<std::filesystem::path> frames;  // colour frames, in order
  std::vector<std::filesystem::path> nir;     // simulator: one NIR file per frame (else empty)
  std::vector<std::filesystem::path> depth;   // simulator: one depth TIFF per frame (else empty)
  bool simulator = false;
  std::optional<int> blowStart;               // motion.yaml start_frame
  std::optional<cv::Matx33d> intrinsics;      // calib.txt P2
  std::vector<cv::Matx34d> poses;             // poses.txt (camera -> world), one per frame
  std::optional<cv::Matx34d> blowerToWorld;   // motion.yaml
};

BlowFolder scanBlowFolder(const std::filesystem::path& dir);

// The selected window [first, first + before + after) of the folder.
struct BlowWindow {
  int first = 0, before = 0, after = 0;
  int blowStart() const { return first + before; }
};
// Options override the folder's manifest; a plain folder needs all three. Throws Error(option or
// folder, ...) for missing values or a window that does not fit the folder's frames.
BlowWindow chooseWindow(const BlowFolder& folder, std::optional<int> before, std::optional<int> after,
                        std::optional<int> blowStart);

// One motion per frame of the folder, relative to frame `first`, in a frame of `size`.
std::vector<passability::RigidImageMotion> readImuFile(const std::filesystem::path& file, const BlowFolder& folder,
                                                       int first, cv::Size size);

// The 12 numbers of a 3 x 4 row-major matrix line (throws Error(file, ...) otherwise).
cv::Matx34d parseMatrix34(const std::string& text, const std::filesystem::path& file);

}  // namespace sylva::cli
