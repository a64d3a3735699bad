// MultispectralImage — co-registered red/green/blue/NIR planes of one size.
//
// Contract
// - Every present band is a CV_32FC1 plane of size(); absent bands are empty cv::Mat.
// - Values stay in the *source's* units (raw digital numbers: 0..255 for 8-bit files, 0..65535 for
//   16-bit files, reflectance for float files). sourceMax() is the full-scale value of that source
//   (255, 65535, 1.0), so normalised() = value / sourceMax() lies in [0, 1]. Indices that need a
//   particular scale (MNDVI's log term is defined on 8-bit digital numbers, §6.4) rescale from it
//   explicitly — nothing in sylva guesses the scale from pixel values.
// - validMask() is optional: empty means every pixel is valid; otherwise CV_8UC1 of size(),
//   non-zero = valid. Invalid pixels get NaN in every index.
// - Planes share data on copy (cv::Mat semantics); call clone() for a deep copy.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <vector>

#include "sylva/core/band.hpp"

namespace sylva {

class MultispectralImage {
 public:
  MultispectralImage() = default;
  // An image of the given size with no bands yet. sourceMax must be > 0.
  MultispectralImage(cv::Size size, double sourceMax);

  cv::Size size() const noexcept { return size_; }
  int rows() const noexcept { return size_.height; }
  int cols() const noexcept { return size_.width; }
  bool empty() const noexcept { return size_.area() == 0; }
  double sourceMax() const noexcept { return sourceMax_; }

  bool has(Band band) const noexcept { return !planes_[static_cast<int>(band)].empty(); }
  // Red, green and blue all present (a colour image, with or without NIR).
  bool hasRgb() const noexcept { return has(Band::Red) && has(Band::Green) && has(Band::Blue); }
  // The bands present, in kAllBands order.
  std::vector<Band> bands() const;

  // The plane in source units. Throws sylva::Error("<band>", "band is absent") when missing.
  const cv::Mat& band(Band band) const;
  // The plane divided by sourceMax() (a new CV_32FC1 matrix).
  cv::Mat normalised(Band band) const;

  // Stores a plane. Any single-channel depth is accepted and converted to CV_32F; the size must
  // equal size() (throws sylva::Error naming the band otherwise). An empty Mat removes the band.
  void setBand(Band band, const cv::Mat& plane);

  const cv::Mat& validMask() const noexcept { return valid_; }
  // CV_8UC1 of size(), non-zero = valid; empty clears it.
  void setValidMask(const cv::Mat& mask);

  MultispectralImage clone() const;

 private:
  cv::Size size_{0, 0};
  double sourceMax_ = 1.0;
  std::array<cv::Mat, kBandCount> planes_;
  cv::Mat valid_;
};

}  // namespace sylva
