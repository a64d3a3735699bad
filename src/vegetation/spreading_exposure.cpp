// Exposure normalisation and the clipped-sample rule of the spreading detector
// (spreading_exposure.hpp).
#include "sylva/vegetation/spreading_exposure.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::vegetation {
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
  std::vector<Band> decisive;
  if (rgbOnly)
    decisive = {Band::Red, Band::Blue};
  else
    decisive = {Band::Red};
  const float level = static_cast<float>(p.clipLevel * image.sourceMax());
  cv::Mat undecided;
  for (Band b : decisive) {
    if (!image.has(b)) continue;
    cv::Mat clipped;
    cv::compare(image.band(b), level, clipped, cv::CMP_GE);
    if (undecided.empty())
      undecided = clipped;
    else
      cv::bitwise_or(undecided, clipped, undecided);
  }
  if (!undecided.empty() && cv::countNonZero(undecided) > 0) out.undecided = undecided;
  return out;
}

}  // namespace sylva::vegetation
