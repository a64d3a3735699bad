// Covariance eigen-features of lidar points (dissertation §4.3, §8.2.2.2; Lalonde et al. 2006).
//
// Contract
// - Input: a sylva::PointCloud in metres. Points with valid[i] == 0 or a non-finite coordinate are
//   "invalid": they are never anyone's neighbour and their features are NaN (counted in
//   EigenFeatureSet::invalid).
// - Covariance (eq. 8.4): Cov = 1/M sum (p - mean)(p - mean)^T over the M neighbours of a point,
//   the point itself included (population normalisation 1/M, not 1/(M-1)). Sums are accumulated
//   in double precision, centred on a point near the query (the query itself, or for radius
//   queries the first point of its voxel cell), so far-from-origin clouds lose no accuracy.
// - Eigenvalues: lambda0 >= lambda1 >= lambda2 >= 0, the RAW eigenvalues of Cov (units m^2), not
//   their square roots. e0, e1, e2 are the matching unit eigenvectors (sign: z >= 0, then y >= 0,
//   then x >= 0, so results are reproducible). The 3x3 solver is closed form (eigenSymmetric3).
// - Saliencies (Lalonde et al. 2006, not the dissertation's text, see docs/methods.md):
//     scatter = lambda2,  linear = lambda0 - lambda1,  surface = lambda1 - lambda2   (m^2)
//   §8.2.2.2 writes S_scatter = lambda0, which is large for lines and planes too; we follow the
//   cited paper (point-ness = smallest eigenvalue).
// - Normalised (dimensionless, sum to 1): linearity = (l0 - l1)/l0, planarity = (l1 - l2)/l0,
//   scattering = l2/l0. NaN when l0 == 0 (all neighbours coincide; counted in `degenerate`).
// - verticality = 1 - |e2.z| (normal = e2): 0 for flat ground, 1 for walls and for vertical
//   poles (whose e2 is horizontal). directionZ = |e0.z| (principal direction): 1 for vertical
//   poles/trunks, 0 for horizontal wires — use it for linear structures, where e2 is not defined
//   up to a rotation about e0 and so verticality of a horizontal wire is arbitrary.
// - Fewer than max(3, minPoints) neighbours: every feature NaN, neighbour count kept, the point
//   counted in EigenFeatureSet::insufficient.
// - Neighbourhoods are small value types (Knn, Radius, LalondeSupport, GridWindow, SameSegment).
//   Radius-type queries use a voxel grid (cell = radius), exact (not approximate) and inclusive
//   (|p - q|^2 <= r^2 computed in float as dx*dx + dy*dy + dz*dz). Knn uses a nanoflann KD-tree;
//   ties at the k-th distance are broken by nanoflann's order.
//   The radius inner loop has an AVX2 + FMA version chosen at run time (same float distances, so
//   the same neighbour sets as the portable loop; GeometryOptions::portableKernel forces the latter).
//   sylva/features/geometry_reference.hpp holds the straightforward nanoflann + Eigen versions.
// - Threads: TBB over blocks of points; every point's result is computed by one deterministic
//   sequence of operations, so results are bit-identical for any thread count.
// - Complexity: radius queries O(N * density * r^3); multi-scale costs one query at the largest
//   radius (smaller scales reuse it). Grid windows O(N) (running sums) when no 3D distance limit
//   is set, O(N * window) otherwise.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <variant>
#include <vector>

#include "sylva/core/point_cloud.hpp"
#include "sylva/core/segmentation.hpp"

namespace sylva::features {

// ---- closed-form 3x3 symmetric eigen-decomposition ------------------------------------------
struct SymmetricEigen3 {
  Eigen::Vector3d values;   // lambda0 >= lambda1 >= lambda2 (raw eigenvalues)
  Eigen::Matrix3d vectors;  // column i = unit eigenvector of values[i], sign-normalised
};
// Analytic solve (Eigen's SelfAdjointEigenSolver::computeDirect: trigonometric solution of the
// characteristic cubic on the scaled matrix). Eigenvalues agree with the iterative QR solver to
// 1e-8 of lambda0 (the worst case is a near-double pair; tested in geometry_eigen_test.cpp).
SymmetricEigen3 eigenSymmetric3(const Eigen::Matrix3d& cov);

// ---- per-point features ----------------------------------------------------------------------
// All fields described in the header comment. Vectors: e2 (normal) and e0 (principal direction).
struct PointEigenFeatures {
  float lambda0, lambda1, lambda2;  // raw eigenvalues, m^2, lambda0 >= lambda1 >= lambda2
  float scatter, linear, surface;   // Lalonde saliencies: l2, l0 - l1, l1 - l2
  float linearity, planarity, scattering;
  float verticality;  // 1 - |e2.z|
  float directionZ;   // |e0.z|
  Eigen::Vector3f normal, direction;
};
// Features from a covariance matrix of n points. n < minPoints (or < 3) gives all-NaN.
PointEigenFeatures eigenFeaturesFromCovariance(const Eigen::Matrix3d& cov, int n,
                                               int minPoints = 3);
// Features of an explicit point set (population covariance of the n points).
PointEigenFeatures eigenFeaturesOfPoints(const float* x, const float* y, const float* z,
                                         std::size_t n);

// ---- neighbourhoods --------------------------------------------------------------------------
// k nearest valid points, the query point itself included (so Knn{10} = the point + 9 others).
struct Knn {
  int k = 10;
  void validate() const;  // k >= 1
};
// Every valid point within r metres (inclusive), the query included; fewer than
// max(3, minPoints) neighbours gives NaN.
struct Radius {
  float r = 0.5f;
  int minPoints = 3;
  void validate() const;  // r > 0 finite, minPoints >= 1
};
// Lalonde et al. 2006's fixed support volume: the sphere of fixed radius r (metres) centred on
// the point, every valid point inside counts (no subsampling, no minimum beyond 3). Equivalent to
// Radius{r, 3}; kept as its own type so the baseline states what it uses. 0.4 m default is our
// choice for Oakland-density data (see docs/methods.md; the dissertation's "10 cm cube" is the
// voxel size of Lalonde's data structure, not the support size).
struct LalondeSupport {
  float r = 0.4f;
  void validate() const;
};
// Organised scans only (cloud.grid set): the valid pixels of the (2*halfRows+1) x (2*halfCols+1)
// window around the point's (ring, column) cell, the point included. maxDistance > 0 keeps only
// those within that 3D distance of the point (removes depth-jump "edge effect" neighbours).
// wrapCols joins column cols-1 to column 0 (360-degree spinning scanners).
struct GridWindow {
  int halfRows = 1;
  int halfCols = 2;
  float maxDistance = 0.0f;  // <= 0: no 3D distance limit (running-sum fast path)
  bool wrapCols = false;
  void validate() const;  // halfRows, halfCols >= 0, maxDistance finite
};
using BaseNeighbourhood = std::variant<Knn, Radius, LalondeSupport, GridWindow>;
// The dissertation's "conditional" local point statistics (§8.2.2.2): the base neighbourhood's
// neighbours, keeping only those in the same graph segment as the query point. A point with
// segment id < 0 belongs to no segment and gets NaN (counted as insufficient). For Knn the k
// nearest of the whole cloud are found first and then filtered (so <= k remain).
struct SameSegment {
  std::vector<std::int32_t> segmentOfPoint;  // one id per point
  BaseNeighbourhood base = GridWindow{};
  // Per-point ids of an organised cloud from a Segmentation of its rows x cols range image:
  // point i <- labels(i / cols, i % cols). Throws when the label image size differs from grid.
  static SameSegment fromSegmentation(const Segmentation& seg, const GridShape& grid,
                                      BaseNeighbourhood base);
  void validate(std::size_t points) const;
};
using Neighbourhood = std::variant<Knn, Radius, LalondeSupport, GridWindow, SameSegment>;

// ---- results ---------------------------------------------------------------------------------
// Structure of arrays, one entry per input point in input order.
struct EigenFeatureSet {
  std::vector<float> lambda0, lambda1, lambda2;
  std::vector<float> scatter, linear, surface;
  std::vector<float> linearity, planarity, scattering;
  std::vector<float> verticality, directionZ;
  std::vector<float> normal;     // 3 floats per point (e2), empty unless withVectors
  std::vector<float> direction;  // 3 floats per point (e0), empty unless withVectors
  std::vector<std::int32_t> neighbours;  // neighbour count used (query included)
  std::size_t invalid = 0;       // invalid input points (NaN features)
  std::size_t insufficient = 0;  // valid points with too few neighbours (NaN features)
  std::size_t degenerate = 0;    // lambda0 == 0: normalised features NaN

  std::size_t size() const noexcept { return lambda0.size(); }
  void resize(std::size_t n, bool withVectors);
  void set(std::size_t i, const PointEigenFeatures& f, int neighbourCount);
  PointEigenFeatures get(std::size_t i) const;  // normal/direction NaN when not stored
};

struct GeometryOptions {
  bool withVectors = true;  // store normal and principal direction (6 floats per point)
  // Radius-type neighbourhoods pick an AVX2 + FMA inner loop at run time when the CPU has it;
  // true forces the portable scalar loop (tests compare the two; same neighbour sets).
  bool portableKernel = false;
};

// Features of every point with one neighbourhood. Throws sylva::Error on an invalid
// neighbourhood, a GridWindow on an unorganised cloud, or a malformed cloud.
EigenFeatureSet computeEigenFeatures(const PointCloud& cloud, const Neighbourhood& nb,
                                     const GeometryOptions& options = {});

// Several radii in one pass: one voxel-grid candidate scan at the largest radius per point; the
// squared distances computed once are thresholded for every smaller radius (smaller spheres are
// subsets of larger ones), each scale summing its own moments. Result s equals computeEigenFeatures(cloud,
// Radius{radii[s], minPoints}) up to double rounding (summation order). radii need not be sorted;
// results follow the given order. 1 to 16 radii.
std::vector<EigenFeatureSet> computeEigenFeaturesMultiScale(const PointCloud& cloud,
                                                            const std::vector<float>& radii,
                                                            int minPoints = 3,
                                                            const GeometryOptions& options = {});

// Neighbour indices of every valid point within r (inclusive, query included), sorted
// ascending, via the same voxel grid the features use. For tests and for callers that need the
// sets themselves. O(N * neighbours) memory.
std::vector<std::vector<std::uint32_t>> radiusNeighbours(const PointCloud& cloud, float r);

}  // namespace sylva::features
