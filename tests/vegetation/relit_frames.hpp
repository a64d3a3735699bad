// Test-only darkening of real frames, band by band, in source units of an 8-bit sensor: a global
// gain with Gaussian read noise, rounding and clipping to [0, 255] — the simplest form of the
// issue's "gain 0.25 + read noise + 8-bit quantisation", independent of `sylva relight`'s camera
// model (synth/relight.hpp, which the re-lit robustness test uses). Deterministic for a seed.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sylva/core/multispectral_image.hpp"

namespace sylva::test {

// Each band: v' = clamp(round(gain · v · 255 / sourceMax + N(0, noiseDn)), 0, 255).
inline MultispectralImage underExposed(const MultispectralImage& src, double gain, double noiseDn, std::uint64_t seed) {
  cv::RNG rng(seed);
  MultispectralImage out(src.size(), 255.0);
  for (Band b : src.bands()) {
    cv::Mat v;
    src.band(b).convertTo(v, CV_32F, gain * 255.0 / src.sourceMax());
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

}  // namespace sylva::test
