#include "sylva/calibration/pmd.hpp"

#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva::calibration {
namespace {

void checkFrequency(double modulationHz) {
  if (!(modulationHz > 0) || !std::isfinite(modulationHz))
    throw Error("pmd.modulationHz", "must be a positive number");
}

}  // namespace

double pmdAmbiguityRangeM(double modulationHz) {
  checkFrequency(modulationHz);
  return kSpeedOfLightMps / (2.0 * modulationHz);
}

PmdSample decodePmd(double a1, double a2, double a3, double a4, double modulationHz) noexcept {
  PmdSample s;
  const double sx = a1 - a3, cx = a2 - a4;
  double phi = std::atan2(sx, cx);  // eq. 2.7 with the quadrant resolved
  if (phi < 0) phi += 2.0 * M_PI;
  if (phi >= 2.0 * M_PI) phi = 0.0;  // -0 + 2 pi rounding
  s.phase = phi;
  s.amplitude = 0.5 * std::sqrt(sx * sx + cx * cx);          // eq. 2.9
  s.offset = 0.25 * (a1 + a2 + a3 + a4);                       // eq. 2.10
  s.distanceM = kSpeedOfLightMps * phi / (4.0 * M_PI * modulationHz);  // eq. 2.8
  return s;
}

PmdDecoded decodePmd(const cv::Mat& a1, const cv::Mat& a2, const cv::Mat& a3, const cv::Mat& a4,
                     double modulationHz) {
  checkFrequency(modulationHz);
  for (const cv::Mat* m : {&a1, &a2, &a3, &a4}) {
    if (m->type() != CV_32F) throw Error("pmd.samples", "A1..A4 must be single-channel float32 images");
    if (m->size() != a1.size()) throw Error("pmd.samples", "A1..A4 must have the same size");
  }
  PmdDecoded d;
  d.phase.create(a1.size(), CV_32F);
  d.amplitude.create(a1.size(), CV_32F);
  d.offset.create(a1.size(), CV_32F);
  d.distance.create(a1.size(), CV_32F);
  for (int y = 0; y < a1.rows; ++y) {
    const float* p1 = a1.ptr<float>(y);
    const float* p2 = a2.ptr<float>(y);
    const float* p3 = a3.ptr<float>(y);
    const float* p4 = a4.ptr<float>(y);
    float* ph = d.phase.ptr<float>(y);
    float* am = d.amplitude.ptr<float>(y);
    float* of = d.offset.ptr<float>(y);
    float* di = d.distance.ptr<float>(y);
    for (int x = 0; x < a1.cols; ++x) {
      const PmdSample s = decodePmd(p1[x], p2[x], p3[x], p4[x], modulationHz);
      ph[x] = static_cast<float>(s.phase);
      am[x] = static_cast<float>(s.amplitude);
      of[x] = static_cast<float>(s.offset);
      di[x] = static_cast<float>(s.distanceM);
    }
  }
  return d;
}

void encodePmd(double distanceM, double amplitude, double offset, double modulationHz, double out[4]) noexcept {
  const double phi = 4.0 * M_PI * modulationHz * distanceM / kSpeedOfLightMps;
  for (int k = 0; k < 4; ++k) out[k] = offset + amplitude * std::sin(phi + k * M_PI / 2.0);
}

}  // namespace sylva::calibration
