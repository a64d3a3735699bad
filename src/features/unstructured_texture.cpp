// Ch. 6 unstructured texture: turbulence distance T_d (eq. 6.14), region energy and the
// confidence T_R (eq. 6.15). Contract: include/sylva/features/texture.hpp.
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"
#include "texture_detail.hpp"

namespace sylva::features {
namespace {

using detail::forStrips;
using detail::kNoTexture;
using detail::regionEnergySums;
using detail::regionMeans;

// Eq. 6.14 with d = (ξ - θ) mod N: substituting j = θ + i, the sum runs over
// (E_j - E_{j+d})² for all j (indices mod N), so no per-element modulo is needed.
inline float turbulenceShift(const float* e, int n, int d) {
  float sum = 0.f;
  for (int j = 0; j < n - d; ++j) {
    const float t = e[j] - e[j + d];
    sum += t * t;
  }
  for (int j = n - d; j < n; ++j) {
    const float t = e[j] - e[j + d - n];
    sum += t * t;
  }
  return std::sqrt(sum / static_cast<float>(n));
}

}  // namespace

const ParamTable<UnstructuredTextureParams>& UnstructuredTextureParams::table() {
  using P = UnstructuredTextureParams;
  static const ParamTable<P> t = ParamTable<P>()
                                     .real("t0", &P::t0, Bounds::atLeast(0), "turbulence threshold T0 of eq. 6.15 (units of E)")
                                     .nested("bank", &P::bank, GaborBankParams::table());
  return t;
}

void UnstructuredTextureParams::validate() const { table().validate(*this, "texture"); }

double turbulenceDistance(const float* e, int n, int theta, int xi) {
  if (n < 1 || theta < 0 || theta >= n || xi < 0 || xi >= n)
    throw Error("turbulenceDistance", "orientation index out of range");
  return turbulenceShift(e, n, (xi - theta + n) % n);
}

UnstructuredTextureEstimator::UnstructuredTextureEstimator(UnstructuredTextureParams params)
    : params_(params), bank_((params.validate(), params.bank)) {}

UnstructuredTexture UnstructuredTextureEstimator::compute(const cv::Mat& gray,
                                                          const Segmentation& regions) const {
  UnstructuredTexture out;
  compute(gray, regions, out);
  return out;
}

void UnstructuredTextureEstimator::compute(const cv::Mat& gray, const Segmentation& regions,
                                           UnstructuredTexture& out) const {
  checkRegions(regions, gray.size());
  bank_.energy(gray, out.gabor);
  regionPart(out, regions);
}

UnstructuredTexture UnstructuredTextureEstimator::fromEnergy(GaborEnergy gabor,
                                                             const Segmentation& regions) const {
  UnstructuredTexture out;
  out.gabor = std::move(gabor);
  regionPart(out, regions);
  return out;
}

void UnstructuredTextureEstimator::regionPart(UnstructuredTexture& out,
                                              const Segmentation& regions) const {
  const int N = params_.bank.orientations;
  const GaborEnergy& gabor = out.gabor;
  if (gabor.energy.channels() != N)
    throw Error("texture.energy", "expected " + std::to_string(N) + " orientations, found " +
                                      std::to_string(gabor.energy.channels()));
  checkRegions(regions, gabor.energy.size());
  std::vector<double> sums;
  std::vector<std::int64_t> counts;
  regionEnergySums(gabor.energy, regions, N, sums, counts);
  regionMeans(sums, counts, N, out.regionMeanEnergy, out.regionOrientation);

  const int w = gabor.energy.cols, h = gabor.energy.rows;
  out.turbulence.create(h, w, CV_32FC1);
  forStrips(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const int* l = regions.labels.ptr<int>(y);
      const float* e = gabor.energy.ptr<float>(y);
      const unsigned char* th = gabor.dominant.ptr<unsigned char>(y);
      float* td = out.turbulence.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        if (l[x] < 0) {
          td[x] = kNoTexture;
          continue;
        }
        const int xi = out.regionOrientation[static_cast<std::size_t>(l[x])];
        const int d = xi - th[x];  // (ξ - θ) mod N without a division
        td[x] = d == 0 ? 0.f
                       : turbulenceShift(e + static_cast<std::ptrdiff_t>(x) * N, N,
                                         d < 0 ? d + N : d);
      }
    }
  });
  std::vector<std::int64_t> turbulent(counts.size(), 0);
  const float t0 = static_cast<float>(params_.t0);
  for (int y = 0; y < h; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const float* td = out.turbulence.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      if (l[x] >= 0 && td[x] >= t0) ++turbulent[static_cast<std::size_t>(l[x])];
  }
  out.confidence.assign(counts.size(), 0.f);
  for (std::size_t r = 0; r < counts.size(); ++r)
    if (counts[r] > 0)
      out.confidence[r] =
          static_cast<float>(static_cast<double>(turbulent[r]) / static_cast<double>(counts[r]));
  out.confidenceMap.create(h, w, CV_32FC1);
  forStrips(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const int* l = regions.labels.ptr<int>(y);
      float* c = out.confidenceMap.ptr<float>(y);
      for (int x = 0; x < w; ++x)
        c[x] = l[x] < 0 ? kNoTexture : out.confidence[static_cast<std::size_t>(l[x])];
    }
  });
}

}  // namespace sylva::features
