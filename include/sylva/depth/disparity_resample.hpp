// Moving a disparity map between image grids of different resolution: matching and correcting a
// stereo pair at a reduced size (`sylva depth correct --scale`) and handing the result back on the
// input grid.
//
// Contract
// - disparity: CV_32FC1, pixels of its own grid, NaN (or any non-finite value, or <= 0) = unknown.
// - Output: CV_32FC1 of `size`; values are multiplied by size.width / disparity.cols, because a
//   disparity is a horizontal pixel distance and shrinks / grows with the grid.
// - Resampling is bilinear over the known pixels only (each output pixel is the weighted mean of the
//   known input pixels among its four bilinear neighbours); an output pixel whose known neighbours
//   carry at most half of the bilinear weight is unknown (NaN), so holes neither shrink nor are
//   filled by the resampling, and no value is mixed with an unknown one.
// - Errors: sylva::Error("disparity", ...) for an empty or non-CV_32FC1 map or an empty size.
#pragma once

#include <opencv2/core.hpp>

namespace sylva::depth {

cv::Mat resampleDisparity(const cv::Mat& disparity, cv::Size size);

}  // namespace sylva::depth
