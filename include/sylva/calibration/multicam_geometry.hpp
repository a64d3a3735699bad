// MultiCam geometry (dissertation §2.4, ch. 5 §5.1-5.2): which PMD pixels measured a usable
// distance, the colour <-> PMD registration, the look-down pitch of eq. 5.1, and two ways to turn
// the PMD's radial distances into 3D points in the vehicle frame:
//   flat ground (§5.2): a recorded reference of a flat, level ground (radial distances r_i), then
//     h_i = H (r_i - d_i) / r_i                                      (eq. 5.2)
//     s_i = sqrt(r_i^2 - H^2) - sqrt(r_i^2 - H^2) h_i / H            (eq. 5.3)
//     and the point (s_i cos psi_i, s_i sin psi_i, h_i), psi_i = the horizontal azimuth of the
//     pixel's ray (from the PMD intrinsics and the pitch; roll = yaw = 0 as the text assumes);
//   intrinsics: the point d_i * ray_i (unit ray of the PMD pixel centre, OpenCV camera frame),
//     rotated by the pitch and lifted by H.
//
// Contract
// - Vehicle frame: origin on the (flat) ground vertically below the optical centre, x forward
//   (horizontal projection of the optical axis), y left, z up, metres. Camera frame: OpenCV
//   (x right, y down, z forward). The MultiCam is mounted at height H, pitched down by theta
//   (degrees, positive = looking down), zero roll and yaw.
// - PMD pixel (i, j) has its centre ray through PMD coordinates (i + 0.5, j + 0.5) of
//   MultiCamIntrinsics::pmd (fx, fy, cx, cy in PMD pixels); it covers the colour pixels
//   [block i + ox, +block) x [block j + oy, +block) (the 10 x 10 registration of §2.4).
// - Validity (pmdValidity): a PMD pixel is valid unless one of three tests fails:
//     amplitude   a < minAmplitude: too little modulated light for a phase (sky, far or black
//                 surfaces, strong sun): the phase is noise.
//     saturation  any sample A_k >= saturationLevel or <= 0: the clipped sample breaks the
//                 four-phase relation of eq. 2.7, so phase and amplitude are wrong.
//     flying      a mixed pixel at a depth edge: for the left/right or the up/down neighbours the
//                 distance lies strictly between the two and differs by more than
//                 flyingJumpFraction * d + flyingJumpM from the linear extrapolation of each side
//                 (2 d_1 - d_2 from the pixels one and two steps away): the phasor average of a
//                 foreground and a background surface (§2.4) fits neither surface, while a smooth
//                 oblique surface (the far ground rows of the look-down view) fits both.
//   Non-finite distances are invalid. Each test's mask is returned, so callers can count them.
// - Errors: sylva::Error(subject, problem). PMD images of a size other than the reference's or the
//   intrinsics' give Error(<source of the PMD samples>, ...); a reference whose mount (height,
//   pitch) differs from the frame's by more than the tolerance gives Error(<reference source>,
//   "recorded at ..."); bad parameters Error("multicam.<field>", ...).
// Complexity: O(PMD pixels) for everything here.
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "sylva/core/param_table.hpp"

namespace sylva::calibration {

// Intrinsics of the two sensors behind the one lens and their registration.
struct MultiCamIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // PMD pixels (colour / block after the shift)
  cv::Size pmdSize;                       // 64 x 48
  cv::Size colourSize;                    // 640 x 480
  int block = 10;                         // colour pixels per PMD pixel side
  cv::Point offsetPx{0, 0};               // integer translation of the PMD grid, colour pixels
  // PMD pixel covering colour pixel (u, v) (may lie outside the PMD grid).
  cv::Point colourToPmd(int u, int v) const noexcept;
  // Colour pixels covered by PMD pixel (i, j).
  cv::Rect pmdBlock(int i, int j) const noexcept;
  // Unit ray of PMD coordinate (x, y) in the camera frame.
  cv::Vec3d pmdRay(double x, double y) const noexcept;
  void validate(const std::string& subject) const;
};

// Mounting of the MultiCam on the vehicle.
struct MultiCamMount {
  double heightM = 0;   // H of eq. 5.1-5.3
  double pitchDeg = 0;  // theta of eq. 5.1, positive = looking down
};

// Camera pitch of the look-down set-up (Fig. 5.1(b)), eq. 5.1: theta = arcsin(H / OB) + AOB / 2,
// degrees; OB = slant distance at which the upper edge of the vertical field of view AOB meets the
// ground. Throws Error("multicam.<field>") unless 0 < H < OB and 0 < AOB < 180.
double lookDownPitch(double heightM, double farSlantM, double vfovDeg);
// Vertical field of view (degrees) of a pinhole with fy and image height (pixels).
double verticalFov(double fy, int height);

struct PmdValidityParams {
  double minAmplitude = 20.0;         // same units as the amplitude (electrons in the simulator)
  double saturationLevel = 100000.0;  // full-well level of a sample (simulator default)
  double flyingJumpFraction = 0.05;   // relative distance jump of the flying-pixel test
  double flyingJumpM = 0.05;          // plus this absolute jump (m): PMD noise at short range
  static const ParamTable<PmdValidityParams>& table();
  void validate(const std::string& prefix = "multicam.validity") const;
};

struct PmdValidity {
  cv::Mat valid;                          // CV_8UC1 255 = usable distance
  cv::Mat weak, saturated, flying;        // CV_8UC1 255 = failed that test
  int weakCount = 0, saturatedCount = 0, flyingCount = 0, validCount = 0;
};
// samples A1..A4 (CV_32FC1, same size), amplitude and distance (CV_32FC1, same size). `subject`
// names the data in errors (the file of A1).
PmdValidity pmdValidity(const cv::Mat* samples, const cv::Mat& amplitude, const cv::Mat& distance,
                        const PmdValidityParams& params, const std::string& subject);

// A recorded flat-ground reference: radial distances r_i (CV_32FC1 PMD size, metres, NaN = no
// usable reference distance, e.g. rays above the horizon) and the mount it was recorded at.
struct FlatGroundReference {
  cv::Mat range;
  MultiCamMount mount;
  std::string source;  // file it came from (errors name it)
};

struct MultiCamPoints {
  cv::Mat points;  // CV_32FC3 PMD size, vehicle frame (m), NaN where not reconstructed
  cv::Mat height;  // CV_32FC1 h_i (eq. 5.2; intrinsics: z of the point), NaN where invalid
  cv::Mat ground;  // CV_32FC1 s_i (eq. 5.3; intrinsics: horizontal distance), NaN where invalid
};

// Eq. 5.2 / 5.3 for one pixel (no checks): height and ground distance from r, d and H.
double flatGroundHeight(double r, double d, double heightM) noexcept;
double flatGroundDistance(double r, double h, double heightM) noexcept;

// Flat-ground reconstruction of every valid pixel (valid CV_8UC1 255 = use, may be empty = all
// finite). Throws when distance and reference differ in size (Error(distanceSource, ...)), when the
// reference's mount differs from `mount` by more than 0.02 m / 0.5 degree (Error(reference.source,
// ...)), or for an empty reference.
MultiCamPoints reconstructFlatGround(const cv::Mat& distance, const cv::Mat& valid, const FlatGroundReference& reference,
                                     const MultiCamIntrinsics& intrinsics, const MultiCamMount& mount,
                                     const std::string& distanceSource);
// The full alternative: PMD intrinsics + radial distance -> camera frame -> vehicle frame.
MultiCamPoints reconstructFromIntrinsics(const cv::Mat& distance, const cv::Mat& valid,
                                         const MultiCamIntrinsics& intrinsics, const MultiCamMount& mount,
                                         const std::string& distanceSource);
// Camera-frame -> vehicle-frame transform of the mount (x forward, y left, z up above the ground).
cv::Vec3d cameraToVehicle(const cv::Vec3d& pCamera, const MultiCamMount& mount) noexcept;

// The radial distance to a flat, level ground along every PMD pixel's centre ray (NaN for rays at
// or above the horizon): what a perfect reference recording gives. For tests and comparisons.
cv::Mat idealFlatGroundRange(const MultiCamIntrinsics& intrinsics, const MultiCamMount& mount);

}  // namespace sylva::calibration
