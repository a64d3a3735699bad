// HWoGF: histogram of weighted Gabor filter responses per region (per-scale energy shares).
// Contract: include/sylva/features/texture.hpp.
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"

namespace sylva::features {

// ---- HWoGF -------------------------------------------------------------------------------------
std::vector<float> hwogfFromScaleEnergy(const cv::Mat& scaleEnergy, const Segmentation& regions) {
  if (scaleEnergy.empty() || scaleEnergy.depth() != CV_32F)
    throw Error("hwogf.scaleEnergy", "expected a non-empty CV_32F multi-channel image");
  checkRegions(regions, scaleEnergy.size());
  const int S = scaleEnergy.channels(), w = scaleEnergy.cols, h = scaleEnergy.rows;
  const std::size_t count = static_cast<std::size_t>(regions.count);
  std::vector<double> acc(count * 2 * static_cast<std::size_t>(S), 0.0);
  std::vector<std::int64_t> n(count, 0);
  for (int y = 0; y < h; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const float* r0 = scaleEnergy.ptr<float>(y);
    const float* r1 = scaleEnergy.ptr<float>(std::min(y + 1, h - 1));
    for (int x = 0; x < w; ++x) {
      const int id = l[x];
      if (id < 0) continue;
      if (id >= regions.count) throw Error("regions", "label not below the region count");
      const int x1 = std::min(x + 1, w - 1);
      double* a = acc.data() + static_cast<std::size_t>(id) * 2 * static_cast<std::size_t>(S);
      for (int k = 0; k < S; ++k) {
        const double p = r0[x * S + k], q = r0[x1 * S + k], r = r1[x * S + k], s = r1[x1 * S + k];
        const double ll = (p + q + r + s) / 2, lh = (p + q - r - s) / 2, hl = (p - q + r - s) / 2,
                     hh = (p - q - r + s) / 2;
        a[2 * k] += ll;
        a[2 * k + 1] += std::sqrt(lh * lh + hl * hl + hh * hh);
      }
      ++n[static_cast<std::size_t>(id)];
    }
  }
  std::vector<float> out(acc.size(), 0.f);
  for (std::size_t r = 0; r < count; ++r) {
    if (n[r] == 0) continue;
    double z = 0.0;
    for (int k = 0; k < S; ++k) z += acc[r * 2 * S + 2 * k];
    if (!(z > 0.0)) continue;
    for (int i = 0; i < 2 * S; ++i)
      out[r * 2 * S + static_cast<std::size_t>(i)] =
          static_cast<float>(acc[r * 2 * S + static_cast<std::size_t>(i)] / z);
  }
  return out;
}

std::vector<float> hwogf(const cv::Mat& gray, const Segmentation& regions,
                         const HwogfParams& params) {
  params.validate();
  checkRegions(regions, gray.size());
  const GaborBank bank(params.bank);
  return hwogfFromScaleEnergy(bank.energy(gray, true).scaleEnergy, regions);
}

}  // namespace sylva::features
