// Textbook reference versions of the radius and grid-window eigen-features (nanoflann KD-tree per
// radius, two-pass Eigen covariance, iterative SelfAdjointEigenSolver). Contract:
// include/sylva/features/geometry_reference.hpp.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "geometry_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/point_index.hpp"
#include "sylva/features/geometry_reference.hpp"

namespace sylva::features {
namespace {

constexpr float kReferenceNaN = std::numeric_limits<float>::quiet_NaN();

// Features of the points idx[0..m) of `valid` coordinates: two-pass covariance, iterative solver.
// Same conventions as eigenFeaturesFromCovariance (sign rule z, y, x; clamp at 0).
detail::PointStatus storeReference(EigenFeatureSet& out, std::size_t i, const PointCloud& c,
                                   const std::uint32_t* idx, std::size_t m, int minPoints) {
  if (m < static_cast<std::size_t>(std::max(3, minPoints))) {
    out.set(i, eigenFeaturesFromCovariance(Eigen::Matrix3d::Zero(), 0), static_cast<int>(m));
    return detail::kInsufficient;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t a = 0; a < m; ++a) mean += Eigen::Vector3d(c.x[idx[a]], c.y[idx[a]], c.z[idx[a]]);
  mean /= double(m);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t a = 0; a < m; ++a) {
    const Eigen::Vector3d d = Eigen::Vector3d(c.x[idx[a]], c.y[idx[a]], c.z[idx[a]]) - mean;
    cov += d * d.transpose();
  }
  cov /= double(m);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  double l[3];
  Eigen::Matrix3d v;
  for (int k = 0; k < 3; ++k) {
    l[k] = std::max(0.0, es.eigenvalues()[2 - k]);
    v.col(k) = es.eigenvectors().col(2 - k);
    const double s = v(2, k) != 0.0 ? v(2, k) : (v(1, k) != 0.0 ? v(1, k) : v(0, k));
    if (s < 0.0) v.col(k) = -v.col(k);
  }
  PointEigenFeatures f;
  f.lambda0 = static_cast<float>(l[0]);
  f.lambda1 = static_cast<float>(l[1]);
  f.lambda2 = static_cast<float>(l[2]);
  f.scatter = static_cast<float>(l[2]);
  f.linear = static_cast<float>(l[0] - l[1]);
  f.surface = static_cast<float>(l[1] - l[2]);
  const bool degenerate = !(l[0] > 0.0);
  f.linearity = degenerate ? kReferenceNaN : static_cast<float>((l[0] - l[1]) / l[0]);
  f.planarity = degenerate ? kReferenceNaN : static_cast<float>((l[1] - l[2]) / l[0]);
  f.scattering = degenerate ? kReferenceNaN : static_cast<float>(l[2] / l[0]);
  f.normal = v.col(2).cast<float>();
  f.direction = v.col(0).cast<float>();
  f.verticality = static_cast<float>(1.0 - std::abs(v(2, 2)));
  f.directionZ = static_cast<float>(std::abs(v(2, 0)));
  out.set(i, f, static_cast<int>(m));
  return degenerate ? detail::kDegenerate : detail::kOk;
}

}  // namespace

std::vector<EigenFeatureSet> computeEigenFeaturesReference(const PointCloud& cloud,
                                                           const std::vector<float>& radii,
                                                           int minPoints,
                                                           const GeometryOptions& options) {
  cloud.validate();
  if (radii.empty()) throw Error("reference.radii", "needs at least one radius");
  for (float r : radii) Radius{r, minPoints}.validate();
  const std::size_t n = cloud.size();
  const auto usable = detail::usablePoints(cloud);
  // The tree holds only usable points (invalid ones are nobody's neighbour).
  PointCloud pts;
  std::vector<std::uint32_t> original;
  for (std::size_t i = 0; i < n; ++i)
    if (usable[i]) {
      pts.push(cloud.x[i], cloud.y[i], cloud.z[i]);
      original.push_back(static_cast<std::uint32_t>(i));
    }
  const PointIndex tree(pts);

  std::vector<EigenFeatureSet> result(radii.size());
  for (std::size_t s = 0; s < radii.size(); ++s) {
    EigenFeatureSet& out = result[s];
    out.resize(n, options.withVectors);
    std::vector<std::uint8_t> status(n, detail::kInvalid);
    const float r2 = radii[s] * radii[s];  // within() is inclusive
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, original.size(), 256), [&](const auto& range) {
      std::vector<std::pair<std::uint32_t, float>> hits;
      std::vector<std::uint32_t> idx;
      for (std::size_t q = range.begin(); q != range.end(); ++q) {
        const float query[3] = {pts.x[q], pts.y[q], pts.z[q]};
        tree.within(query, r2, hits);
        idx.clear();
        for (const auto& h : hits) idx.push_back(h.first);
        status[original[q]] = storeReference(out, original[q], pts, idx.data(), idx.size(), minPoints);
      }
    });
    for (std::size_t i = 0; i < n; ++i)
      if (!usable[i]) detail::storeInvalid(out, i);
    detail::tallyStatus(out, status);
  }
  return result;
}

EigenFeatureSet computeGridFeaturesReference(const PointCloud& cloud, const GridWindow& w,
                                             const GeometryOptions& options) {
  cloud.validate();
  w.validate();
  if (!cloud.grid.organised())
    throw Error("gridWindow", "needs an organised cloud (grid rows x cols), got an unorganised one");
  const int rows = cloud.grid.rows, cols = cloud.grid.cols;
  if (w.wrapCols && 2 * w.halfCols + 1 > cols)
    throw Error("gridWindow.halfCols", "a wrapping window wider than the scan");
  const auto usable = detail::usablePoints(cloud);
  EigenFeatureSet out;
  out.resize(cloud.size(), options.withVectors);
  std::vector<std::uint8_t> status(cloud.size(), detail::kInvalid);
  const float maxD2 = w.maxDistance * w.maxDistance;
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 1), [&](const auto& range) {
    std::vector<std::uint32_t> idx;
    for (int r = range.begin(); r != range.end(); ++r)
      for (int c = 0; c < cols; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * cols + c;
        if (!usable[i]) {
          detail::storeInvalid(out, i);
          continue;
        }
        idx.clear();
        for (int rr = std::max(0, r - w.halfRows); rr <= std::min(rows - 1, r + w.halfRows); ++rr)
          for (int d = -w.halfCols; d <= w.halfCols; ++d) {
            int cc = c + d;
            if (w.wrapCols) cc = (cc % cols + cols) % cols;
            if (cc < 0 || cc >= cols) continue;
            const std::size_t j = static_cast<std::size_t>(rr) * cols + cc;
            if (!usable[j]) continue;
            if (w.maxDistance > 0.0f) {
              const float dx = cloud.x[j] - cloud.x[i], dy = cloud.y[j] - cloud.y[i],
                          dz = cloud.z[j] - cloud.z[i];
              if (dx * dx + dy * dy + dz * dz > maxD2) continue;
            }
            idx.push_back(static_cast<std::uint32_t>(j));
          }
        status[i] = storeReference(out, i, cloud, idx.data(), idx.size(), 3);
      }
  });
  detail::tallyStatus(out, status);
  return out;
}

FeatureAgreement compareFeatures(const EigenFeatureSet& ours, const EigenFeatureSet& ref) {
  if (ours.size() != ref.size())
    throw Error("compareFeatures", "feature sets of different sizes");
  FeatureAgreement a;
  a.points = ref.size();
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (ours.neighbours[i] != ref.neighbours[i]) ++a.countMismatch;
    const bool fo = std::isfinite(ours.lambda0[i]), fr = std::isfinite(ref.lambda0[i]);
    if (fo != fr) ++a.nanMismatch;
    if (!fo || !fr) continue;
    ++a.compared;
    const double l0 = ref.lambda0[i];
    const double lo[3] = {ours.lambda0[i], ours.lambda1[i], ours.lambda2[i]};
    const double lr[3] = {ref.lambda0[i], ref.lambda1[i], ref.lambda2[i]};
    for (int k = 0; k < 3; ++k) {
      const double d = std::abs(lo[k] - lr[k]);
      if (l0 > 0.0) a.maxEigenDiffOfLambda0 = std::max(a.maxEigenDiffOfLambda0, d / l0);
      if (lr[k] > 1e-3 * l0 && lr[k] > 0.0) a.maxEigenRelative = std::max(a.maxEigenRelative, d / lr[k]);
    }
    if (std::isfinite(ref.linearity[i]) && std::isfinite(ours.linearity[i]))
      a.maxNormalisedDiff = std::max({a.maxNormalisedDiff, double(std::abs(ours.linearity[i] - ref.linearity[i])),
                                      double(std::abs(ours.planarity[i] - ref.planarity[i])),
                                      double(std::abs(ours.scattering[i] - ref.scattering[i]))});
  }
  a.countersEqual = ours.invalid == ref.invalid && ours.insufficient == ref.insufficient &&
                    ours.degenerate == ref.degenerate;
  return a;
}

}  // namespace sylva::features
