// The k-d tree behind PointIndex. Contract: include/sylva/core/point_index.hpp.
#include "sylva/core/point_index.hpp"

#include <cmath>
#include <limits>

#include <nanoflann.hpp>

namespace sylva {

namespace {

// nanoflann's dataset adaptor over three coordinate arrays (no copy).
struct CoordinateArrays {
  const float* x;
  const float* y;
  const float* z;
  std::size_t n;
  std::size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return dim == 0 ? x[i] : (dim == 1 ? y[i] : z[i]); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CoordinateArrays>,
                                                   CoordinateArrays, 3, std::uint32_t>;

// 16 points per leaf: the setting the feature and terrain code measured as fastest for k-NN.
constexpr std::size_t kLeafSize = 16;

}  // namespace

struct PointIndex::Tree {
  CoordinateArrays points;
  KdTree tree;
  explicit Tree(CoordinateArrays p) : points(p), tree(3, points, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {
    if (points.n > 0) tree.buildIndex();
  }
};

PointIndex::PointIndex(const float* x, const float* y, const float* z, std::size_t n)
    : tree_(std::make_unique<Tree>(CoordinateArrays{x, y, z, n})) {}

PointIndex::PointIndex(const PointCloud& cloud) : PointIndex(cloud.x.data(), cloud.y.data(), cloud.z.data(), cloud.size()) {}

PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

std::size_t PointIndex::size() const noexcept { return tree_->points.n; }

std::size_t PointIndex::nearest(const float q[3], std::size_t k, std::uint32_t* index, float* squaredDistance) const {
  if (tree_->points.n == 0 || k == 0) return 0;
  return tree_->tree.knnSearch(q, k, index, squaredDistance);
}

void PointIndex::within(const float q[3], float squaredRadius, std::vector<std::pair<std::uint32_t, float>>& hits,
                        bool sorted) const {
  hits.clear();
  if (tree_->points.n == 0) return;
  nanoflann::SearchParams params;
  params.sorted = sorted;
  // nanoflann keeps d2 < radius (strict); the next float above r^2 makes it inclusive.
  tree_->tree.radiusSearch(q, std::nextafter(squaredRadius, std::numeric_limits<float>::infinity()), hits, params);
}

}  // namespace sylva
