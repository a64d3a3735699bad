// Internal helpers shared by the geometry feature sources (not installed).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sylva/core/point_cloud.hpp"
#include "sylva/features/geometry.hpp"

namespace sylva::features::detail {

// First and second moments of offsets (dx, dy, dz) from a reference point, in double: covariance
// is translation invariant, so offsets from the query point keep the sums small and the
// S2/n - mean*mean^T subtraction free of catastrophic cancellation.
struct Moments {
  double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;

  void add(double dx, double dy, double dz) noexcept {
    n += 1;
    sx += dx;
    sy += dy;
    sz += dz;
    sxx += dx * dx;
    sxy += dx * dy;
    sxz += dx * dz;
    syy += dy * dy;
    syz += dy * dz;
    szz += dz * dz;
  }
  void add(const Moments& o) noexcept {
    n += o.n;
    sx += o.sx;
    sy += o.sy;
    sz += o.sz;
    sxx += o.sxx;
    sxy += o.sxy;
    sxz += o.sxz;
    syy += o.syy;
    syz += o.syz;
    szz += o.szz;
  }
  void subtract(const Moments& o) noexcept {
    n -= o.n;
    sx -= o.sx;
    sy -= o.sy;
    sz -= o.sz;
    sxx -= o.sxx;
    sxy -= o.sxy;
    sxz -= o.sxz;
    syy -= o.syy;
    syz -= o.syz;
    szz -= o.szz;
  }
  // Population covariance (1/n); caller guarantees n > 0.
  Eigen::Matrix3d covariance() const noexcept {
    const double inv = 1.0 / n;
    const double mx = sx * inv, my = sy * inv, mz = sz * inv;
    Eigen::Matrix3d c;
    c(0, 0) = sxx * inv - mx * mx;
    c(0, 1) = c(1, 0) = sxy * inv - mx * my;
    c(0, 2) = c(2, 0) = sxz * inv - mx * mz;
    c(1, 1) = syy * inv - my * my;
    c(1, 2) = c(2, 1) = syz * inv - my * mz;
    c(2, 2) = szz * inv - mz * mz;
    return c;
  }
};

inline bool finitePoint(float x, float y, float z) noexcept {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

// ---- radius kernel (geometry_radius_kernel.cpp) -----------------------------------------------
// The candidates of one voxel cell's query points, gathered once per cell into contiguous arrays:
// original float coordinates (distances are computed from these, exactly as the contract states),
// optional segment ids, and per candidate the double record (dx, dy, dz, 1) of its offset from a
// reference point of the cell. Offsets of float coordinates are exact in double and so are their
// pairwise products, so the moment sums built from the records are exact or nearly so whatever
// their order. Spans are the grid's point runs with their y/z slabs (for per-query culling).
struct BlockSpan {
  std::uint32_t begin, end;
  float ylo, yhi, zlo, zhi;
};
struct BlockView {
  const float* x;
  const float* y;
  const float* z;
  const std::int32_t* seg;  // null without a segment filter
  const double* rec;        // 4 doubles per candidate
  const BlockSpan* spans;
  int spanCount;
  std::uint32_t size;  // candidates; arrays are readable (padded) up to size + 8
};
// Ring lists of one query: list s holds block indices with r[s-1] < d <= r[s].
struct QueryScratch {
  std::vector<std::uint32_t> lists;
  std::uint32_t cap = 0;
  void fit(std::uint32_t candidates, int scales) {
    if (candidates + 16 > cap) cap = std::max(2 * cap, candidates + 16);
    if (lists.size() < static_cast<std::size_t>(scales) * cap) lists.resize(static_cast<std::size_t>(scales) * cap);
  }
};
// Per ring, 16 doubles: (Sx, Sy, Sz, n), (Sxx, Sxy, Sxz, Sx), (Sxy, Syy, Syz, Sy), (Sxz, Syz, Szz, Sz)
// about the block's reference point.
inline constexpr int kAccDoubles = 16;
using QueryKernel = void (*)(const BlockView& b, float qx, float qy, float qz, std::int32_t qseg,
                             bool filter, const float* r2Ascending, int scales, QueryScratch& scratch,
                             double* acc);
// The AVX2 + FMA kernel when the CPU has it, the portable one otherwise (chosen once).
QueryKernel queryKernel();
QueryKernel portableQueryKernel();
inline Moments momentsOf(const double* a) {
  Moments m;
  m.n = a[3];
  m.sx = a[0];
  m.sy = a[1];
  m.sz = a[2];
  m.sxx = a[4];
  m.sxy = a[5];
  m.sxz = a[6];
  m.syy = a[9];
  m.syz = a[10];
  m.szz = a[14];
  return m;
}

// Per-point usability: valid flag set and all coordinates finite.
std::vector<std::uint8_t> usablePoints(const PointCloud& cloud);

// Writes the features of point i from its moments (or NaN when n < minPoints) and updates the
// insufficient / degenerate counters of `out` through the returned flags (counted by callers
// after the parallel loop so counters need no atomics).
enum PointStatus : std::uint8_t { kOk = 0, kInvalid = 1, kInsufficient = 2, kDegenerate = 3 };
PointStatus storeFromMoments(EigenFeatureSet& out, std::size_t i, const Moments& m, int minPoints);
void storeInvalid(EigenFeatureSet& out, std::size_t i);
void tallyStatus(EigenFeatureSet& out, const std::vector<std::uint8_t>& status);

// Neighbourhood kernels (geometry_neighbourhood.cpp / geometry_grid.cpp). `segment` is empty or
// one id per point (SameSegment filter). All fill `out` (already resized) and `status`.
void radiusFeatures(const PointCloud& cloud, const std::vector<std::uint8_t>& usable,
                    const std::vector<float>& radiiAscending, int minPoints,
                    const std::vector<std::int32_t>& segment,
                    std::vector<EigenFeatureSet*>& outs, std::vector<std::uint8_t>& statusOfScale,
                    bool portableKernel = false);
void knnFeatures(const PointCloud& cloud, const std::vector<std::uint8_t>& usable, int k,
                 const std::vector<std::int32_t>& segment, EigenFeatureSet& out,
                 std::vector<std::uint8_t>& status);
void gridFeatures(const PointCloud& cloud, const std::vector<std::uint8_t>& usable,
                  const GridWindow& w, const std::vector<std::int32_t>& segment,
                  EigenFeatureSet& out, std::vector<std::uint8_t>& status);

}  // namespace sylva::features::detail
