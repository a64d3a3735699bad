// Disparity images in the layouts users hold: ground truth of Middlebury (8-bit PNG/BMP scaled by
// s, PFM), KITTI (16-bit PNG / 256), float TIFF, and measured disparity to correct.
//
// Contract
// - Result: CV_32FC1 disparity in pixels, NaN = unknown. Every reader throws
//   sylva::Error(path, problem) for a missing, corrupt or unsupported file.
// - readDisparity(path, scale): the value stored in the file divided by `scale`.
//   * .pfm: float, no scale by default (1); rows are stored bottom-to-top (flipped on read); a
//     negative header scale means little-endian; colour PF files use their first channel; +-inf
//     and NaN are unknown (Middlebury 2014 writes inf).
//   * float TIFF (CV_32F): scale 1 by default; 0 and non-finite are unknown (Middlebury Cones,
//     the simulator's stereo_*_disparity.tiff, `sylva depth correct`'s own disparity.tiff).
//   * 16-bit PNG: KITTI's 256 by default; 0 is unknown.
//   * 8-bit PNG / BMP (Middlebury): the scale is required (tsukuba 16, venus 8, teddy and cones
//     4, the 2005 third-size scenes 3): scale 0 throws, naming the known values. 0 is unknown.
//     Three equal channels (tsukuba's BMP) read as one; colour disparity files are an error.
//   * scale 0 = the format's default; a negative or non-finite scale throws.
// - `invalid` (optional): a further stored value that means unknown (e.g. -1 of a matcher's
//   output, 65535 of some drivers), compared before scaling. Values <= 0 after scaling are unknown
//   either way (a disparity of 0 is a point at infinity, which no stereo pair measures).
// - readMask(path): CV_8UC1 0/255 (any non-zero grey value, palette entries included, is 255),
//   for Middlebury's mask.bmp / *_mask_nonocc.bmp and Cones' occlusion.png.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <optional>

namespace sylva::io {

cv::Mat readDisparity(const std::filesystem::path& path, double scale = 0.0,
                      std::optional<double> invalid = std::nullopt);
cv::Mat readPfm(const std::filesystem::path& path);  // raw float values, top row first
cv::Mat readMask(const std::filesystem::path& path);

}  // namespace sylva::io
