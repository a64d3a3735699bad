// Straightforward reference implementations of the geometry features, for accuracy checks and
// for benchmarks that time sylva's kernels against them in the same run (bench/geometry_bench.cpp,
// `sylva bench features`). They are deliberately the textbook way, not fast.
//
// Contract
// - computeEigenFeaturesReference: for every radius separately and every valid point, a nanoflann
//   KD-tree (leaf size 10) radiusSearch (inclusive: |p - q|^2 <= r^2 in float, the same distance
//   sylva's voxel grid uses), then a two-pass double covariance with Eigen (mean first, then
//   1/M sum (p - mean)(p - mean)^T, the query included) and Eigen's iterative
//   SelfAdjointEigenSolver. Features, sign conventions, NaN and counting rules are those of
//   include/sylva/features/geometry.hpp (fewer than max(3, minPoints) neighbours -> NaN,
//   counted in `insufficient`; invalid points -> NaN, counted in `invalid`). Result s belongs to
//   radii[s]. TBB over points (grain 256).
// - computeGridFeaturesReference: organised clouds; for every valid pixel an explicit scan of the
//   GridWindow (no running sums), the same two-pass Eigen covariance and iterative solver.
// Complexity: radius O(S * N * (log N + neighbours)); grid O(N * window).
#pragma once

#include <vector>

#include "sylva/core/point_cloud.hpp"
#include "sylva/features/geometry.hpp"

namespace sylva::features {

std::vector<EigenFeatureSet> computeEigenFeaturesReference(const PointCloud& cloud,
                                                           const std::vector<float>& radii,
                                                           int minPoints = 3,
                                                           const GeometryOptions& options = {});

EigenFeatureSet computeGridFeaturesReference(const PointCloud& cloud, const GridWindow& window,
                                             const GeometryOptions& options = {});

// Agreement of two feature sets of the same cloud (sylva vs reference). Eigenvalue differences are
// measured relative to the reference's lambda0 of that point (the scale every eigenvalue error of a
// 3x3 solve is proportional to), and also relative to each eigenvalue itself where that eigenvalue
// exceeds 1e-3 * lambda0 (below that a relative error says nothing about the features).
struct FeatureAgreement {
  std::size_t points = 0;
  std::size_t compared = 0;              // points finite in both
  std::size_t nanMismatch = 0;           // NaN in exactly one of the two
  std::size_t countMismatch = 0;         // different neighbour counts
  double maxEigenDiffOfLambda0 = 0.0;    // max_k |dl_k| / l0_ref
  double maxEigenRelative = 0.0;         // max_k |dl_k| / l_k,ref over l_k,ref > 1e-3 l0_ref
  double maxNormalisedDiff = 0.0;        // linearity / planarity / scattering, absolute
  bool countersEqual = false;            // invalid, insufficient, degenerate all equal
};
FeatureAgreement compareFeatures(const EigenFeatureSet& ours, const EigenFeatureSet& reference);

}  // namespace sylva::features
