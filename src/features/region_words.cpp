// Bags of visual words per region: the dense grid plus one keypoint for every region the grid
// misses, each descriptor's nearest word counted in its region, L1-normalised. Contract:
// include/sylva/features/visual_words.hpp.
#include <cmath>
#include <limits>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/features/visual_words.hpp"

namespace sylva::features {

namespace {

int regionAtPoint(const cv::Mat& labels, const cv::Point2f& p) {
  const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
  if (x < 0 || y < 0 || x >= labels.cols || y >= labels.rows) return -1;
  return labels.at<int>(y, x);
}

// For every region in `missed` (non-zero entries), its pixel closest to its centroid, first in
// raster order on ties; one pass for the centroids, one for the distances.
std::vector<cv::Point2f> missedRegionKeypoints(const Segmentation& regions, const std::vector<char>& missed) {
  const std::size_t n = missed.size();
  std::vector<double> sumX(n, 0.0), sumY(n, 0.0), pixels(n, 0.0);
  for (int y = 0; y < regions.labels.rows; ++y) {
    const int* row = regions.labels.ptr<int>(y);
    for (int x = 0; x < regions.labels.cols; ++x) {
      const int r = row[x];
      if (r < 0) continue;
      if (static_cast<std::size_t>(r) >= n)
        throw Error("regions", "label " + std::to_string(r) + " >= region count " + std::to_string(n));
      if (!missed[static_cast<std::size_t>(r)]) continue;
      sumX[static_cast<std::size_t>(r)] += x, sumY[static_cast<std::size_t>(r)] += y, pixels[static_cast<std::size_t>(r)] += 1.0;
    }
  }
  std::vector<double> best(n, std::numeric_limits<double>::infinity());
  std::vector<cv::Point2f> at(n);
  for (int y = 0; y < regions.labels.rows; ++y) {
    const int* row = regions.labels.ptr<int>(y);
    for (int x = 0; x < regions.labels.cols; ++x) {
      const int r = row[x];
      if (r < 0 || !missed[static_cast<std::size_t>(r)]) continue;
      const std::size_t i = static_cast<std::size_t>(r);
      const double dx = x - sumX[i] / pixels[i], dy = y - sumY[i] / pixels[i], d = dx * dx + dy * dy;
      if (d < best[i]) best[i] = d, at[i] = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
    }
  }
  std::vector<cv::Point2f> points;
  for (std::size_t r = 0; r < n; ++r)
    if (missed[r] && pixels[r] > 0) points.push_back(at[r]);
  return points;
}

}  // namespace

RegionDescriptors regionColourSift(const MultispectralImage& image, const Segmentation& regions,
                                   ColourSiftKind kind, const DenseSiftParams& params) {
  if (regions.labels.type() != CV_32SC1 || regions.labels.size() != image.size())
    throw Error("regions", "labels must be CV_32SC1 of the image size " + std::to_string(image.cols()) + " x " +
                               std::to_string(image.rows()) + ", found " + std::to_string(regions.labels.cols) + " x " +
                               std::to_string(regions.labels.rows));
  if (regions.count < 0) throw Error("regions", "negative region count");
  std::vector<cv::Point2f> points = denseSiftGrid(image.size(), params);
  std::vector<char> missed(static_cast<std::size_t>(regions.count), 1);
  for (const cv::Point2f& p : points) {
    const int r = regionAtPoint(regions.labels, p);
    if (r >= regions.count) throw Error("regions", "label " + std::to_string(r) + " >= region count " + std::to_string(regions.count));
    if (r >= 0) missed[static_cast<std::size_t>(r)] = 0;
  }
  for (const cv::Point2f& p : missedRegionKeypoints(regions, missed)) points.push_back(p);

  RegionDescriptors out;
  out.regionCount = regions.count;
  out.region.reserve(points.size());
  for (const cv::Point2f& p : points) out.region.push_back(regionAtPoint(regions.labels, p));
  out.sift = colourSift(image, kind, points, params);
  return out;
}

RegionWordHistograms regionWordHistograms(const RegionDescriptors& descriptors, const VisualVocabulary& vocabulary) {
  if (descriptors.sift.kind != vocabulary.kind())
    throw Error("descriptors", "descriptors are " + std::string(colourSiftName(descriptors.sift.kind)) +
                                   ", vocabulary is " + std::string(colourSiftName(vocabulary.kind())));
  if (descriptors.region.size() != static_cast<std::size_t>(descriptors.sift.descriptors.rows))
    throw Error("descriptors", "one region id per descriptor row is needed");
  const int k = vocabulary.words();
  RegionWordHistograms out;
  out.histograms.bins = k;
  out.histograms.count = descriptors.regionCount;
  out.histograms.values.assign(static_cast<std::size_t>(descriptors.regionCount) * static_cast<std::size_t>(k), 0.0f);
  out.keypoints.assign(static_cast<std::size_t>(descriptors.regionCount), 0);
  const std::vector<int> words = vocabulary.assign(descriptors.sift.descriptors);
  for (std::size_t i = 0; i < words.size(); ++i) {
    const int r = descriptors.region[i];
    if (r < 0) continue;
    if (r >= descriptors.regionCount)
      throw Error("descriptors", "region " + std::to_string(r) + " >= region count " + std::to_string(descriptors.regionCount));
    out.histograms.values[static_cast<std::size_t>(r) * static_cast<std::size_t>(k) + static_cast<std::size_t>(words[i])] += 1.0f;
    ++out.keypoints[static_cast<std::size_t>(r)];
  }
  for (int r = 0; r < descriptors.regionCount; ++r) {
    const int n = out.keypoints[static_cast<std::size_t>(r)];
    if (n == 0) continue;
    float* row = out.histograms.values.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(k);
    for (int j = 0; j < k; ++j) row[j] /= static_cast<float>(n);
  }
  return out;
}

RegionWordHistograms regionWordHistograms(const MultispectralImage& image, const Segmentation& regions,
                                          const VisualVocabulary& vocabulary) {
  return regionWordHistograms(regionColourSift(image, regions, vocabulary.kind(), vocabulary.siftParams()), vocabulary);
}

}  // namespace sylva::features
