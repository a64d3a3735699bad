// PMD (photonic mixer device) time-of-flight four-phase decoding, dissertation §2.4 eq. 2.7-2.10
// (after Möller et al. 2005).
//
// Contract
// - Sample convention: the four correlation samples A1..A4, taken 90° apart, are
//     A_k = b + a * sin(phi + (k - 1) * pi / 2),   k = 1..4,
//   so A1 - A3 = 2 a sin(phi) and A2 - A4 = 2 a cos(phi), which makes eq. 2.7
//   (phi = arctan((A1 - A3) / (A2 - A4))) exact; we use atan2 to resolve the quadrant and map phi
//   into [0, 2 pi).
// - Outputs per pixel: phase phi (rad, [0, 2 pi)), amplitude a = sqrt((A1-A3)^2 + (A2-A4)^2) / 2
//   (eq. 2.9; the modulated part of the received light: the "modulation image"), offset / intensity
//   b = (A1 + A2 + A3 + A4) / 4 (eq. 2.10; active + ambient light), and the distance
//   d = c * phi / (4 pi f_mod) (eq. 2.8): the radial distance from the optical centre (not the
//   z-depth), wrapped into [0, c / (2 f_mod)) — 7.49 m at 20 MHz. Units of a and b are those of A.
// - A pixel with A1 = A3 and A2 = A4 (no modulated signal) decodes to phase 0, amplitude 0.
// - decodePmd(mats): A1..A4 same size, CV_32F single channel; outputs CV_32F. O(pixels).
// Errors: sylva::Error("pmd.<field>", ...) for a non-positive or non-finite modulation frequency,
// or mismatched / non-float sample images.
#pragma once

#include <opencv2/core.hpp>

namespace sylva::calibration {

inline constexpr double kSpeedOfLightMps = 299792458.0;

// Unambiguous range c / (2 f_mod) in metres (7.4948 m at 20 MHz).
double pmdAmbiguityRangeM(double modulationHz);

struct PmdSample {
  double phase = 0.0;      // rad, [0, 2 pi)
  double amplitude = 0.0;  // eq. 2.9
  double offset = 0.0;     // eq. 2.10
  double distanceM = 0.0;  // eq. 2.8, in [0, c / (2 f_mod))
};

// One pixel. Does not validate modulationHz (hot loop); the image overload does.
PmdSample decodePmd(double a1, double a2, double a3, double a4, double modulationHz) noexcept;

struct PmdDecoded {
  cv::Mat phase, amplitude, offset, distance;  // CV_32F
};
PmdDecoded decodePmd(const cv::Mat& a1, const cv::Mat& a2, const cv::Mat& a3, const cv::Mat& a4,
                     double modulationHz);

// Inverse of the decoding (for tests and the simulator): the four noise-free samples of a target
// at radial distance d with amplitude a and offset b (phase = 4 pi f d / c).
void encodePmd(double distanceM, double amplitude, double offset, double modulationHz, double out[4]) noexcept;

}  // namespace sylva::calibration
