// Internal pieces shared by the texture sources (src/features/gabor_*.cpp, texture_regions.cpp,
// unstructured_*.cpp, hwogf.cpp); not installed. Contract of the public API: texture.hpp.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "sylva/core/segmentation.hpp"

namespace sylva::features::detail {

// Fixed row strips for the per-pixel region steps: results never depend on the thread count.
constexpr int kStripRows = 16;

// body(y0, y1) for every strip of `height` rows, in parallel.
template <class Sink>
void forStrips(int height, const Sink& body) {
  const int strips = (height + kStripRows - 1) / kStripRows;
  cv::parallel_for_(cv::Range(0, strips), [&](const cv::Range& range) {
    for (int s = range.start; s < range.end; ++s)
      body(s * kStripRows, std::min(height, (s + 1) * kStripRows));
  });
}

// Per-region sums of E (CV_32FC(N)) in double, raster order (deterministic); checks label ranges.
void regionEnergySums(const cv::Mat& energy, const Segmentation& regions, int N, std::vector<double>& sums,
                      std::vector<std::int64_t>& counts);
// Per-region mean energy per orientation and the orientation of the largest mean.
void regionMeans(const std::vector<double>& sums, const std::vector<std::int64_t>& counts, int N,
                 std::vector<float>& means, std::vector<int>& orientation);

// Written where a pixel has no superpixel (label < 0): no texture value is defined there.
inline constexpr float kNoTexture = std::numeric_limits<float>::quiet_NaN();

}  // namespace sylva::features::detail
