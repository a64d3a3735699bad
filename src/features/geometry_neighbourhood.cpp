// Unorganised-cloud neighbourhoods: the voxel grid behind Radius / LalondeSupport / multi-scale
// queries, and the nanoflann KD-tree behind Knn. Contract: include/sylva/features/geometry.hpp.
//
// Why a voxel grid and not a KD-tree for fixed radii: with cell edge = (largest radius) / 2 every
// neighbour of a point lies in the 5x5x5 cells around the point's cell, and because cells are
// keyed ix + nx*(iy + ny*iz) and points are sorted by key, the five cells ix-2..ix+2 of one
// (iy, iz) row are one contiguous run of points. A query is therefore at most 25 linear scans
// over sorted, cache-resident float arrays (found once per cell, shared by its points; a point
// skips runs whose y/z slab lies beyond r) — no tree descent, no result-list allocation, no sort.
// The runs' candidates are gathered once per cell into a block (coordinates + double moment
// records, geometry_detail.hpp) that every query point of the cell scans with the SIMD kernel of
// geometry_radius_kernel.cpp.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "geometry_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/point_index.hpp"

namespace sylva::features::detail {
namespace {

// Cells of edge radius / kSpan: a query scans the (2*kSpan+1)^2 runs of (2*kSpan+1) cells around
// its cell. kSpan = 2 covers (2.5 r)^2 of a surface instead of (3 r)^2 for kSpan = 1 (fewer
// rejected candidates) and lets a point skip corner runs that lie wholly beyond r.
constexpr int kSpan = 2;
constexpr int kRuns = (2 * kSpan + 1) * (2 * kSpan + 1);

struct Run {
  std::uint32_t first, last;  // sorted point range
  float ylo, yhi, zlo, zhi;   // the run's y/z slab (slightly enlarged: culling must be conservative)
};

class VoxelGrid {
 public:
  VoxelGrid(const PointCloud& cloud, const std::vector<std::uint8_t>& usable, float radius,
            const std::vector<std::int32_t>& segment) {
    // Slightly larger than radius / kSpan so float rounding of (x - origin) / cell can never put a
    // neighbour at distance exactly r more than kSpan cells away.
    cell_ = static_cast<double>(radius) / kSpan * (1.0 + 1e-6);
    const std::size_t n = cloud.size();
    double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                    std::numeric_limits<double>::max()};
    double hi[3] = {-lo[0], -lo[1], -lo[2]};
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!usable[i]) continue;
      ++count;
      const double p[3] = {cloud.x[i], cloud.y[i], cloud.z[i]};
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    }
    if (count == 0) return;
    if (count > std::numeric_limits<std::uint32_t>::max())
      throw Error("point cloud", "more than 2^32 points are not supported");
    for (int a = 0; a < 3; ++a) {
      origin_[a] = lo[a];
      const double extent = std::floor((hi[a] - lo[a]) / cell_) + 1.0;
      if (extent > double(1 << 20))
        throw Error("radius.r", "too small for the cloud extent (over 2^20 cells per axis)");
      dim_[a] = static_cast<std::int64_t>(extent);
    }
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
    keyed.reserve(count);
    for (std::size_t i = 0; i < n; ++i)
      if (usable[i]) keyed.emplace_back(keyOf(cloud.x[i], cloud.y[i], cloud.z[i]), static_cast<std::uint32_t>(i));
    // (key, index) pairs are unique, so the parallel sort's result is one total order: the same
    // for any thread count.
    tbb::parallel_sort(keyed.begin(), keyed.end());
    order_.resize(count);
    xs_.resize(count);
    ys_.resize(count);
    zs_.resize(count);
    if (!segment.empty()) seg_.resize(count);
    for (std::size_t s = 0; s < count; ++s) {
      const std::uint32_t i = keyed[s].second;
      order_[s] = i;
      xs_[s] = cloud.x[i];
      ys_[s] = cloud.y[i];
      zs_[s] = cloud.z[i];
      if (!segment.empty()) seg_[s] = segment[i];
      if (s == 0 || keyed[s].first != keyed[s - 1].first) {
        cellKey_.push_back(keyed[s].first);
        cellStart_.push_back(static_cast<std::uint32_t>(s));
      }
    }
    cellStart_.push_back(static_cast<std::uint32_t>(count));
    // Row table: rowStart_[iy + ny*iz] = first cell of that (y, z) row (cells are sorted by key,
    // so rows are contiguous). Replaces two binary searches over all cells per run with a lookup
    // plus a search inside one row; skipped (binary search fallback) for huge sparse grids.
    const std::uint64_t rows = static_cast<std::uint64_t>(dim_[1]) * static_cast<std::uint64_t>(dim_[2]);
    if (rows <= (std::uint64_t(1) << 22) && rows <= 8 * cellKey_.size() + 1024) {
      rowStart_.assign(rows + 1, 0);
      for (std::uint64_t key : cellKey_) ++rowStart_[key / static_cast<std::uint64_t>(dim_[0]) + 1];
      for (std::size_t r = 1; r < rowStart_.size(); ++r) rowStart_[r] += rowStart_[r - 1];
    }
  }

  std::size_t cells() const noexcept { return cellKey_.size(); }
  std::uint32_t begin(std::size_t c) const noexcept { return cellStart_[c]; }
  std::uint32_t end(std::size_t c) const noexcept { return cellStart_[c + 1]; }
  const float* xs() const noexcept { return xs_.data(); }
  const float* ys() const noexcept { return ys_.data(); }
  const float* zs() const noexcept { return zs_.data(); }
  const std::int32_t* seg() const noexcept { return seg_.empty() ? nullptr : seg_.data(); }
  std::uint32_t original(std::uint32_t s) const noexcept { return order_[s]; }

  // The non-empty point runs covering the (2*kSpan+1)^3 cells around cell c; returns their count.
  int runs(std::size_t c, std::array<Run, kRuns>& out) const {
    const std::uint64_t key = cellKey_[c];
    const std::int64_t ix = static_cast<std::int64_t>(key % static_cast<std::uint64_t>(dim_[0]));
    const std::uint64_t rest = key / static_cast<std::uint64_t>(dim_[0]);
    const std::int64_t iy = static_cast<std::int64_t>(rest % static_cast<std::uint64_t>(dim_[1]));
    const std::int64_t iz = static_cast<std::int64_t>(rest / static_cast<std::uint64_t>(dim_[1]));
    const std::int64_t x0 = std::max<std::int64_t>(ix - kSpan, 0);
    const std::int64_t x1 = std::min<std::int64_t>(ix + kSpan, dim_[0] - 1);
    const double margin = 1e-5 * cell_ + 1e-6;
    int k = 0;
    for (std::int64_t z = iz - kSpan; z <= iz + kSpan; ++z) {
      if (z < 0 || z >= dim_[2]) continue;
      for (std::int64_t y = iy - kSpan; y <= iy + kSpan; ++y) {
        if (y < 0 || y >= dim_[1]) continue;
        const std::uint64_t row = static_cast<std::uint64_t>(y + dim_[1] * z);
        const std::uint64_t base = static_cast<std::uint64_t>(dim_[0]) * row;
        auto first = cellKey_.begin(), last = cellKey_.end();
        if (!rowStart_.empty()) {
          first = cellKey_.begin() + rowStart_[row];
          last = cellKey_.begin() + rowStart_[row + 1];
        }
        const auto lo = std::lower_bound(first, last, base + static_cast<std::uint64_t>(x0));
        const auto hi = std::upper_bound(lo, last, base + static_cast<std::uint64_t>(x1));
        if (lo == hi) continue;
        Run& r = out[k++];
        r.first = cellStart_[static_cast<std::size_t>(lo - cellKey_.begin())];
        r.last = cellStart_[static_cast<std::size_t>(hi - cellKey_.begin())];
        r.ylo = static_cast<float>(origin_[1] + double(y) * cell_ - margin);
        r.yhi = static_cast<float>(origin_[1] + double(y + 1) * cell_ + margin);
        r.zlo = static_cast<float>(origin_[2] + double(z) * cell_ - margin);
        r.zhi = static_cast<float>(origin_[2] + double(z + 1) * cell_ + margin);
      }
    }
    return k;
  }

 private:
  std::uint64_t keyOf(float x, float y, float z) const {
    const auto ix = static_cast<std::uint64_t>(std::floor((double(x) - origin_[0]) / cell_));
    const auto iy = static_cast<std::uint64_t>(std::floor((double(y) - origin_[1]) / cell_));
    const auto iz = static_cast<std::uint64_t>(std::floor((double(z) - origin_[2]) / cell_));
    return ix + static_cast<std::uint64_t>(dim_[0]) * (iy + static_cast<std::uint64_t>(dim_[1]) * iz);
  }

  double cell_ = 1.0;
  double origin_[3] = {0, 0, 0};
  std::int64_t dim_[3] = {1, 1, 1};
  std::vector<std::uint64_t> cellKey_;
  std::vector<std::uint32_t> cellStart_;
  std::vector<std::uint32_t> rowStart_;  // empty: no row table
  std::vector<std::uint32_t> order_;
  std::vector<float> xs_, ys_, zs_;
  std::vector<std::int32_t> seg_;
};


// One cell's candidates (BlockView in geometry_detail.hpp), rebuilt per cell into reused buffers.
struct Block {
  std::vector<float> x, y, z;
  std::vector<std::int32_t> seg;
  std::vector<double> rec;
  std::vector<BlockSpan> spans;
  std::uint32_t size = 0;

  BlockView view() const {
    return {x.data(), y.data(), z.data(), seg.empty() ? nullptr : seg.data(), rec.data(),
            spans.data(), static_cast<int>(spans.size()), size};
  }
};

void buildBlock(const VoxelGrid& g, std::size_t c, const std::array<Run, kRuns>& runs, int runCount,
                bool filter, Block& b) {
  std::uint32_t total = 0;
  for (int k = 0; k < runCount; ++k) total += runs[k].last - runs[k].first;
  const std::size_t padded = static_cast<std::size_t>(total) + 8;  // vector loads may run 7 past
  if (b.x.size() < padded) {
    const std::size_t cap = std::max(padded, 2 * b.x.size());
    b.x.resize(cap);
    b.y.resize(cap);
    b.z.resize(cap);
    b.rec.resize(4 * cap);
    if (filter) b.seg.resize(cap);
  }
  if (filter && b.seg.size() < b.x.size()) b.seg.resize(b.x.size());
  b.spans.clear();
  b.size = total;
  // Reference: the cell's first point. Offsets of floats from a float are exact in double.
  const std::uint32_t r0 = g.begin(c);
  const double rx = g.xs()[r0], ry = g.ys()[r0], rz = g.zs()[r0];
  std::uint32_t at = 0;
  for (int k = 0; k < runCount; ++k) {
    const Run& run = runs[k];
    const std::uint32_t len = run.last - run.first;
    std::copy_n(g.xs() + run.first, len, b.x.data() + at);
    std::copy_n(g.ys() + run.first, len, b.y.data() + at);
    std::copy_n(g.zs() + run.first, len, b.z.data() + at);
    if (filter) std::copy_n(g.seg() + run.first, len, b.seg.data() + at);
    double* rec = b.rec.data() + 4 * static_cast<std::size_t>(at);
    for (std::uint32_t j = 0; j < len; ++j) {
      rec[4 * j] = double(b.x[at + j]) - rx;
      rec[4 * j + 1] = double(b.y[at + j]) - ry;
      rec[4 * j + 2] = double(b.z[at + j]) - rz;
      rec[4 * j + 3] = 1.0;
    }
    b.spans.push_back({at, at + len, run.ylo, run.yhi, run.zlo, run.zhi});
    at += len;
  }
  for (std::uint32_t j = total; j < total + 8; ++j) b.x[j] = b.y[j] = b.z[j] = 0.0f;
}

}  // namespace

void radiusFeatures(const PointCloud& cloud, const std::vector<std::uint8_t>& usable,
                    const std::vector<float>& radiiAscending, int minPoints,
                    const std::vector<std::int32_t>& segment,
                    std::vector<EigenFeatureSet*>& outs, std::vector<std::uint8_t>& status,
                    bool portableKernel) {
  const std::size_t n = cloud.size();
  const int scales = static_cast<int>(radiiAscending.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (usable[i]) continue;
    for (int s = 0; s < scales; ++s) {
      storeInvalid(*outs[s], i);
      status[s * n + i] = kInvalid;
    }
  }
  const VoxelGrid grid(cloud, usable, radiiAscending.back(), segment);
  std::vector<float> r2(radiiAscending.size());
  for (std::size_t s = 0; s < r2.size(); ++s) r2[s] = radiiAscending[s] * radiiAscending[s];
  const bool filter = !segment.empty();
  const QueryKernel kernel = portableKernel ? portableQueryKernel() : queryKernel();

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, grid.cells(), 16), [&](const auto& range) {
    std::array<Run, kRuns> runs{};
    Block block;
    QueryScratch scratch;
    std::vector<double> acc(static_cast<std::size_t>(scales) * kAccDoubles);
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      const int runCount = grid.runs(c, runs);
      buildBlock(grid, c, runs, runCount, filter, block);
      const BlockView view = block.view();
      scratch.fit(block.size, scales);
      for (std::uint32_t q = grid.begin(c); q < grid.end(c); ++q) {
        std::fill(acc.begin(), acc.end(), 0.0);
        const std::int32_t qs = filter ? grid.seg()[q] : 0;
        // A point without a segment has no neighbours by definition (not even itself).
        if (!filter || qs >= 0)
          kernel(view, grid.xs()[q], grid.ys()[q], grid.zs()[q], qs, filter, r2.data(), scales,
                 scratch, acc.data());
        const std::uint32_t i = grid.original(q);
        for (int s = 0; s < scales; ++s) {
          double* a = acc.data() + static_cast<std::size_t>(s) * kAccDoubles;
          if (s > 0)  // rings -> spheres
            for (int k = 0; k < kAccDoubles; ++k) a[k] += a[k - kAccDoubles];
          status[s * n + i] = storeFromMoments(*outs[s], i, momentsOf(a), minPoints);
        }
      }
    }
  });
}

std::vector<std::vector<std::uint32_t>> radiusNeighboursImpl(const PointCloud& cloud, float r) {
  const auto usable = usablePoints(cloud);
  const VoxelGrid grid(cloud, usable, r, {});
  std::vector<std::vector<std::uint32_t>> result(cloud.size());
  const float r2 = r * r;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, grid.cells(), 32), [&](const auto& range) {
    std::array<Run, kRuns> runs{};
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      const int runCount = grid.runs(c, runs);
      for (std::uint32_t q = grid.begin(c); q < grid.end(c); ++q) {
        auto& out = result[grid.original(q)];
        const float qx = grid.xs()[q], qy = grid.ys()[q], qz = grid.zs()[q];
        for (int k = 0; k < runCount; ++k)
          for (std::uint32_t j = runs[k].first; j < runs[k].last; ++j) {
            const float dx = grid.xs()[j] - qx, dy = grid.ys()[j] - qy, dz = grid.zs()[j] - qz;
            if (dx * dx + dy * dy + dz * dz <= r2) out.push_back(grid.original(j));
          }
        std::sort(out.begin(), out.end());
      }
    }
  });
  return result;
}

// ---- k nearest neighbours (core PointIndex) ---------------------------------------------------

void knnFeatures(const PointCloud& cloud, const std::vector<std::uint8_t>& usable, int k,
                 const std::vector<std::int32_t>& segment, EigenFeatureSet& out,
                 std::vector<std::uint8_t>& status) {
  const std::size_t n = cloud.size();
  PointCloud pts;  // the usable points, compact
  std::vector<std::uint32_t> original;
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i]) {
      storeInvalid(out, i);
      status[i] = kInvalid;
      continue;
    }
    pts.x.push_back(cloud.x[i]);
    pts.y.push_back(cloud.y[i]);
    pts.z.push_back(cloud.z[i]);
    original.push_back(static_cast<std::uint32_t>(i));
  }
  if (original.empty()) return;
  const PointIndex tree(pts);
  const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(k), original.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, original.size(), 256), [&](const auto& range) {
    std::vector<std::uint32_t> idx(kk);
    std::vector<float> d2(kk);
    for (std::size_t q = range.begin(); q != range.end(); ++q) {
      const float query[3] = {pts.x[q], pts.y[q], pts.z[q]};
      const std::size_t found = tree.nearest(query, kk, idx.data(), d2.data());
      const std::uint32_t i = original[q];
      Moments m;
      if (segment.empty() || segment[i] >= 0) {
        for (std::size_t a = 0; a < found; ++a) {
          const std::uint32_t j = idx[a];
          if (!segment.empty() && segment[original[j]] != segment[i]) continue;
          m.add(pts.x[j] - query[0], pts.y[j] - query[1], pts.z[j] - query[2]);
        }
      }
      status[i] = storeFromMoments(out, i, m, 3);
    }
  });
}

}  // namespace sylva::features::detail

namespace sylva::features {

std::vector<std::vector<std::uint32_t>> radiusNeighbours(const PointCloud& cloud, float r) {
  cloud.validate();
  Radius{r, 1}.validate();
  return detail::radiusNeighboursImpl(cloud, r);
}

}  // namespace sylva::features
