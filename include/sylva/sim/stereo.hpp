// Stereo renderer (dissertation §2.5): a rectified pair of identical pinhole cameras with ground
// truth disparity and depth, for block-matching depth and the fitting-plane correction (§2.5.1).
//
// Contract
// - Geometry: the left camera is the reference (StereoModel::left, pose camera -> world). The right
//   camera has the same intrinsics and orientation, its centre displaced by baselineM along the
//   left camera's +x axis (to the right): an ideally rectified pair — epipolar lines are image
//   rows, a point at z-depth Z (left frame) appears at u_right = u_left - d with
//   d = fx * B / Z (pixels). No lens distortion, no rectification resampling needed.
// - Images: both views are rendered by renderCamera with CameraParams::worldTexture forced on
//   (view-independent fine texture on the ground and solid objects, so block matching has
//   texture), the same shading seed, and independent sensor noise (left / right view on frame
//   streams kStereoLeftStream ^ frame / kStereoRightStream ^ frame, also independent of the rig
//   camera's noise). Foliage is a turbid medium whose leaf hits are drawn per ray, so
//   foliage is not photo-consistent between the views (known limit, docs/simulator.md).
// - Ground truth (left-referenced): disparity = fx * B / Z (CV_32F pixels, 0 for sky / Z = inf),
//   depth = Z (left CameraFrame::depth), classIds / instanceIds of the left view, and occluded
//   (CV_8U 255 where the left pixel's surface point is hidden or outside the right view: the right
//   view's depth at the nearest pixel of u - d differs by more than 2 % + 2 cm, or u - d < 0).
// - Deterministic for (scene, model, params, seed, frame) whatever the thread count.
// - Cost: two renderCamera calls (2 x pixels primary + shadow rays) + O(pixels).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>

#include "sylva/sim/camera.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::sim {

inline constexpr std::uint64_t kStereoLeftStream = 0x534Cull << 48;   // frame-key offset of the left view
inline constexpr std::uint64_t kStereoRightStream = 0x5352ull << 48;  // frame-key offset of the right view

struct StereoModel {
  CameraModel left;          // reference camera; its pose is the rig pose
  double baselineM = 0.14;   // Tyzx DeepSea options 3, 6, 8, 14 cm (Table 2.2)
  // 640x480, horizontal field of view (Tyzx lens options 40, 62, 83 degrees), baseline.
  static StereoModel standard(double hfovDeg = 62.0, double baselineM = 0.14);
  CameraModel right() const;  // same intrinsics, centre at left + R * (B, 0, 0)
  double disparityAt(double zDepthM) const noexcept { return left.fx * baselineM / zDepthM; }
  void validate() const;      // throws sylva::Error("stereo.<field>", ...)
};

struct StereoFrame {
  CameraFrame left, right;    // both views with their own truth (depth, class, instance)
  cv::Mat disparity;          // CV_32F fx B / Z of the left view, 0 = sky
  cv::Mat occluded;           // CV_8U 255 = not visible in the right view
};

StereoFrame renderStereo(const Scene& scene, const StereoModel& model, const CameraParams& params,
                         const synth::BandTable& table, std::uint64_t seed, std::uint64_t frame = 0);

// Files of one frame in `dir` (atomic):
//   stereo_NNNN_left.png, stereo_NNNN_right.png   BGR colour views (8/16-bit as CameraParams)
//   stereo_NNNN_disparity.tiff   float32 GT disparity of the left view, pixels (0 = sky)
//   stereo_NNNN_depth.tiff       float32 GT z-depth of the left view, m (+inf = sky)
//   stereo_NNNN_right_depth.tiff float32 GT z-depth of the right view
//   stereo_NNNN_occlusion.png    255 = left pixel not visible in the right view
//   stereo_NNNN_labels.png / _class.png / _instance.png   left-view class colours / ids
void writeStereoFrame(const std::filesystem::path& dir, int frameIndex, const StereoFrame& frame);
// stereo_calib.txt (KITTI layout: P0 = K [I | 0] left, P1 = K [I | -fx B 0 0]^T right,
// R0_rect = I, baseline: B) and stereo_calib.yaml (K, baseline, image size), once per run.
void writeStereoCalib(const std::filesystem::path& dir, const StereoModel& model);

}  // namespace sylva::sim
