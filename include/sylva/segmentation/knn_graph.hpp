// The k-nearest-neighbour graph of a point cloud, as edges for segmentGraph
// (graph_segmentation.hpp): the graph of unorganised scans (dissertation §8.2.1; terrain's
// structure features segment clouds through it).
//
// Contract
// - knnGraphEdges(cloud, k, weight): for every point i (all points are used: coordinates must be
//   finite; index a compact copy to skip invalid ones) the min(k, n - 1) nearest other points j
//   (core PointIndex) give an edge (min(i, j), max(i, j)) of weight `weight(i, j, distance)`, with
//   distance the Euclidean distance in metres. An edge found from both ends appears twice
//   (harmless for segmentGraph, which merges by the smaller weight first). Edges are ordered by
//   their source point i, then by distance: the output does not depend on the thread count.
// - weight(i, j, distance) -> float must be finite and thread-safe (it is called in parallel).
//   O(n log n + n k) time, n k edges.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "sylva/core/point_cloud.hpp"
#include "sylva/core/point_index.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::segmentation {

template <class Weight>
std::vector<Edge> knnGraphEdges(const PointCloud& cloud, int k, const Weight& weight) {
  const std::size_t n = cloud.size();
  if (n < 2 || k <= 0) return {};
  const PointIndex index(cloud);
  const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(k) + 1, n);  // + the point itself
  const std::size_t per = kk - 1;
  std::vector<Edge> edges(n * per);
  std::vector<std::uint8_t> used(edges.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512), [&](const auto& range) {
    std::vector<std::uint32_t> idx(kk);
    std::vector<float> d2(kk);
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const float q[3] = {cloud.x[i], cloud.y[i], cloud.z[i]};
      const std::size_t found = index.nearest(q, kk, idx.data(), d2.data());
      std::size_t slot = i * per;
      for (std::size_t a = 0; a < found && slot < (i + 1) * per; ++a) {
        const std::uint32_t j = idx[a];
        if (j == i) continue;
        const float d = std::sqrt(d2[a]);
        edges[slot] = {static_cast<int>(std::min<std::size_t>(i, j)), static_cast<int>(std::max<std::size_t>(i, j)),
                       static_cast<float>(weight(static_cast<std::uint32_t>(i), j, d))};
        used[slot] = 1;
        ++slot;
      }
    }
  });
  std::vector<Edge> kept;
  kept.reserve(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (used[e]) kept.push_back(edges[e]);
  return kept;
}

}  // namespace sylva::segmentation
