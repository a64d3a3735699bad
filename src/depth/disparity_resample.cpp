// NaN-aware bilinear resampling of disparity maps between grids (disparity_resample.hpp).
#include "sylva/depth/disparity_resample.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"

namespace sylva::depth {

cv::Mat resampleDisparity(const cv::Mat& disparity, cv::Size size) {
  if (disparity.empty() || disparity.type() != CV_32FC1)
    throw Error("disparity", "expected a non-empty CV_32FC1 disparity map");
  if (size.width <= 0 || size.height <= 0) throw Error("disparity", "the target grid is empty");
  // Known values (0 where unknown) and their weights, resampled separately: the ratio is the mean
  // of the known neighbours only.
  cv::Mat values(disparity.size(), CV_32FC1), weights(disparity.size(), CV_32FC1);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    float* v = values.ptr<float>(y);
    float* w = weights.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      const bool known = std::isfinite(d[x]) && d[x] > 0;
      v[x] = known ? d[x] : 0.0f;
      w[x] = known ? 1.0f : 0.0f;
    }
  }
  cv::Mat valuesOut, weightsOut;
  cv::resize(values, valuesOut, size, 0, 0, cv::INTER_LINEAR);
  cv::resize(weights, weightsOut, size, 0, 0, cv::INTER_LINEAR);
  const float gain = static_cast<float>(size.width) / static_cast<float>(disparity.cols);
  cv::Mat out(size, CV_32FC1);
  for (int y = 0; y < size.height; ++y) {
    const float* v = valuesOut.ptr<float>(y);
    const float* w = weightsOut.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < size.width; ++x)
      o[x] = w[x] > 0.5f ? gain * v[x] / w[x] : std::numeric_limits<float>::quiet_NaN();
  }
  return out;
}

}  // namespace sylva::depth
