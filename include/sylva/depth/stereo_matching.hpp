// Block-matching disparity for a rectified stereo pair (OpenCV StereoBM / StereoSGBM), optionally
// post-filtered by OpenCV's weighted-least-squares filter (ximgproc::DisparityWLSFilter): the raw
// input of the fitting-plane correction and the baselines it is compared against.
//
// Contract
// - left / right: rectified views of one size, left = reference; CV_8U, CV_16U or CV_32F, 1 or 3
//   channels (colour is taken as BGR). Matching runs on 8-bit grey (toMatchingGrey: 16-bit / 257,
//   float clamped to [0, 255] when its maximum exceeds 1, else x 255).
// - Output disparity: CV_32FC1 pixels, left-referenced, NaN where the matcher gives no match
//   (OpenCV's fixed-point value / 16 <= minDisparity - 1, i.e. its "invalid", and the left band
//   of numDisparities columns that BM cannot search).
// - Parameters (defaults, each a common OpenCV setting, not tuned on any one pair):
//   numDisparities 64 (multiple of 16), blockSize 0 = the matcher's default (BM 15, SGBM 5).
//   BM: prefilter cap 31, texture threshold 10, uniqueness 15, speckle window 100 / range 2.
//   SGBM: P1 = 8 * 3 * b^2, P2 = 32 * 3 * b^2, mode SGBM (5 paths, "MODE_SGBM"), uniqueness 10,
//   speckle 100 / 2, disp12MaxDiff 1.
//   WLS: lambda 8000, sigma_color 1.5 (OpenCV's tutorial values), right matcher from
//   ximgproc::createRightMatcher, guided by the left colour image.
// - Errors: sylva::Error("right", ...) when the views differ in size; ("left", ...) for an empty
//   or unsupported image; ("stereo.<field>", ...) from validate().
#pragma once

#include <opencv2/core.hpp>

#include "sylva/core/param_table.hpp"
#include "sylva/core/stage_timings.hpp"

namespace sylva::depth {

enum class MatcherKind { Bm, Sgbm };
const char* matcherName(MatcherKind kind);

struct StereoMatchParams {
  MatcherKind matcher = MatcherKind::Bm;
  int numDisparities = 64;
  int blockSize = 0;         // 0 = BM 15, SGBM 5
  bool wls = false;          // post-filter with DisparityWLSFilter
  double wlsLambda = 8000.0;
  double wlsSigmaColor = 1.5;

  static const ParamTable<StereoMatchParams>& table();
  void validate() const;  // throws sylva::Error("stereo.<field>", ...)
  int effectiveBlockSize() const noexcept { return blockSize > 0 ? blockSize : (matcher == MatcherKind::Bm ? 15 : 5); }
};

cv::Mat toMatchingGrey(const cv::Mat& image);    // CV_8UC1
cv::Mat toGuideColour(const cv::Mat& image);     // CV_8UC3 (grey expanded), for WLS and the corrector

struct StereoMatch {
  cv::Mat disparity;  // CV_32FC1, NaN = no match
  StageTimings timings;  // "matcher" (and "wls")
};

StereoMatch matchStereo(const cv::Mat& left, const cv::Mat& right, const StereoMatchParams& params);

}  // namespace sylva::depth
