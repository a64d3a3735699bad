// The grey image of the texture features, analysis scales and superpixel regions, and the
// per-region energy sums shared by the ch. 6 and ch. 5 estimators. Contract: texture.hpp.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"
#include "texture_detail.hpp"

namespace sylva::features {

cv::Mat textureGray(const MultispectralImage& image) {
  if (image.empty()) throw Error("image", "image is empty");
  cv::Mat sum = cv::Mat::zeros(image.size(), CV_32F);
  int n = 0;
  for (Band b : {Band::Red, Band::Green, Band::Blue}) {
    if (!image.has(b)) continue;
    sum += image.normalised(b);
    ++n;
  }
  if (n == 0) {
    if (!image.has(Band::Nir)) throw Error("image", "no band present for the texture grey image");
    return image.normalised(Band::Nir);
  }
  return sum / static_cast<double>(n);
}

cv::Mat textureGray(const MultispectralImage& image, Band band) {
  if (image.empty()) throw Error("image", "image is empty");
  return image.normalised(band);
}

// ---- regions -----------------------------------------------------------------------------------
int textureLevels(cv::Size size) {
  if (size.width <= 0 || size.height <= 0) throw Error("regions", "image size must be positive");
  return std::max(0, static_cast<int>(std::lround(std::log2(size.width / 640.0))));
}

Segmentation reduceRegions(const Segmentation& regions, int levels) {
  if (levels < 0 || levels > 8)
    throw Error("regions.levels", "must be in 0..8, got " + std::to_string(levels));
  if (regions.labels.type() != CV_32SC1 || regions.labels.empty())
    throw Error("regions", "labels must be a non-empty CV_32SC1 image");
  Segmentation out;
  out.count = regions.count;
  out.mean = regions.mean;
  if (levels == 0) {
    out.labels = regions.labels.clone();
    out.size = regions.size;
    out.bbox = regions.bbox;
    return out;
  }
  cv::Size reduced = regions.labels.size();
  for (int l = 0; l < levels; ++l) reduced = cv::Size((reduced.width + 1) / 2, (reduced.height + 1) / 2);
  out.labels.create(reduced, CV_32SC1);
  const auto count = static_cast<std::size_t>(std::max(regions.count, 0));
  out.size.assign(count, 0);
  std::vector<int> x0(count, reduced.width), y0(count, reduced.height), x1(count, -1), y1(count, -1);
  for (int y = 0; y < reduced.height; ++y) {
    const int* src = regions.labels.ptr<int>(std::min(y << levels, regions.labels.rows - 1));
    int* dst = out.labels.ptr<int>(y);
    for (int x = 0; x < reduced.width; ++x) {
      const int id = src[std::min(x << levels, regions.labels.cols - 1)];
      dst[x] = id;
      if (id < 0) continue;
      if (static_cast<std::size_t>(id) >= count)
        throw Error("regions", "label " + std::to_string(id) + " outside [-1, count)");
      const auto r = static_cast<std::size_t>(id);
      ++out.size[r];
      x0[r] = std::min(x0[r], x);
      x1[r] = std::max(x1[r], x);
      y0[r] = std::min(y0[r], y);
      y1[r] = std::max(y1[r], y);
    }
  }
  out.bbox.assign(count, cv::Rect());
  for (std::size_t r = 0; r < count; ++r)
    if (out.size[r] > 0) out.bbox[r] = cv::Rect(x0[r], y0[r], x1[r] - x0[r] + 1, y1[r] - y0[r] + 1);
  return out;
}

Segmentation blockSegmentation(cv::Size size, int cell) {
  if (size.width <= 0 || size.height <= 0) throw Error("regions", "image size must be positive");
  if (cell < 1) throw Error("regions.cell", "must be >= 1, got " + std::to_string(cell));
  const int bx = (size.width + cell - 1) / cell, by = (size.height + cell - 1) / cell;
  Segmentation seg;
  seg.labels.create(size, CV_32SC1);
  seg.count = bx * by;
  for (int y = 0; y < size.height; ++y) {
    int* l = seg.labels.ptr<int>(y);
    for (int x = 0; x < size.width; ++x) l[x] = (y / cell) * bx + x / cell;
  }
  for (int j = 0; j < by; ++j) {
    for (int i = 0; i < bx; ++i) {
      const cv::Rect r(i * cell, j * cell, std::min(cell, size.width - i * cell),
                       std::min(cell, size.height - j * cell));
      seg.bbox.push_back(r);
      seg.size.push_back(r.area());
      seg.mean.emplace_back(0.f, 0.f, 0.f, 0.f);
    }
  }
  return seg;
}

void checkRegions(const Segmentation& regions, cv::Size size) {
  if (regions.labels.type() != CV_32SC1)
    throw Error("regions", "labels must be CV_32SC1");
  if (regions.labels.size() != size)
    throw Error("regions", "label size " + std::to_string(regions.labels.cols) + "x" +
                               std::to_string(regions.labels.rows) + " differs from image size " +
                               std::to_string(size.width) + "x" + std::to_string(size.height));
  if (regions.count < 0) throw Error("regions", "negative region count");
}

namespace detail {


// Per-region sums of E in double, raster order (deterministic). Also checks label ranges. Runs of
// equal labels along a row are summed in float first (at most one row long), then flushed.
void regionEnergySums(const cv::Mat& energy, const Segmentation& regions, int N,
                      std::vector<double>& sums, std::vector<std::int64_t>& counts) {
  const int count = regions.count;
  sums.assign(static_cast<std::size_t>(count) * N, 0.0);
  counts.assign(static_cast<std::size_t>(count), 0);
  std::vector<float> run(static_cast<std::size_t>(N));
  for (int y = 0; y < energy.rows; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const float* e = energy.ptr<float>(y);
    int x = 0;
    while (x < energy.cols) {
      const int id = l[x];
      if (id < -1) throw Error("regions", "label " + std::to_string(id) + " is below -1");
      if (id >= count)
        throw Error("regions", "label " + std::to_string(id) + " is not below the region count " +
                                   std::to_string(count));
      int end = x + 1;
      while (end < energy.cols && l[end] == id) ++end;
      if (id >= 0) {
        std::fill(run.begin(), run.end(), 0.f);
        for (int i = x; i < end; ++i) {
          const float* v = e + static_cast<std::ptrdiff_t>(i) * N;
          for (int o = 0; o < N; ++o) run[static_cast<std::size_t>(o)] += v[o];
        }
        double* s = sums.data() + static_cast<std::size_t>(id) * N;
        for (int o = 0; o < N; ++o) s[o] += run[static_cast<std::size_t>(o)];
        counts[static_cast<std::size_t>(id)] += end - x;
      }
      x = end;
    }
  }
}

int argmaxD(const double* v, int n) {
  int arg = 0;
  for (int i = 1; i < n; ++i)
    if (v[i] > v[arg]) arg = i;
  return arg;
}

void regionMeans(const std::vector<double>& sums, const std::vector<std::int64_t>& counts, int N,
                 std::vector<float>& means, std::vector<int>& orientation) {
  const std::size_t count = counts.size();
  means.assign(count * static_cast<std::size_t>(N), 0.f);
  orientation.assign(count, 0);
  for (std::size_t r = 0; r < count; ++r) {
    if (counts[r] == 0) continue;
    orientation[r] = argmaxD(sums.data() + r * static_cast<std::size_t>(N), N);
    for (int o = 0; o < N; ++o)
      means[r * static_cast<std::size_t>(N) + static_cast<std::size_t>(o)] =
          static_cast<float>(sums[r * static_cast<std::size_t>(N) + static_cast<std::size_t>(o)] /
                             static_cast<double>(counts[r]));
  }
}

}  // namespace detail
}  // namespace sylva::features
