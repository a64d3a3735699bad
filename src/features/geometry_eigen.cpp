// Closed-form 3x3 eigen-solver, per-point eigen-features, neighbourhood validation and the
// computeEigenFeatures dispatcher. Conventions: include/sylva/features/geometry.hpp
// (lambda0 >= lambda1 >= lambda2, raw eigenvalues; Lalonde saliencies).
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "geometry_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/features/geometry.hpp"

namespace sylva::features {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A deterministic sign so that identical inputs give identical vectors and tests can compare
// vectors directly: the largest-|component| rule is unstable at ties, so use z, then y, then x.
void normaliseSign(Eigen::Ref<Eigen::Vector3d> v) {
  const double s = v.z() != 0.0 ? v.z() : (v.y() != 0.0 ? v.y() : v.x());
  if (s < 0.0) v = -v;
}

PointEigenFeatures nanFeatures() {
  PointEigenFeatures f;
  f.lambda0 = f.lambda1 = f.lambda2 = kNaN;
  f.scatter = f.linear = f.surface = kNaN;
  f.linearity = f.planarity = f.scattering = kNaN;
  f.verticality = f.directionZ = kNaN;
  f.normal = Eigen::Vector3f::Constant(kNaN);
  f.direction = Eigen::Vector3f::Constant(kNaN);
  return f;
}

}  // namespace

SymmetricEigen3 eigenSymmetric3(const Eigen::Matrix3d& cov) {
  // computeDirect scales the matrix by its largest coefficient internally and solves the
  // characteristic cubic by the trigonometric method; eigenvalues come back ascending.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  SymmetricEigen3 r;
  for (int i = 0; i < 3; ++i) {
    // Rounding can leave a PSD matrix's zero eigenvalue slightly negative; a covariance has none.
    r.values[i] = std::max(0.0, es.eigenvalues()[2 - i]);
    r.vectors.col(i) = es.eigenvectors().col(2 - i);
    normaliseSign(r.vectors.col(i));
  }
  return r;
}

PointEigenFeatures eigenFeaturesFromCovariance(const Eigen::Matrix3d& cov, int n, int minPoints) {
  if (n < std::max(3, minPoints) || !cov.allFinite()) return nanFeatures();
  const SymmetricEigen3 e = eigenSymmetric3(cov);
  const double l0 = e.values[0], l1 = e.values[1], l2 = e.values[2];
  PointEigenFeatures f;
  f.lambda0 = static_cast<float>(l0);
  f.lambda1 = static_cast<float>(l1);
  f.lambda2 = static_cast<float>(l2);
  f.scatter = static_cast<float>(l2);
  f.linear = static_cast<float>(l0 - l1);
  f.surface = static_cast<float>(l1 - l2);
  if (l0 > 0.0) {
    const double inv = 1.0 / l0;
    f.linearity = static_cast<float>((l0 - l1) * inv);
    f.planarity = static_cast<float>((l1 - l2) * inv);
    f.scattering = static_cast<float>(l2 * inv);
  } else {
    f.linearity = f.planarity = f.scattering = kNaN;
  }
  f.normal = e.vectors.col(2).cast<float>();
  f.direction = e.vectors.col(0).cast<float>();
  f.verticality = static_cast<float>(1.0 - std::abs(e.vectors(2, 2)));
  f.directionZ = static_cast<float>(std::abs(e.vectors(2, 0)));
  return f;
}

PointEigenFeatures eigenFeaturesOfPoints(const float* x, const float* y, const float* z,
                                         std::size_t n) {
  if (n == 0) return nanFeatures();
  detail::Moments m;
  for (std::size_t i = 0; i < n; ++i) m.add(double(x[i]) - x[0], double(y[i]) - y[0], double(z[i]) - z[0]);
  return eigenFeaturesFromCovariance(m.covariance(), static_cast<int>(n));
}

// ---- neighbourhood validation ---------------------------------------------------------------
void Knn::validate() const {
  if (k < 1) throw Error("knn.k", "must be at least 1, got " + std::to_string(k));
}
void Radius::validate() const {
  if (!(r > 0.0f) || !std::isfinite(r))
    throw Error("radius.r", "must be a positive finite distance in metres");
  if (minPoints < 1) throw Error("radius.minPoints", "must be at least 1");
}
void LalondeSupport::validate() const {
  if (!(r > 0.0f) || !std::isfinite(r))
    throw Error("lalondeSupport.r", "must be a positive finite distance in metres");
}
void GridWindow::validate() const {
  if (halfRows < 0) throw Error("gridWindow.halfRows", "must be >= 0");
  if (halfCols < 0) throw Error("gridWindow.halfCols", "must be >= 0");
  if (!std::isfinite(maxDistance)) throw Error("gridWindow.maxDistance", "must be finite");
}
void SameSegment::validate(std::size_t points) const {
  if (segmentOfPoint.size() != points)
    throw Error("sameSegment.segmentOfPoint", "has " + std::to_string(segmentOfPoint.size()) +
                                                  " ids for " + std::to_string(points) + " points");
  std::visit([](const auto& b) { b.validate(); }, base);
}

SameSegment SameSegment::fromSegmentation(const Segmentation& seg, const GridShape& grid,
                                          BaseNeighbourhood base) {
  if (!grid.organised()) throw Error("sameSegment", "segmentation needs an organised cloud");
  if (seg.labels.type() != CV_32SC1 || seg.labels.rows != grid.rows || seg.labels.cols != grid.cols)
    throw Error("sameSegment", "segmentation labels must be CV_32SC1 of the grid size " +
                                   std::to_string(grid.rows) + "x" + std::to_string(grid.cols));
  SameSegment s;
  s.base = base;
  s.segmentOfPoint.resize(static_cast<std::size_t>(grid.rows) * grid.cols);
  for (int r = 0; r < grid.rows; ++r) {
    const int* row = seg.labels.ptr<int>(r);
    std::copy(row, row + grid.cols, s.segmentOfPoint.begin() + static_cast<std::ptrdiff_t>(r) * grid.cols);
  }
  return s;
}

// ---- result storage --------------------------------------------------------------------------
void EigenFeatureSet::resize(std::size_t n, bool withVectors) {
  for (auto* v : {&lambda0, &lambda1, &lambda2, &scatter, &linear, &surface, &linearity,
                  &planarity, &scattering, &verticality, &directionZ})
    v->assign(n, kNaN);
  normal.assign(withVectors ? 3 * n : 0, kNaN);
  direction.assign(withVectors ? 3 * n : 0, kNaN);
  neighbours.assign(n, 0);
  invalid = insufficient = degenerate = 0;
}

void EigenFeatureSet::set(std::size_t i, const PointEigenFeatures& f, int neighbourCount) {
  lambda0[i] = f.lambda0;
  lambda1[i] = f.lambda1;
  lambda2[i] = f.lambda2;
  scatter[i] = f.scatter;
  linear[i] = f.linear;
  surface[i] = f.surface;
  linearity[i] = f.linearity;
  planarity[i] = f.planarity;
  scattering[i] = f.scattering;
  verticality[i] = f.verticality;
  directionZ[i] = f.directionZ;
  if (!normal.empty()) {
    for (int c = 0; c < 3; ++c) {
      normal[3 * i + c] = f.normal[c];
      direction[3 * i + c] = f.direction[c];
    }
  }
  neighbours[i] = neighbourCount;
}

PointEigenFeatures EigenFeatureSet::get(std::size_t i) const {
  PointEigenFeatures f = nanFeatures();
  f.lambda0 = lambda0[i];
  f.lambda1 = lambda1[i];
  f.lambda2 = lambda2[i];
  f.scatter = scatter[i];
  f.linear = linear[i];
  f.surface = surface[i];
  f.linearity = linearity[i];
  f.planarity = planarity[i];
  f.scattering = scattering[i];
  f.verticality = verticality[i];
  f.directionZ = directionZ[i];
  if (!normal.empty()) {
    f.normal = Eigen::Vector3f(normal[3 * i], normal[3 * i + 1], normal[3 * i + 2]);
    f.direction = Eigen::Vector3f(direction[3 * i], direction[3 * i + 1], direction[3 * i + 2]);
  }
  return f;
}

namespace detail {

std::vector<std::uint8_t> usablePoints(const PointCloud& cloud) {
  const std::size_t n = cloud.size();
  std::vector<std::uint8_t> u(n);
  for (std::size_t i = 0; i < n; ++i)
    u[i] = cloud.isValid(i) && finitePoint(cloud.x[i], cloud.y[i], cloud.z[i]) ? 1 : 0;
  return u;
}

PointStatus storeFromMoments(EigenFeatureSet& out, std::size_t i, const Moments& m, int minPoints) {
  const int n = static_cast<int>(m.n);
  if (n < std::max(3, minPoints)) {
    out.set(i, nanFeatures(), n);
    return kInsufficient;
  }
  const PointEigenFeatures f = eigenFeaturesFromCovariance(m.covariance(), n, minPoints);
  out.set(i, f, n);
  return std::isnan(f.linearity) ? kDegenerate : kOk;
}

void storeInvalid(EigenFeatureSet& out, std::size_t i) { out.set(i, nanFeatures(), 0); }

void tallyStatus(EigenFeatureSet& out, const std::vector<std::uint8_t>& status) {
  out.invalid = out.insufficient = out.degenerate = 0;
  for (std::uint8_t s : status) {
    out.invalid += s == kInvalid;
    out.insufficient += s == kInsufficient;
    out.degenerate += s == kDegenerate;
  }
}

}  // namespace detail

// ---- dispatcher ------------------------------------------------------------------------------
namespace {

EigenFeatureSet runBase(const PointCloud& cloud, const BaseNeighbourhood& base,
                        const std::vector<std::int32_t>& segment, const GeometryOptions& opt) {
  const auto usable = detail::usablePoints(cloud);
  EigenFeatureSet out;
  out.resize(cloud.size(), opt.withVectors);
  std::vector<std::uint8_t> status(cloud.size(), detail::kOk);
  std::visit(
      [&](const auto& nb) {
        using T = std::decay_t<decltype(nb)>;
        nb.validate();
        if constexpr (std::is_same_v<T, Knn>) {
          detail::knnFeatures(cloud, usable, nb.k, segment, out, status);
        } else if constexpr (std::is_same_v<T, GridWindow>) {
          if (!cloud.grid.organised())
            throw Error("gridWindow", "needs an organised cloud (grid rows x cols), got an unorganised one");
          detail::gridFeatures(cloud, usable, nb, segment, out, status);
        } else {
          float r;
          int minPoints = 3;
          if constexpr (std::is_same_v<T, Radius>) {
            r = nb.r;
            minPoints = nb.minPoints;
          } else {
            r = nb.r;
          }
          std::vector<EigenFeatureSet*> outs{&out};
          detail::radiusFeatures(cloud, usable, {r}, minPoints, segment, outs, status, opt.portableKernel);
        }
      },
      base);
  detail::tallyStatus(out, status);
  return out;
}

}  // namespace

EigenFeatureSet computeEigenFeatures(const PointCloud& cloud, const Neighbourhood& nb,
                                     const GeometryOptions& options) {
  cloud.validate();
  return std::visit(
      [&](const auto& n) -> EigenFeatureSet {
        using T = std::decay_t<decltype(n)>;
        if constexpr (std::is_same_v<T, SameSegment>) {
          n.validate(cloud.size());
          return runBase(cloud, n.base, n.segmentOfPoint, options);
        } else {
          return runBase(cloud, BaseNeighbourhood{n}, {}, options);
        }
      },
      nb);
}

std::vector<EigenFeatureSet> computeEigenFeaturesMultiScale(const PointCloud& cloud,
                                                            const std::vector<float>& radii,
                                                            int minPoints,
                                                            const GeometryOptions& options) {
  cloud.validate();
  if (radii.empty()) throw Error("multiScale.radii", "needs at least one radius");
  if (radii.size() > 16) throw Error("multiScale.radii", "at most 16 radii per call");
  for (float r : radii) Radius{r, minPoints}.validate();
  // Process ascending (the bucketing needs it), hand results back in the caller's order.
  std::vector<std::size_t> order(radii.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return radii[a] < radii[b]; });
  std::vector<float> ascending;
  for (std::size_t i : order) ascending.push_back(radii[i]);

  const auto usable = detail::usablePoints(cloud);
  std::vector<EigenFeatureSet> result(radii.size());
  std::vector<EigenFeatureSet*> outs;
  for (std::size_t i : order) {
    result[i].resize(cloud.size(), options.withVectors);
    outs.push_back(&result[i]);
  }
  std::vector<std::uint8_t> status(radii.size() * cloud.size(), detail::kOk);
  detail::radiusFeatures(cloud, usable, ascending, minPoints, {}, outs, status, options.portableKernel);
  const std::size_t n = cloud.size();
  for (std::size_t s = 0; s < outs.size(); ++s)
    detail::tallyStatus(*outs[s], std::vector<std::uint8_t>(status.begin() + static_cast<std::ptrdiff_t>(s * n),
                                                            status.begin() + static_cast<std::ptrdiff_t>((s + 1) * n)));
  return result;
}

}  // namespace sylva::features
