// Ch. 5 unstructured percentage: the share of a region's energy that is not in its dominant
// orientation. Contract: include/sylva/features/texture.hpp.
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"
#include "texture_detail.hpp"

namespace sylva::features {

using detail::kNoTexture;
using detail::regionEnergySums;
using detail::regionMeans;

void UnstructuredPercentageParams::validate() const {
  bank.validate();
  if (!(minMeanEnergy >= 0.0) || !std::isfinite(minMeanEnergy))
    throw Error("texture.minMeanEnergy", "must be a number >= 0");
}

UnstructuredPercentageEstimator::UnstructuredPercentageEstimator(
    UnstructuredPercentageParams params)
    : params_(params), bank_((params.validate(), params.bank)) {}

UnstructuredPercentage UnstructuredPercentageEstimator::compute(const cv::Mat& gray,
                                                                const Segmentation& regions) const {
  checkRegions(regions, gray.size());
  const int N = params_.bank.orientations;
  UnstructuredPercentage out;
  out.gabor = bank_.energy(gray);
  std::vector<double> sums;
  std::vector<std::int64_t> counts;
  regionEnergySums(out.gabor.energy, regions, N, sums, counts);
  std::vector<float> means;
  regionMeans(sums, counts, N, means, out.regionOrientation);
  const std::size_t count = counts.size();
  out.smooth.assign(count, 0);
  for (std::size_t r = 0; r < count; ++r) {
    const float* m = means.data() + r * static_cast<std::size_t>(N);
    out.smooth[r] = counts[r] == 0 || *std::max_element(m, m + N) <
                                          static_cast<float>(params_.minMeanEnergy);
  }
  const int w = gray.cols, h = gray.rows;
  out.unstructured.create(h, w, CV_8UC1);
  std::vector<std::int64_t> counter(count, 0);
  std::vector<double> intensitySum(count, 0.0);
  for (int y = 0; y < h; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const unsigned char* th = out.gabor.dominant.ptr<unsigned char>(y);
    const float* in = out.gabor.intensity.ptr<float>(y);
    unsigned char* u = out.unstructured.ptr<unsigned char>(y);
    for (int x = 0; x < w; ++x) {
      u[x] = 0;
      if (l[x] < 0) continue;
      const auto r = static_cast<std::size_t>(l[x]);
      intensitySum[r] += in[x];
      if (out.smooth[r] || th[x] == out.regionOrientation[r]) continue;
      u[x] = 255;
      ++counter[r];
    }
  }
  out.percentage.assign(count, 0.f);
  out.regionTexture.assign(count, 0.f);
  for (std::size_t r = 0; r < count; ++r) {
    if (counts[r] == 0) continue;
    const double n = static_cast<double>(counts[r]);
    out.percentage[r] = static_cast<float>(static_cast<double>(counter[r]) / n);
    out.regionTexture[r] = static_cast<float>(out.percentage[r] * intensitySum[r] / n);
  }
  out.uTexf.create(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const float* in = out.gabor.intensity.ptr<float>(y);
    float* t = out.uTexf.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      t[x] = l[x] < 0 ? kNoTexture : in[x] * out.percentage[static_cast<std::size_t>(l[x])];
  }
  return out;
}

}  // namespace sylva::features
