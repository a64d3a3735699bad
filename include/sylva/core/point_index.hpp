// PointIndex — a k-d tree (nanoflann) over 3-D points held in three float arrays, zero-copy: the
// one spatial index of the library (features' neighbourhoods, the k-NN graph of segmentation,
// terrain). nanoflann stays a private dependency: this header does not include it.
//
// Contract
// - PointIndex(x, y, z, n) indexes points 0..n-1 of the arrays, which must stay alive and
//   unchanged while the index is used; PointIndex(cloud) indexes every point of a PointCloud
//   (callers that must skip invalid points index a compact copy and map indices back).
//   All coordinates must be finite. Building is O(n log n); queries are const and thread-safe.
// - nearest(q, k, index, squaredDistance): the min(k, size()) nearest indexed points of q, nearest
//   first (a query point that is itself indexed is its own first neighbour at distance 0); both
//   output arrays need room for k entries. Returns the number found.
// - within(q, squaredRadius, hits, sorted): every indexed point at squared distance
//   <= squaredRadius (inclusive), as (index, squared distance), by increasing distance when
//   `sorted`, else in the tree's order. `hits` is overwritten.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "sylva/core/point_cloud.hpp"

namespace sylva {

class PointIndex {
 public:
  PointIndex(const float* x, const float* y, const float* z, std::size_t n);
  explicit PointIndex(const PointCloud& cloud);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  std::size_t size() const noexcept;
  std::size_t nearest(const float q[3], std::size_t k, std::uint32_t* index, float* squaredDistance) const;
  void within(const float q[3], float squaredRadius, std::vector<std::pair<std::uint32_t, float>>& hits,
              bool sorted = false) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace sylva
