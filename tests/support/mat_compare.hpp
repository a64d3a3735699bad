// Test helper: exact equality of images (same size, type and every value), for determinism and
// copy-through tests.
#pragma once

#include <opencv2/core.hpp>

#include "sylva/core/multispectral_image.hpp"

namespace sylva::test {

inline bool identical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff.reshape(1)) == 0;
}

// The same bands, each identical.
inline bool identical(const MultispectralImage& a, const MultispectralImage& b) {
  if (a.bands() != b.bands()) return false;
  for (Band band : a.bands())
    if (!identical(a.band(band), b.band(band))) return false;
  return true;
}

}  // namespace sylva::test
