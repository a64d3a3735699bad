// Regions of one frame for the terrain classifier and their model-independent statistics
// (contract: include/sylva/terrain/terrain_classifier.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "sylva/core/error.hpp"
#include "sylva/features/geometric_similarity.hpp"
#include "sylva/features/texture.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"
#include "sylva/vegetation/camera_lidar_regions.hpp"
#include "terrain_detail.hpp"

namespace sylva::terrain::detail {
namespace {

constexpr float kTerrainNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat unitColourImage(const MultispectralImage& image) {
  std::vector<cv::Mat> planes;
  for (Band b : {Band::Red, Band::Green, Band::Blue}) {
    cv::Mat c;
    image.band(b).convertTo(c, CV_32F, 1.0 / image.sourceMax());
    planes.push_back(c);
  }
  cv::Mat out;
  cv::merge(planes, out);
  return out;
}

// Region sizes and boxes of a label image (count regions).
void fillRegionGeometry(Segmentation& seg) {
  const auto n = static_cast<std::size_t>(seg.count);
  seg.size.assign(n, 0);
  seg.bbox.assign(n, cv::Rect());
  seg.mean.assign(n, cv::Vec4f(0, 0, 0, 0));
  // Bounds as x0, y0, x1, y1 per region, grown from an empty box.
  std::vector<cv::Vec4i> bounds(n, cv::Vec4i(seg.labels.cols, seg.labels.rows, -1, -1));
  for (int y = 0; y < seg.labels.rows; ++y) {
    const int* l = seg.labels.ptr<int>(y);
    for (int x = 0; x < seg.labels.cols; ++x) {
      if (l[x] < 0) continue;
      const auto k = static_cast<std::size_t>(l[x]);
      ++seg.size[k];
      cv::Vec4i& b = bounds[k];
      b[0] = std::min(b[0], x);
      b[1] = std::min(b[1], y);
      b[2] = std::max(b[2], x);
      b[3] = std::max(b[3], y);
    }
  }
  for (std::size_t k = 0; k < n; ++k)
    if (seg.size[k] > 0) seg.bbox[k] = cv::Rect(bounds[k][0], bounds[k][1], bounds[k][2] - bounds[k][0] + 1, bounds[k][3] - bounds[k][1] + 1);
}

// Median gap between consecutive hits along rows (dx) and columns (dy) of the sparse DIoI.
cv::Size medianHitGaps(const cv::Mat& sparse) {
  std::vector<int> gx, gy;
  for (int y = 0; y < sparse.rows; ++y) {
    const float* d = sparse.ptr<float>(y);
    int last = -1;
    for (int x = 0; x < sparse.cols; ++x)
      if (std::isfinite(d[x])) {
        if (last >= 0) gx.push_back(x - last);
        last = x;
      }
  }
  for (int x = 0; x < sparse.cols; ++x) {
    int last = -1;
    for (int y = 0; y < sparse.rows; ++y)
      if (std::isfinite(sparse.at<float>(y, x))) {
        if (last >= 0) gy.push_back(y - last);
        last = y;
      }
  }
  auto median = [](std::vector<int>& v) {
    if (v.empty()) return 1;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return std::max(1, v[v.size() / 2]);
  };
  return {median(gx), median(gy)};
}

// Ground height under each visible point: the lowest z of the whole scan within one cell of
// groundCellM around it (cells of groundCellM on x, y).
std::vector<float> heightsAboveGround(const PointCloud& cloud, const PointCloud& visible, double cellM) {
  auto key = [cellM](float x, float y) {
    const auto cx = static_cast<std::int64_t>(std::floor(x / cellM));
    const auto cy = static_cast<std::int64_t>(std::floor(y / cellM));
    return (cx << 32) ^ (cy & 0xffffffff);
  };
  std::unordered_map<std::int64_t, float> lowest;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!std::isfinite(cloud.x[i]) || !std::isfinite(cloud.y[i]) || !std::isfinite(cloud.z[i])) continue;
    if (cloud.x[i] == 0 && cloud.y[i] == 0 && cloud.z[i] == 0) continue;  // missing return
    auto [it, added] = lowest.emplace(key(cloud.x[i], cloud.y[i]), cloud.z[i]);
    if (!added) it->second = std::min(it->second, cloud.z[i]);
  }
  std::vector<float> h(visible.size(), kTerrainNaN);
  for (std::size_t j = 0; j < visible.size(); ++j) {
    float g = std::numeric_limits<float>::infinity();
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const auto it = lowest.find(key(static_cast<float>(visible.x[j] + dx * cellM),
                                        static_cast<float>(visible.y[j] + dy * cellM)));
        if (it != lowest.end()) g = std::min(g, it->second);
      }
    if (std::isfinite(g)) h[j] = visible.z[j] - g;
  }
  return h;
}

// The 3D statistics of the lidar regions.
void lidarStatistics(const Frame& frame, const vegetation::CameraLidarRegions& base, const TerrainParams& p,
                     TerrainRegions& r) {
  const auto n = static_cast<std::size_t>(r.seg.count);
  const std::size_t nv = base.visible.size();
  // lps: share of the points of each structure class (largest saliency).
  std::vector<double> sc(n, 0), li(n, 0), su(n, 0), cnt(n, 0), pts(n, 0);
  const features::EigenFeatureSet eig = vegetation::visibleEigenFeatures(base, p.neighbourRadiusM);
  for (std::size_t j = 0; j < nv; ++j) {
    const auto k = static_cast<std::size_t>(base.visibleRegion[j]);
    pts[k] += 1;
    if (eig.size() != nv) continue;
    const float s = eig.scattering[j], l = eig.linearity[j], f = eig.planarity[j];
    if (!std::isfinite(s) || !std::isfinite(l) || !std::isfinite(f)) continue;
    cnt[k] += 1;
    if (s >= l && s >= f) sc[k] += 1;
    else if (l >= f) li[k] += 1;
    else su[k] += 1;
  }
  // gsf: the visible points resampled on the camera grid (one point per cell of the median hit
  // gaps, the nearest), weights per kept point.
  const cv::Mat sparse = base.projection.depthImage();
  const cv::Size gap = medianHitGaps(sparse);
  const int gridCols = (sparse.cols + gap.width - 1) / gap.width, gridRows = (sparse.rows + gap.height - 1) / gap.height;
  cv::Mat grid(gridRows, gridCols, CV_32FC3, cv::Scalar::all(kTerrainNaN));
  cv::Mat owner(gridRows, gridCols, CV_32SC1, cv::Scalar(-1));
  cv::Mat ownerDepth(gridRows, gridCols, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  for (std::size_t j = 0; j < nv; ++j) {
    const auto i = static_cast<std::size_t>(base.visibleIndex[j]);
    const int px = base.projection.pixel[i];
    const int gy = (px / sparse.cols) / gap.height, gx = (px % sparse.cols) / gap.width;
    const float d = base.projection.depth[i];
    if (d < ownerDepth.at<float>(gy, gx)) {
      ownerDepth.at<float>(gy, gx) = d;
      owner.at<int>(gy, gx) = static_cast<int>(j);
      grid.at<cv::Vec3f>(gy, gx) = cv::Vec3f(base.visible.x[j], base.visible.y[j], base.visible.z[j]);
    }
  }
  features::GeometricSimilarityParams gp;
  gp.reach = p.gsfReach;
  const cv::Mat weights = features::geometricSimilarityWeights(grid, gp);
  std::vector<float> w;
  std::vector<std::int32_t> wr;
  for (int y = 0; y < gridRows; ++y)
    for (int x = 0; x < gridCols; ++x) {
      const int j = owner.at<int>(y, x);
      if (j < 0) continue;
      w.push_back(weights.at<float>(y, x));
      wr.push_back(base.visibleRegion[static_cast<std::size_t>(j)]);
    }
  const features::GeometricSimilarityStats gs = features::regionGeometricSimilarity(w, wr, r.seg.count);
  // height above ground and elevation.
  const std::vector<float> h = heightsAboveGround(frame.scan()->cloud, base.visible, p.groundCellM);
  std::vector<double> hs(n, 0), hc(n, 0), zs(n, 0);
  for (std::size_t j = 0; j < nv; ++j) {
    const auto k = static_cast<std::size_t>(base.visibleRegion[j]);
    zs[k] += base.visible.z[j];
    if (std::isfinite(h[j])) {
      hs[k] += h[j];
      hc[k] += 1;
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    r.lidarDensity[k] = r.seg.size[k] > 0 ? static_cast<float>(pts[k] / r.seg.size[k]) : 0.0f;
    if (static_cast<int>(k) >= r.lidarRegions) continue;
    if (cnt[k] > 0) {
      r.scatterShare[k] = static_cast<float>(sc[k] / cnt[k]);
      r.linearShare[k] = static_cast<float>(li[k] / cnt[k]);
      r.surfaceShare[k] = static_cast<float>(su[k] / cnt[k]);
    }
    r.gsfMean[k] = gs.mean[k];
    r.gsfStd[k] = gs.stddev[k];
    if (hc[k] > 0) r.heightAboveGround[k] = static_cast<float>(hs[k] / hc[k]);
    if (pts[k] > 0) r.elevation[k] = static_cast<float>(zs[k] / pts[k]);
  }
}

}  // namespace

features::DenseSiftParams terrainSiftParams(const TerrainParams& p) {
  features::DenseSiftParams s;
  s.step = p.siftStep;
  return s;
}

TerrainRegions terrainRegions(const Frame& frame, const TerrainParams& p, bool with3d, StageTimings& timings) {
  if (frame.camera() == nullptr) throw Error(frame.id, "terrain classification needs a camera image");
  const MultispectralImage& image = frame.camera()->image;
  const cv::Size size = image.size();
  TerrainRegions r;
  r.has3d = with3d;
  vegetation::CameraLidarRegions base;
  auto t0 = std::chrono::steady_clock::now();
  auto lap = [&](const char* name) {
    const auto t1 = std::chrono::steady_clock::now();
    timings.add(name, std::chrono::duration<double, std::milli>(t1 - t0).count());
    t0 = t1;
  };
  if (p.regions == TerrainRegionMode::Blocks) {
    r.seg = features::blockSegmentation(size, p.blockPx);
  } else {
    cv::Mat imageOnly(size, CV_8UC1, cv::Scalar(255));
    if (with3d) {
      if (frame.scan() == nullptr) throw Error(frame.id, "the terrain model uses 3D features: the frame needs a lidar scan");
      vegetation::CameraLidarRegionParams rp{p.segmentationSigma, p.segmentationK, p.minSizeFraction,
                                             p.segmentationPyramid, p.colourWeight};
      base = vegetation::cameraLidarRegions(frame, rp, timings);
      t0 = std::chrono::steady_clock::now();
      r.seg = base.seg;
      r.seg.labels = base.seg.labels.clone();
      r.lidarRegions = base.seg.count;
      imageOnly = base.seg.labels < 0;
    } else {
      r.seg.labels = cv::Mat(size, CV_32SC1, cv::Scalar(-1));
    }
    if (cv::countNonZero(imageOnly) > 0) {
      segmentation::ImageParams sp;
      sp.sigma = p.segmentationSigma;
      sp.k = p.imageK;
      sp.minSize = std::max(1, static_cast<int>(p.imageMinSizeFraction * static_cast<double>(size.area())));
      const Segmentation img = segmentation::segmentImage(unitColourImage(image), sp, imageOnly);
      cv::Mat shifted = img.labels + r.lidarRegions;
      shifted.copyTo(r.seg.labels, img.labels >= 0);
      r.seg.count = r.lidarRegions + img.count;
      fillRegionGeometry(r.seg);
    }
    lap("image_regions");
  }
  const auto n = static_cast<std::size_t>(r.seg.count);
  r.scatterShare.assign(n, kTerrainNaN);
  r.linearShare = r.surfaceShare = r.gsfMean = r.gsfStd = r.heightAboveGround = r.elevation = r.scatterShare;
  r.lidarDensity.assign(n, 0.0f);
  if (with3d && p.regions == TerrainRegionMode::Regions) {
    lidarStatistics(frame, base, p, r);
    r.regionOfPoint = std::move(base.regionOfPoint);
    lap("structure");
  }
  features::HsvHistogramParams hp;
  hp.kappa = p.kappa;
  r.hsv = features::regionHsvHistograms(image, r.seg, hp);
  lap("colour");
  r.hwogf = features::hwogf(features::textureGray(image), r.seg, features::HwogfParams{});
  r.hwogfDims = r.seg.count > 0 ? static_cast<int>(r.hwogf.size() / n) : 2 * features::GaborBankParams{}.scales;
  lap("texture");
  for (features::ColourSiftKind kind : kTerrainSiftKinds)
    r.sift.push_back(features::regionColourSift(image, r.seg, kind, terrainSiftParams(p)));
  lap("sift");
  return r;
}

}  // namespace sylva::terrain::detail
