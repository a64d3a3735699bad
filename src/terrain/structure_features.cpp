// Structure-classifier features. Contract: include/sylva/terrain/structure_features.hpp.
#include "sylva/terrain/structure_features.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sylva/core/error.hpp"
#include "sylva/features/geometry.hpp"
#include "sylva/features/geometry_region.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"
#include "sylva/segmentation/knn_graph.hpp"
#include "structure_features_detail.hpp"

namespace sylva::terrain {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
using Clock = std::chrono::steady_clock;

std::string radiusTag(float r) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(r));
  return buf;
}

// k-NN graph segmentation of an unorganised cloud (every point usable).
std::vector<std::int32_t> segmentKnnGraph(const PointCloud& c, const features::EigenFeatureSet& f,
                                          const CloudSegmentationParams& p, int& count) {
  const std::size_t n = c.size();
  count = 0;
  if (n == 0) return {};
  // Feature difference: NaN features (too few neighbours) count as maximally different.
  const auto weight = [&](std::uint32_t i, std::uint32_t j, float distance) {
    const auto diff = [&](const std::vector<float>& v) {
      const float d = std::fabs(v[i] - v[j]);
      return std::isfinite(d) ? d : 1.0f;
    };
    const float fd = (diff(f.linearity) + diff(f.planarity) + diff(f.scattering) + diff(f.verticality)) / 4.0f;
    return distance + static_cast<float>(p.featureWeight) * fd;
  };
  const std::vector<segmentation::Edge> kept = segmentation::knnGraphEdges(c, p.knn, weight);
  const segmentation::GraphLabels g =
      segmentation::segmentGraph(static_cast<int>(n), kept, segmentation::GraphParams{p.graphK, p.graphMinSize});
  count = g.count;
  return std::vector<std::int32_t>(g.labels.begin(), g.labels.end());
}

}  // namespace

// Shared with the organised-grid path (structure_features_grid.cpp, structure_features_detail.hpp).
namespace detail {

std::vector<std::int32_t> segmentOrganised(const PointCloud& c, const CloudSegmentationParams& p,
                                           int& count) {
  const int rows = c.grid.rows, cols = c.grid.cols;
  cv::Mat range(rows, cols, CV_32F), valid(rows, cols, CV_8U);
  for (int r = 0; r < rows; ++r) {
    float* rr = range.ptr<float>(r);
    std::uint8_t* vv = valid.ptr<std::uint8_t>(r);
    for (int col = 0; col < cols; ++col) {
      const std::size_t i = static_cast<std::size_t>(r) * cols + col;
      const bool ok = c.isValid(i);
      vv[col] = ok ? 1 : 0;
      rr[col] = ok ? std::sqrt(c.x[i] * c.x[i] + c.y[i] * c.y[i] + c.z[i] * c.z[i]) : kNaN;
    }
  }
  segmentation::RangeImageParams rp;
  rp.k = p.rangeK;
  rp.minSize = p.rangeMinSize;
  rp.connectivity = 8;
  rp.wrapColumns = true;
  const Segmentation seg = segmentation::segmentRangeImage(range, valid, rp);
  count = seg.count;
  return features::segmentIdsOf(seg, c.grid);
}

std::vector<SegmentStats> segmentStatistics(const PointCloud& c, const std::vector<std::int32_t>& seg,
                                            int count, const std::vector<float>& height) {
  struct Acc {
    double n = 0, sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0, h = 0;
    float zmin = std::numeric_limits<float>::infinity(), zmax = -std::numeric_limits<float>::infinity();
    double ox = 0, oy = 0, oz = 0;  // origin (first point) so sums stay well conditioned
  };
  std::vector<Acc> acc(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int s = seg[i];
    if (s < 0) continue;
    Acc& a = acc[static_cast<std::size_t>(s)];
    if (a.n == 0) {
      a.ox = c.x[i];
      a.oy = c.y[i];
      a.oz = c.z[i];
    }
    const double dx = c.x[i] - a.ox, dy = c.y[i] - a.oy, dz = c.z[i] - a.oz;
    a.n += 1;
    a.sx += dx;
    a.sy += dy;
    a.sz += dz;
    a.xx += dx * dx;
    a.xy += dx * dy;
    a.xz += dx * dz;
    a.yy += dy * dy;
    a.yz += dy * dz;
    a.zz += dz * dz;
    a.h += std::isfinite(height[i]) ? height[i] : 0.0;
    a.zmin = std::min(a.zmin, c.z[i]);
    a.zmax = std::max(a.zmax, c.z[i]);
  }
  std::vector<SegmentStats> out(acc.size());
  for (std::size_t s = 0; s < acc.size(); ++s) {
    const Acc& a = acc[s];
    SegmentStats& o = out[s];
    if (a.n == 0) {
      o = {kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
      continue;
    }
    const double mx = a.sx / a.n, my = a.sy / a.n, mz = a.sz / a.n;
    Eigen::Matrix3d cov;
    cov(0, 0) = a.xx / a.n - mx * mx;
    cov(0, 1) = cov(1, 0) = a.xy / a.n - mx * my;
    cov(0, 2) = cov(2, 0) = a.xz / a.n - mx * mz;
    cov(1, 1) = a.yy / a.n - my * my;
    cov(1, 2) = cov(2, 1) = a.yz / a.n - my * mz;
    cov(2, 2) = a.zz / a.n - mz * mz;
    const features::PointEigenFeatures f =
        features::eigenFeaturesFromCovariance(cov, static_cast<int>(a.n), 3);
    o.lin = f.linearity;
    o.plan = f.planarity;
    o.scat = f.scattering;
    o.vert = f.verticality;
    o.dirz = f.directionZ;
    o.logsize = static_cast<float>(std::log10(a.n));
    o.zext = a.zmax - a.zmin;
    o.ext = std::isfinite(f.lambda0) ? std::sqrt(std::max(0.0f, f.lambda0)) : 0.0f;
    o.height = static_cast<float>(a.h / a.n);
  }
  return out;
}

// Vertical context in xy columns of `cell` metres: slabs of `slab` metres of height above ground
// (64 slabs), a bit per occupied slab. below = occupied share of the slabs strictly between the
// ground slab and the point's; above = occupied share of the 8 slabs above the point; extent =
// z range of the column (m).
ColumnFeatures columnFeatures(const PointCloud& c, const std::vector<std::uint8_t>& usable,
                              const std::vector<float>& height, float cell, float slab) {
  const std::size_t n = c.size();
  ColumnFeatures out{std::vector<float>(n, kNaN), std::vector<float>(n, kNaN), std::vector<float>(n, kNaN)};
  struct Col {
    std::uint64_t bits = 0;
    float zmin = std::numeric_limits<float>::infinity(), zmax = -std::numeric_limits<float>::infinity();
  };
  auto key = [cell](float x, float y) {
    return (static_cast<std::int64_t>(std::floor(x / cell)) << 32) ^
           (static_cast<std::int64_t>(std::floor(y / cell)) & 0xFFFFFFFFLL);
  };
  auto slabOf = [slab](float h) { return std::clamp(static_cast<int>(std::floor(h / slab)), 0, 63); };
  std::unordered_map<std::int64_t, Col> cols;
  cols.reserve(n / 4 + 16);
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i] || !std::isfinite(height[i])) continue;
    Col& col = cols[key(c.x[i], c.y[i])];
    col.bits |= std::uint64_t{1} << slabOf(height[i]);
    col.zmin = std::min(col.zmin, c.z[i]);
    col.zmax = std::max(col.zmax, c.z[i]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i] || !std::isfinite(height[i])) continue;
    const Col& col = cols.at(key(c.x[i], c.y[i]));
    const int s = slabOf(height[i]);
    int occBelow = 0;
    for (int b = 1; b < s; ++b) occBelow += static_cast<int>((col.bits >> b) & 1u);
    int occAbove = 0, slotsAbove = 0;
    for (int b = s + 1; b <= std::min(63, s + 8); ++b) {
      occAbove += static_cast<int>((col.bits >> b) & 1u);
      ++slotsAbove;
    }
    out.below[i] = s > 1 ? static_cast<float>(occBelow) / static_cast<float>(s - 1) : 1.0f;
    out.above[i] = slotsAbove ? static_cast<float>(occAbove) / static_cast<float>(slotsAbove) : 0.0f;
    out.extent[i] = col.zmax - col.zmin;
  }
  return out;
}

}  // namespace detail

using detail::ColumnFeatures;
using detail::SegmentStats;
using detail::columnFeatures;
using detail::segmentOrganised;
using detail::segmentStatistics;

namespace {

// Mean of the points in each cube of `size` metres; voxels numbered in order of their first point
// (deterministic). voxelOf[i] = voxel of point i. Every input point must be usable.
PointCloud voxelCentroids(const PointCloud& c, float size, std::vector<std::uint32_t>& voxelOf) {
  const std::size_t n = c.size();
  voxelOf.resize(n);
  auto cellOf = [size](float v) { return static_cast<std::int64_t>(std::floor(v / size)) & 0x1FFFFF; };
  std::unordered_map<std::int64_t, std::uint32_t> index;
  index.reserve(n / 2 + 16);
  std::vector<double> sx, sy, sz;
  std::vector<std::uint32_t> count;
  std::vector<float> ox, oy, oz;  // first point of the voxel: sums are centred on it
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t key = (cellOf(c.x[i]) << 42) | (cellOf(c.y[i]) << 21) | cellOf(c.z[i]);
    auto [it, added] = index.emplace(key, static_cast<std::uint32_t>(count.size()));
    if (added) {
      sx.push_back(0);
      sy.push_back(0);
      sz.push_back(0);
      count.push_back(0);
      ox.push_back(c.x[i]);
      oy.push_back(c.y[i]);
      oz.push_back(c.z[i]);
    }
    const std::uint32_t v = it->second;
    voxelOf[i] = v;
    sx[v] += c.x[i] - ox[v];
    sy[v] += c.y[i] - oy[v];
    sz[v] += c.z[i] - oz[v];
    ++count[v];
  }
  PointCloud out;
  out.reserve(count.size());
  for (std::size_t v = 0; v < count.size(); ++v)
    out.push(ox[v] + static_cast<float>(sx[v] / count[v]), oy[v] + static_cast<float>(sy[v] / count[v]),
             oz[v] + static_cast<float>(sz[v] / count[v]));
  return out;
}

// Ground (lowest z) and top (highest z) over the (2 window + 1)^2 xy cells of `cell` metres around
// each point's cell; NaN for unusable points.
struct VerticalExtent {
  std::vector<float> ground, top;
};
VerticalExtent verticalExtent(const PointCloud& cloud, const std::vector<std::uint8_t>& usable, float cell,
                              int window) {
  const std::size_t n = cloud.size();
  VerticalExtent out{std::vector<float>(n, kNaN), std::vector<float>(n, kNaN)};
  auto key = [cell](float v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  auto pack = [](std::int64_t ix, std::int64_t iy) { return (ix << 32) ^ (iy & 0xFFFFFFFFLL); };
  std::unordered_map<std::int64_t, std::pair<float, float>> cells;  // (min z, max z)
  cells.reserve(n / 8 + 16);
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i]) continue;
    const std::int64_t k = pack(key(cloud.x[i]), key(cloud.y[i]));
    auto it = cells.find(k);
    if (it == cells.end()) cells.emplace(k, std::make_pair(cloud.z[i], cloud.z[i]));
    else it->second = {std::min(it->second.first, cloud.z[i]), std::max(it->second.second, cloud.z[i])};
  }
  std::unordered_map<std::int64_t, std::pair<float, float>> around;
  around.reserve(cells.size());
  for (const auto& [k, v] : cells) {
    (void)v;
    const std::int64_t ix = k >> 32;
    const std::int64_t iy = static_cast<std::int64_t>(static_cast<std::int32_t>(k & 0xFFFFFFFFLL));
    float lo = std::numeric_limits<float>::infinity(), hi = -std::numeric_limits<float>::infinity();
    for (std::int64_t dy = -window; dy <= window; ++dy)
      for (std::int64_t dx = -window; dx <= window; ++dx) {
        auto it = cells.find(pack(ix + dx, iy + dy));
        if (it == cells.end()) continue;
        lo = std::min(lo, it->second.first);
        hi = std::max(hi, it->second.second);
      }
    around.emplace(k, std::make_pair(lo, hi));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i]) continue;
    const auto& e = around.at(pack(key(cloud.x[i]), key(cloud.y[i])));
    out.ground[i] = e.first;
    out.top[i] = e.second;
  }
  return out;
}

// Large-context eigen-features: the working points' centroids in cubes of `voxel` metres, features
// at `radii` over those centroids, inherited by every working point of a coarse voxel.
std::vector<features::EigenFeatureSet> contextFeatures(const PointCloud& work, float voxel,
                                                       const std::vector<float>& radii, int minPoints,
                                                       std::vector<std::uint32_t>& coarseOf) {
  const PointCloud coarse = voxelCentroids(work, voxel, coarseOf);
  features::GeometryOptions go;
  go.withVectors = false;
  return features::computeEigenFeaturesMultiScale(coarse, radii, minPoints, go);
}

}  // namespace

std::vector<std::string> structureFeatureNames(const StructureFeatureParams& params) {
  if (params.neighbourhood == StructureNeighbourhood::Grid) return detail::gridStructureFeatureNames(params);
  std::vector<std::string> names;
  for (float r : params.radii) {
    const std::string t = radiusTag(r);
    for (const char* base : {"lin_", "plan_", "scat_", "vert_", "dirz_"}) names.push_back(base + t);
    if (params.neighbourCounts) names.push_back("logn_" + t);
  }
  for (const char* n : {"cond_lin", "cond_plan", "cond_scat", "cond_vert", "cond_dirz"}) names.emplace_back(n);
  if (params.segmentShape)
    for (const char* n : {"seg_lin", "seg_plan", "seg_scat", "seg_vert", "seg_dirz", "seg_logsize", "seg_zext",
                          "seg_ext", "seg_height"})
      names.emplace_back(n);
  for (const char* n : {"height", "col_below", "col_above", "col_ext"}) names.emplace_back(n);
  for (float r : params.contextRadii) {
    const std::string t = radiusTag(r);
    for (const char* base : {"clin_", "cplan_", "cscat_", "cvert_", "cdirz_"}) names.push_back(base + t);
  }
  if (params.heightContext) {
    names.emplace_back("top");
    names.emplace_back("rel_height");
  }
  if (params.ndvier) {
    names.emplace_back("ndvier");
    names.emplace_back("seg_ndvier");
  }
  return names;
}

std::vector<std::uint8_t> usablePoints(const PointCloud& cloud) {
  std::vector<std::uint8_t> u(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float x = cloud.x[i], y = cloud.y[i], z = cloud.z[i];
    u[i] = cloud.isValid(i) && std::isfinite(x) && std::isfinite(y) && std::isfinite(z) &&
                   !(x == 0.0f && y == 0.0f && z == 0.0f)
               ? 1
               : 0;
  }
  return u;
}

std::vector<float> heightAboveGround(const PointCloud& cloud, const std::vector<std::uint8_t>& usable,
                                     float cell, int window) {
  const VerticalExtent e = verticalExtent(cloud, usable, cell, window);
  std::vector<float> h(cloud.size(), kNaN);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (usable[i]) h[i] = cloud.z[i] - e.ground[i];
  return h;
}

StructureFeatures computeStructureFeatures(const PointCloud& cloud, const StructureFeatureParams& params) {
  params.validate();
  cloud.validate();
  if (params.neighbourhood == StructureNeighbourhood::Grid) return detail::computeGridStructureFeatures(cloud, params);
  const bool organised = cloud.grid.organised();
  if (params.ndvier && !organised)
    throw Error("features.ndvier", "NDVIER needs an organised scan (range-image grid); this cloud has none");
  StructureFeatures out;
  out.names = structureFeatureNames(params);
  const std::size_t n = cloud.size();
  const int dims = static_cast<int>(out.names.size());

  auto t0 = Clock::now();
  out.usable = usablePoints(cloud);
  // Working cloud: organised scans keep their grid (unusable cells marked invalid); unorganised
  // clouds are compacted to their usable points, or to the centroids of their voxels.
  // `workOf[i]` is the working point of input point i (for usable points).
  PointCloud work;
  std::vector<std::uint32_t> workOf(n, 0);
  if (organised) {
    work.x = cloud.x;
    work.y = cloud.y;
    work.z = cloud.z;
    work.grid = cloud.grid;
    work.valid = out.usable;
    for (std::size_t i = 0; i < n; ++i) workOf[i] = static_cast<std::uint32_t>(i);
  } else {
    PointCloud compact;
    for (std::size_t i = 0; i < n; ++i) {
      if (!out.usable[i]) continue;
      workOf[i] = static_cast<std::uint32_t>(compact.size());
      compact.push(cloud.x[i], cloud.y[i], cloud.z[i]);
    }
    if (params.voxelSize > 0) {
      std::vector<std::uint32_t> voxelOf;
      work = voxelCentroids(compact, params.voxelSize, voxelOf);
      for (std::size_t i = 0; i < n; ++i)
        if (out.usable[i]) workOf[i] = voxelOf[workOf[i]];
    } else {
      work = std::move(compact);
    }
  }
  const std::size_t m = work.size();
  std::vector<std::uint8_t> workUsable = organised ? out.usable : std::vector<std::uint8_t>(m, 1);
  for (const char* stage : kStructureStages) out.times.declare(stage);
  out.times.record("prepare", millisecondsSince(t0));

  t0 = Clock::now();
  features::GeometryOptions go;
  go.withVectors = false;
  const std::vector<features::EigenFeatureSet> scales =
      m ? features::computeEigenFeaturesMultiScale(work, params.radii, params.minPoints, go)
        : std::vector<features::EigenFeatureSet>{};
  out.times.record("eigen_multiscale", millisecondsSince(t0));

  t0 = Clock::now();
  std::vector<std::int32_t> seg;
  int segCount = 0;
  if (m) seg = organised ? segmentOrganised(work, params.segmentation, segCount)
                         : segmentKnnGraph(work, scales.front(), params.segmentation, segCount);
  out.times.record("segmentation", millisecondsSince(t0));

  t0 = Clock::now();
  features::EigenFeatureSet cond;
  if (m) {
    features::SameSegment ss;
    ss.segmentOfPoint = seg;
    ss.base = features::Radius{params.conditionalRadius, params.minPoints};
    cond = features::computeEigenFeatures(work, ss, go);
  }
  out.times.record("conditional", millisecondsSince(t0));

  t0 = Clock::now();
  const VerticalExtent extent =
      m ? verticalExtent(work, workUsable, params.groundCell, params.groundWindow) : VerticalExtent{};
  std::vector<float> height(m, kNaN);
  for (std::size_t w = 0; w < m; ++w)
    if (workUsable[w]) height[w] = work.z[w] - extent.ground[w];
  const ColumnFeatures column = m ? columnFeatures(work, workUsable, height, 0.5f, 0.25f) : ColumnFeatures{};
  out.times.record("ground", millisecondsSince(t0));

  t0 = Clock::now();
  const std::vector<SegmentStats> stats = m ? segmentStatistics(work, seg, segCount, height) : std::vector<SegmentStats>{};
  out.times.record("segment_stats", millisecondsSince(t0));

  t0 = Clock::now();
  std::vector<std::uint32_t> coarseOf;
  const std::vector<features::EigenFeatureSet> context =
      m && !params.contextRadii.empty()
          ? contextFeatures(work, params.contextVoxel, params.contextRadii, params.minPoints, coarseOf)
          : std::vector<features::EigenFeatureSet>{};
  out.times.record("context", millisecondsSince(t0));

  features::NdvierResult nd;
  if (params.ndvier && m) {
    t0 = Clock::now();
    nd = features::computeNdvier(work, seg, segCount);
    out.times.record("ndvier", millisecondsSince(t0));
  }

  t0 = Clock::now();
  out.representative.assign(n, -1);
  {
    std::vector<std::int32_t> firstOfWork(m, -1);
    for (std::size_t i = 0; i < n; ++i) {
      if (!out.usable[i]) continue;
      std::int32_t& f = firstOfWork[workOf[i]];
      if (f < 0) f = static_cast<std::int32_t>(i);
      out.representative[i] = f;
    }
  }
  out.matrix = cv::Mat(static_cast<int>(n), dims, CV_32F, cv::Scalar(kNaN));
  out.segment.assign(n, -1);
  out.segmentCount = segCount;
  const SegmentStats none{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  cv::parallel_for_(cv::Range(0, static_cast<int>(n)), [&](const cv::Range& rg) {
    for (int i = rg.start; i < rg.end; ++i) {
      if (!out.usable[static_cast<std::size_t>(i)]) continue;
      const std::size_t w = workOf[static_cast<std::size_t>(i)];
      float* row = out.matrix.ptr<float>(i);
      int col = 0;
      for (const auto& s : scales) {
        row[col++] = s.linearity[w];
        row[col++] = s.planarity[w];
        row[col++] = s.scattering[w];
        row[col++] = s.verticality[w];
        row[col++] = s.directionZ[w];
        if (params.neighbourCounts) row[col++] = std::log10(static_cast<float>(std::max(1, s.neighbours[w])));
      }
      row[col++] = cond.linearity[w];
      row[col++] = cond.planarity[w];
      row[col++] = cond.scattering[w];
      row[col++] = cond.verticality[w];
      row[col++] = cond.directionZ[w];
      const int sid = seg[w];
      const SegmentStats& st = sid >= 0 ? stats[static_cast<std::size_t>(sid)] : none;
      if (params.segmentShape)
        for (float v : {st.lin, st.plan, st.scat, st.vert, st.dirz, st.logsize, st.zext, st.ext, st.height})
          row[col++] = v;
      row[col++] = height[w];
      row[col++] = column.below[w];
      row[col++] = column.above[w];
      row[col++] = column.extent[w];
      for (const auto& s : context) {
        const std::size_t cw = coarseOf[w];
        row[col++] = s.linearity[cw];
        row[col++] = s.planarity[cw];
        row[col++] = s.scattering[cw];
        row[col++] = s.verticality[cw];
        row[col++] = s.directionZ[cw];
      }
      if (params.heightContext) {
        const float top = extent.top[w] - work.z[w];
        row[col++] = top;
        row[col++] = height[w] + top > 0 ? height[w] / (height[w] + top) : 0.0f;
      }
      if (params.ndvier) {
        row[col++] = nd.perPoint[w];
        row[col++] = sid >= 0 ? nd.perSegmentMean[static_cast<std::size_t>(sid)] : kNaN;
      }
      out.segment[static_cast<std::size_t>(i)] = sid;
    }
  });
  out.times.add("prepare", millisecondsSince(t0));
  return out;
}

}  // namespace sylva::terrain
