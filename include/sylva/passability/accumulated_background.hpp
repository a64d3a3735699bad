// Accumulated background subtraction over a blow (§7.4, Fig. 7.3-7.4): a background model learnt
// from the M frames before the blower is switched on, applied to each of the N frames after it,
// and the per-pixel foreground votes accumulated into the mask of accumulated foreground (MAF).
//
// Contract
// - Inputs: frames already registered to one reference grid (vibration_compensation.hpp), all of
//   one size, 8-bit BGR or grey (CV_8UC3 / CV_8UC1; MOG2's input); `valid` = optional CV_8U mask
//   per frame (255 where the registered frame has data; the border that compensation shifted in
//   is 0). A pixel invalid in any frame is never foreground.
// - Mean & Threshold (Wren et al. 1997 in its simplest form): per pixel the mean and standard
//   deviation of the grey value over the M frames; a frame's pixel is foreground when
//   |I - mean| > meanThreshold * max(std, minStd)  (grey in [0, 1]).
// - Mixture of Gaussians: OpenCV's BackgroundSubtractorMOG2 (Zivkovic 2004) learns the M frames
//   (history = M, varThreshold, shadows off), then classifies the N frames with learning rate 0,
//   so the blown plants never become background.
// - MAF: pixels foreground in at least max(1, ceil(minVoteShare * N)) of the N frames, then a 3 x 3
//   median (isolated pixels of sensor noise are not motion). votes: CV_16U count per pixel.
// - M >= 2 and N >= 1, else sylva::Error("background", ...).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "sylva/core/param_table.hpp"

namespace sylva::passability {

enum class BackgroundMethod { Mog2, MeanThreshold };

struct BackgroundParams {
  BackgroundMethod method = BackgroundMethod::Mog2;  // §7.4: MOG2 gave the authors' satisfying result
  double meanThreshold = 3.0;  // Mean & Threshold: deviations (in standard deviations) that are foreground
  double minStd = 0.02;        // floor of the standard deviation (grey in [0, 1]): sensor noise of a still pixel
  double mog2VarThreshold = 16.0;  // MOG2's squared Mahalanobis distance (OpenCV's default)
  double minVoteShare = 0.1;   // MAF: foreground in at least this share of the frames after the blow
  void validate() const;       // throws sylva::Error("background.<field>", ...)
  static const ParamTable<BackgroundParams>& table();
};

struct AccumulatedForeground {
  cv::Mat maf;    // CV_8U 0 / 255
  cv::Mat votes;  // CV_16U foreground count over the N frames
  cv::Mat valid;  // CV_8U 255 where every frame had data
  std::vector<int> foregroundPerFrame;  // foreground pixels of each of the N frames (before the vote)
};

AccumulatedForeground accumulateForeground(const std::vector<cv::Mat>& before, const std::vector<cv::Mat>& after,
                                           const BackgroundParams& params, const std::vector<cv::Mat>& validBefore = {},
                                           const std::vector<cv::Mat>& validAfter = {});

}  // namespace sylva::passability
