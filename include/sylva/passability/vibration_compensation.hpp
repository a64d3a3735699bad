// Vibration compensation of a halted robot's image sequence (§7.4, eq. 7.4-7.5).
//
// Contract
// - Frames: single-channel grey images of one size (any depth; converted to float in [0, 1] by
//   their type's full scale). Every frame is registered to one reference frame (the first), so
//   errors do not accumulate along the sequence; the reported motion of frame k is its
//   RigidImageMotion relative to the reference (image_motion.hpp: I_k(p') = I_ref(p)).
// - exclude: optional CV_8U mask of the reference frame, non-zero = pixel not used (the vegetation
//   mask: moving plants must not drive the estimate, §7.4).
// - LsMotionEstimator (eq. 7.5): I_k(p) - I_ref(p) = Ix dx + Iy dy + (Ix y - Iy x) theta solved by
//   least squares over the used pixels, as Gauss-Newton iterations on a Gaussian pyramid (coarse
//   to fine, so shifts of several pixels stay inside the linear range at the coarse levels), with
//   Tukey biweights on the residual (scale = 1.4826 MAD) so moving things that the mask missed do
//   not drive it. Diagnostics: inlier share (biweight > 0.5 among the used pixels) and whether the
//   last update was below convergencePx.
// - FeatureMotionEstimator (the robust alternative): Shi-Tomasi corners of the reference outside
//   the mask (sub-pixel refined), pyramidal Lucas-Kanade tracks kept when the backward track returns
//   within half the RANSAC threshold, RANSAC similarity fit (cv::estimateAffinePartial2D),
//   then the least-squares rigid motion of the RANSAC inliers. Diagnostics: inlier share of the
//   tracked corners.
// - Trust test (the text's "IMU as a reference to judge whether the vision-based estimation is
//   trustable"): a vision estimate is trusted when (1) its inlier share >= minInlierShare, (2) it
//   converged (least squares), (3) |d| <= maxShiftPx and |theta| <= maxRotationDeg (the small-
//   motion assumption of eq. 7.4), and (4) when an IMU motion is given for the frame, the two
//   differ by at most imuTolerancePx (mean endpoint difference over the frame). An untrusted frame
//   uses the IMU motion when there is one; without it the vision estimate is kept and flagged.
// - Deterministic; the per-pixel sums run over rows in parallel and are reduced in row order, so
//   the result does not depend on the thread count.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

#include "sylva/core/param_table.hpp"
#include "sylva/passability/image_motion.hpp"

namespace sylva::passability {

struct LsMotionParams {
  int levels = 4;              // pyramid levels (the coarsest is halved levels - 1 times); fewer when the frame is small
  int iterations = 8;          // Gauss-Newton iterations per level
  int finestIterations = 6;    // iterations at full resolution (the expensive level)
  double smoothingSigma = 1.0; // Gaussian pre-smoothing of each level before the gradients (pixels)
  double tukeyC = 4.685;       // biweight constant (in units of the robust residual scale)
  double convergencePx = 0.05; // converged when the last update moves no pixel more than this (full-resolution px)
  static const ParamTable<LsMotionParams>& table();
};

struct FeatureMotionParams {
  int maxCorners = 300;
  double qualityLevel = 0.01;  // Shi-Tomasi quality relative to the best corner
  double minDistancePx = 7.0;
  int windowPx = 21;           // Lucas-Kanade window
  int pyramidLevels = 3;
  double ransacThresholdPx = 0.5;
  static const ParamTable<FeatureMotionParams>& table();
};

enum class CompensationMethod { LeastSquares, Features, None };
enum class MotionSource { Vision, Imu, None };

struct CompensationParams {
  CompensationMethod method = CompensationMethod::LeastSquares;
  LsMotionParams leastSquares;
  FeatureMotionParams features;
  double minInlierShare = 0.5;
  double maxShiftPx = 8.0;       // beyond this the small-motion model of eq. 7.4 is not trusted
  double maxRotationDeg = 2.0;
  double imuTolerancePx = 0.75;  // vision vs IMU disagreement above this: use the IMU
  void validate() const;         // throws sylva::Error("compensation.<field>", ...)
  static const ParamTable<CompensationParams>& table();
};

struct MotionEstimate {
  RigidImageMotion motion;
  double inlierShare = 0;  // share of used pixels / tracks that agree with the fit
  bool converged = false;
  int usedSamples = 0;     // pixels (least squares) or tracks (features) in the final fit
};

// Registers frames to one reference by eq. 7.5 (see the contract). Keeps the reference pyramid.
class LsMotionEstimator {
 public:
  LsMotionEstimator(const cv::Mat& reference, const cv::Mat& exclude, LsMotionParams params);
  MotionEstimate estimate(const cv::Mat& moved, const RigidImageMotion& initial = {}) const;

 private:
  struct Level {
    cv::Mat image, gx, gy, use;  // float image, its gradients, CV_8U used pixels
    double scale = 1;            // level pixels per full-resolution pixel
  };
  std::vector<Level> levels_;
  LsMotionParams params_;
  cv::Size size_;
};

// Feature tracks + RANSAC (see the contract). Keeps the reference corners and pyramid.
class FeatureMotionEstimator {
 public:
  FeatureMotionEstimator(const cv::Mat& reference, const cv::Mat& exclude, FeatureMotionParams params);
  MotionEstimate estimate(const cv::Mat& moved) const;

 private:
  cv::Mat reference_;
  std::vector<cv::Point2f> corners_;
  FeatureMotionParams params_;
};

struct FrameCompensation {
  RigidImageMotion motion;        // the motion used (vision or IMU)
  MotionSource source = MotionSource::None;
  bool trusted = true;            // the vision estimate passed the trust test (true for method None)
  MotionEstimate vision;          // the vision estimate and its diagnostics (zero for method None)
  std::string reason;             // why the vision estimate was not trusted ("" when trusted)
};

// Estimates every frame's motion against frames[0] (frame 0 itself gets the zero motion).
// imu: empty, or one motion per frame relative to frame 0 (throws sylva::Error("imu", ...) when
// the count differs). Throws sylva::Error("frames", ...) for fewer than 1 frame or mixed sizes.
std::vector<FrameCompensation> compensateSequence(const std::vector<cv::Mat>& greyFrames, const cv::Mat& exclude,
                                                  const CompensationParams& params,
                                                  const std::vector<RigidImageMotion>& imu = {});

// Each frame resampled into frame 0's grid by its compensation (alignToReference); `valid`
// receives one CV_8U mask per frame (255 where the frame has data). Sizes must match.
std::vector<cv::Mat> registerFrames(const std::vector<cv::Mat>& frames, const std::vector<FrameCompensation>& motion,
                                    std::vector<cv::Mat>* valid = nullptr);

// Single-channel float32 [0, 1] copy of a grey or BGR frame (any depth, by its type's full scale).
cv::Mat toGreyFloat(const cv::Mat& frame);

}  // namespace sylva::passability
