// Passable vegetation by blowing air (§7.4-7.5, Fig. 7.4): vibration compensation, accumulated
// background subtraction (MAF), MPDV = MAF ∩ MDV, dense optical flow inside the MPDV, a resistance
// weight per pixel and per superpixel, and the passable / non-passable / not-vegetation map.
//
// Contract
// - BlowSequence: M + N frames of one size, 8-bit BGR (or grey), frames [0, M) recorded before
//   the blower is switched on and [M, M + N) after it; `vegetation` = the MDV of frame 0 (CV_8U,
//   non-zero = vegetation: VI_norm with NIR, an RGB index or the spreading detector's RGB mode
//   otherwise; the caller picks it). Optional per-pixel maps of frame 0: `jet` (CV_32F, the
//   blower's relative jet strength g in [0, 1] at the surface the pixel sees; 1 = at the outlet)
//   and `height` (CV_32F metres above the ground of that surface, NaN = unknown). Optional `imu`:
//   one RigidImageMotion per frame relative to frame 0 (vibration_compensation.hpp).
// - Steps: (1) every frame registered to frame 0 (compensation; the MDV is the excluded mask),
//   (2) MAF from the M registered frames before and the N after (accumulated_background.hpp),
//   (3) MPDV = MAF ∩ MDV, (4) dense flow between consecutive registered frames from frame M - 1 on
//   (N pairs; Farnebäck, or DIS as the fast path), mobility = mean |flow| over the pairs (pixels per
//   frame), on a flowScale-resized copy (rescaled back to full-resolution pixels),
//   (5) normalised mobility n = mobility / max(g, minJet) when jetNormalise and a jet map is
//   given, else n = mobility, (6) pixel resistance r = 1 / (1 + n / mobilityScale) inside the MPDV,
//   1 for vegetation outside it (a plant that did not move resists), NaN outside the MDV,
//   (7) FH superpixels of frame 0 (segmentation::ImageParams), per superpixel the median r of its
//   MPDV pixels when they are at least minMovingShare of its vegetation pixels, else 1, (8) a vegetation pixel is passable when its superpixel's resistance
//   <= passableResistance, or (§7.5) when its height is known and <= lowHeightM (low grass that
//   barely moves); every other vegetation pixel is non-passable; the rest is not vegetation.
//   The scored region ("inside the jet", §7.5) is g >= minJet where a jet map is given.
// - Thread-safe const estimate(); deterministic for any thread count (OpenCV's flow and MOG2 are).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "sylva/core/param_table.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/passability/accumulated_background.hpp"
#include "sylva/passability/vibration_compensation.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::passability {

enum class FlowMethod { Farneback, Dis };

// Labels of PassabilityResult::classes.
enum class PassClass : std::uint8_t { NotVegetation = 0, Passable = 1, NonPassable = 2 };

struct PassabilityParams {
  CompensationParams compensation;
  BackgroundParams background;
  FlowMethod flow = FlowMethod::Farneback;  // §7.4: Farnebäck (2003)
  double flowScale = 1.0;        // flow on frames resized by this (< 1: speed, but small plants blur into their surroundings)
  bool jetNormalise = true;      // divide the mobility by the jet strength g (when a jet map is given)
  double minJet = 0.05;          // g below this: outside the jet (not scored; the divisor's floor)
  double mobilityScale = 0.5;    // n at which the resistance is 0.5 (px per frame)
  double minMovingShare = 0.2;   // superpixels with fewer MPDV pixels (share of their vegetation) resist fully
  double passableResistance = 0.5;  // superpixel resistance at most this: passable
  double lowHeightM = 0.3;       // §7.5: vegetation at most this high is passable (when height is known)
  segmentation::ImageParams superpixels{0.5, 200.0, 50, 4, 0, 0.0};
  void validate() const;         // throws sylva::Error("passability.<field>", ...)
  static const ParamTable<PassabilityParams>& table();
};

struct BlowSequence {
  std::vector<cv::Mat> frames;  // M + N, 8-bit BGR or grey, one size
  int before = 0;               // M
  cv::Mat vegetation;           // MDV of frame 0, CV_8U
  cv::Mat jet;                  // optional CV_32F g of frame 0
  cv::Mat height;               // optional CV_32F metres above ground, NaN = unknown
  std::vector<RigidImageMotion> imu;  // optional, one per frame
};

struct PassabilityResult {
  std::vector<FrameCompensation> motion;  // per frame (frame 0: zero motion)
  AccumulatedForeground background;       // MAF of the registered frames
  cv::Mat mpdv;              // CV_8U 0 / 255: MAF ∩ MDV
  cv::Mat flowMagnitude;     // CV_32F mean |flow| over the N pairs (full-resolution px per frame)
  cv::Mat resistance;        // CV_32F pixel resistance in [0, 1], NaN outside the MDV
  cv::Mat superpixelResistance;  // CV_32F the superpixel's median resistance, NaN outside the MDV
  cv::Mat classes;           // CV_8U PassClass per pixel
  cv::Mat scored;            // CV_8U 255 inside the jet (everything when no jet map is given)
  Segmentation superpixels;
  StageTimings timings;      // compensation, background, flow, resistance
};

class PassabilityEstimator {
 public:
  explicit PassabilityEstimator(PassabilityParams params);
  // Throws sylva::Error("frames", ...) for mixed sizes, M < 2, N < 1 or a wrong-size mask, and
  // sylva::Error("imu", ...) for a wrong IMU count.
  PassabilityResult estimate(const BlowSequence& sequence) const;
  const PassabilityParams& params() const noexcept { return params_; }

 private:
  PassabilityParams params_;
};

// Stage names of PassabilityResult::timings, in order.
inline constexpr const char* kPassabilityStages[] = {"compensation", "background", "flow", "resistance"};

}  // namespace sylva::passability
