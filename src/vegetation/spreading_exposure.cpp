// Exposure normalisation and the clipped-sample rule of the spreading detector
// (spreading_exposure.hpp).
#include "sylva/vegetation/spreading_exposure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::vegetation {
double bandClipLevel(const cv::Mat& band, const cv::Mat& valid, double sourceMax, const SpreadingParams& p) {
  const double ceiling = p.clipLevel * sourceMax;
  if (p.clipMass >= 1.0 || band.empty()) return ceiling;
  // The maximum code and how many valid pixels hold it, in one pass.
  float top = -std::numeric_limits<float>::infinity();
  std::size_t atTop = 0, n = 0;
  for (int y = 0; y < band.rows; ++y) {
    const float* v = band.ptr<float>(y);
    const unsigned char* ok = valid.empty() ? nullptr : valid.ptr<unsigned char>(y);
    for (int x = 0; x < band.cols; ++x) {
      if ((ok && !ok[x]) || !std::isfinite(v[x])) continue;
      ++n;
      if (v[x] > top) {
        top = v[x];
        atTop = 1;
      } else if (v[x] == top) {
        ++atTop;
      }
    }
  }
  if (n == 0) return ceiling;
  const double level = static_cast<double>(top);
  const bool saturated = static_cast<double>(atTop) >= p.clipMass * static_cast<double>(n) &&
                         level >= p.clipSearchFloor * sourceMax;
  return saturated ? std::min(level, ceiling) : ceiling;
}

double exposureStatistic(const MultispectralImage& image) {
  const std::vector<Band> bands = image.bands();
  if (bands.empty() || image.empty()) return 0.0;
  std::vector<const cv::Mat*> planes;
  for (Band b : bands) planes.push_back(&image.band(b));
  // Every second pixel of every second row: the median of 1/4 of a frame is the frame's median to
  // well under 1 % and costs a quarter of the time. An exact median (no binning), so scaling the
  // frame by a scales s by a up to float rounding.
  const double scale = 1.0 / (image.sourceMax() * static_cast<double>(planes.size()));
  std::vector<float> means;
  means.reserve(static_cast<std::size_t>((image.rows() + 1) / 2) * static_cast<std::size_t>((image.cols() + 1) / 2));
  const cv::Mat& valid = image.validMask();
  for (int y = 0; y < image.rows(); y += 2) {
    const unsigned char* v = valid.empty() ? nullptr : valid.ptr<unsigned char>(y);
    for (int x = 0; x < image.cols(); x += 2) {
      if (v && !v[x]) continue;
      float sum = 0.0f;
      for (const cv::Mat* m : planes) sum += m->ptr<float>(y)[x];
      if (std::isfinite(sum)) means.push_back(sum);
    }
  }
  if (means.empty()) return 0.0;
  const auto mid = means.begin() + static_cast<std::ptrdiff_t>(means.size() / 2);
  std::nth_element(means.begin(), mid, means.end());
  return static_cast<double>(*mid) * scale;
}

ExposureNormalised normaliseExposure(const MultispectralImage& image, const SpreadingParams& p, bool rgbOnly) {
  ExposureNormalised out;
  out.statistic = exposureStatistic(image);
  if (p.exposureNormalise && out.statistic > 0.0) out.gain = p.exposureReference / out.statistic;
  if (out.gain == 1.0) {
    out.image = image;
  } else {
    out.image = MultispectralImage(image.size(), image.sourceMax());
    for (Band b : image.bands()) {
      cv::Mat scaled;
      image.band(b).convertTo(scaled, CV_32F, out.gain);
      out.image.setBand(b, scaled);
    }
    if (!image.validMask().empty()) out.image.setValidMask(image.validMask().clone());
  }

  // Undecided pixels: a clipped band the seed index falls with (its true value is higher, so the
  // measured index is too high). Bands the index grows with (NIR, green) give a lower bound.
  const cv::Mat& valid = image.validMask();
  auto clippedMask = [&](Band b) {
    cv::Mat clipped;
    cv::compare(image.band(b), bandClipLevel(image.band(b), valid, image.sourceMax(), p), clipped, cv::CMP_GE);
    return clipped;
  };
  std::vector<Band> decisive;
  if (rgbOnly)
    decisive = {Band::Red, Band::Blue};
  else
    decisive = {Band::Red};
  cv::Mat undecided;
  for (Band b : decisive) {
    if (!image.has(b)) continue;
    const cv::Mat clipped = clippedMask(b);
    if (undecided.empty())
      undecided = clipped;
    else
      cv::bitwise_or(undecided, clipped, undecided);
  }
  if (!undecided.empty() && cv::countNonZero(undecided) > 0) out.undecided = undecided;
  if (!rgbOnly && image.has(Band::Nir)) {
    cv::Mat lower = clippedMask(Band::Nir);
    if (!out.undecided.empty()) lower.setTo(0, out.undecided);
    if (cv::countNonZero(lower) > 0) out.lowerBound = lower;
  }
  return out;
}

}  // namespace sylva::vegetation
