// libFuzzer target: arbitrary bytes as a disparity file (io/disparity_io.hpp). The first byte picks
// the file name's extension (.pfm, .png, .tiff, .bmp) and the scale (0 = the format's default, or
// 1..16); the rest is the file. Every outcome must be a CV_32FC1 disparity whose values are NaN or
// > 0, or sylva::Error. Build and run: see fuzz/README.md.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <opencv2/core.hpp>

#include "fuzz_temp.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/disparity_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".pfm", ".png", ".tiff", ".bmp"};
  const std::string name = std::string("disparity") + kExtensions[data[0] & 3];
  const double scale = (data[0] >> 2) & 15;
  const auto path = sylva::fuzz::writeInput(name, data + 1, size - 1);
  try {
    const cv::Mat d = sylva::io::readDisparity(path, scale);
    if (d.empty() || d.type() != CV_32FC1) std::abort();
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x) {
        const float v = d.at<float>(y, x);
        if (!std::isnan(v) && !(v > 0.0f)) std::abort();  // unknown is NaN, known is > 0
      }
  } catch (const sylva::Error&) {
  }
  return 0;
}
