// Test-only re-lighting of real frames, band by band, in source units of an 8-bit sensor (the
// lighting groups of Table 6.1): a global gain with Gaussian read noise, rounding and clipping to
// [0, 255]; a soft cast shadow in which red falls more than NIR; bright sun patches with glints.
// Deterministic for a given seed. Not the `sylva relight` tool: these are the simple transforms
// the invariance and robustness tests need, with their strengths chosen here, not tuned on.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sylva/core/multispectral_image.hpp"

namespace sylva::test {

// A smooth random field in [0, 1]: a few Gaussian blobs of radius ~ size/8.
inline cv::Mat softBlobs(cv::Size size, int blobs, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat m = cv::Mat::zeros(size, CV_32F);
  const int r = std::max(8, std::min(size.width, size.height) / 8);
  for (int b = 0; b < blobs; ++b) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    cv::circle(m, c, rng.uniform(r, 2 * r), cv::Scalar(1.0), cv::FILLED);
  }
  cv::GaussianBlur(m, m, cv::Size(0, 0), r / 2.0);
  double mx = 0;
  cv::minMaxLoc(m, nullptr, &mx);
  if (mx > 0) m /= mx;
  return m;
}

// Each band: v' = clamp(round(v · factor(x, y) + add(x, y) + N(0, noise)), 0, 255). factor and add
// are per-band planes (CV_32F) or empty (1 and 0).
struct BandEffect {
  cv::Mat factor;
  cv::Mat add;
};

inline MultispectralImage applyEffect(const MultispectralImage& src, double gain, double noiseDn,
                                      const BandEffect& red, const BandEffect& nir, const BandEffect& other,
                                      std::uint64_t seed) {
  cv::RNG rng(seed);
  const double toDn = 255.0 / src.sourceMax();
  MultispectralImage out(src.size(), 255.0);
  for (Band b : src.bands()) {
    const BandEffect& e = b == Band::Red ? red : b == Band::Nir ? nir : other;
    cv::Mat v;
    src.band(b).convertTo(v, CV_32F, gain * toDn);
    if (!e.factor.empty()) v = v.mul(e.factor);
    if (!e.add.empty()) v += e.add;
    cv::Mat noise(v.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noiseDn);
    v += noise;
    for (int y = 0; y < v.rows; ++y) {
      float* p = v.ptr<float>(y);
      for (int x = 0; x < v.cols; ++x) p[x] = std::clamp(std::round(p[x]), 0.0f, 255.0f);
    }
    out.setBand(b, v);
  }
  if (!src.validMask().empty()) out.setValidMask(src.validMask().clone());
  return out;
}

// Under-exposure: gain < 1, read noise, 8-bit quantisation.
inline MultispectralImage underExposed(const MultispectralImage& src, double gain, double noiseDn, std::uint64_t seed) {
  return applyEffect(src, gain, noiseDn, {}, {}, {}, seed);
}
// Over-exposure: gain > 1 with clipping at 255.
inline MultispectralImage overExposed(const MultispectralImage& src, double gain, double noiseDn, std::uint64_t seed) {
  return applyEffect(src, gain, noiseDn, {}, {}, {}, seed);
}
// Soft cast shadows: red (and the other visible bands) keep 1 − depth·m, NIR keeps
// 1 − nirShare·depth·m (skylight in shadow is blue; vegetation keeps more NIR), m = soft blobs.
inline MultispectralImage shadowed(const MultispectralImage& src, double depth, double nirShare, std::uint64_t seed) {
  const cv::Mat m = softBlobs(src.size(), 3, seed);
  BandEffect vis, nir;
  vis.factor = 1.0 - depth * m;
  nir.factor = 1.0 - nirShare * depth * m;
  return applyEffect(src, 1.0, 1.0, vis, nir, vis, seed + 1);
}
// Shining: sun patches (× (1 + boost·m)) and small glints (+ glint DN in every band).
inline MultispectralImage shining(const MultispectralImage& src, double boost, int glints, double glintDn,
                                  std::uint64_t seed) {
  const cv::Mat m = softBlobs(src.size(), 3, seed);
  cv::Mat g = cv::Mat::zeros(src.size(), CV_32F);
  cv::RNG rng(seed + 7);
  for (int k = 0; k < glints; ++k)
    cv::circle(g, cv::Point(rng.uniform(0, src.cols()), rng.uniform(0, src.rows())), rng.uniform(1, 4),
               cv::Scalar(glintDn), cv::FILLED);
  BandEffect e;
  e.factor = 1.0 + boost * m;
  e.add = g;
  return applyEffect(src, 1.0, 1.0, e, e, e, seed + 1);
}

}  // namespace sylva::test
