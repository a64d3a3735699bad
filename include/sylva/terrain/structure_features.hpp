// Per-point features of the structure classifier (dissertation ch. 8): segments, multi-scale
// covariance eigen-features, the "conditional" (same-segment) local point statistics, segment
// shape statistics, height above the local ground and, for organised scans, NDVIER.
//
// Contract
// - Input: a sylva::PointCloud in metres, z up. Unusable points (valid == 0, a non-finite
//   coordinate, or exactly (0, 0, 0) — the "no return" record of Ouster / KITTI files) get NaN
//   features and segment -1; every other point gets a row. Rows follow the input order.
// - Segments (§8.2.1, Felzenszwalb-Huttenlocher):
//     organised clouds: the range image (rows x cols of the grid, metres) with
//       segmentation::segmentRangeImage, edge weight |r_i - r_j| (eq. 8.1), 8-connectivity,
//       azimuth wrap; k = 1.5 m x vertices (the text's c = 150 read with ranges in centimetres),
//       minSize = 100 (§8.2.1).
//     unorganised clouds (Oakland): a symmetric k-NN graph (knn = 8 neighbours per point) with
//       weight w = |p_i - p_j| + featureWeight * (|d linearity| + |d planarity| + |d scattering| +
//       |d verticality|) / 4 at the first radius, segmented with segmentation::segmentGraph
//       (k = graphK, minSize). The feature term plays the role of the range jump: a trunk standing
//       on the ground touches it at lidar spacing, so distance alone would merge them.
// - Columns (names from structureFeatureNames()), all dimensionless unless noted:
//     per radius r in `radii` (computeEigenFeaturesMultiScale, one pass):
//       lin_r, plan_r, scat_r, vert_r, dirz_r  (linearity, planarity, scattering, verticality,
//       |e0.z|), logn_r = log10(neighbour count)
//     cond_lin, cond_plan, cond_scat, cond_vert, cond_dirz: the same over SameSegment{Radius
//       {conditionalRadius}} (§8.2.2.2: neighbours restricted to the point's segment)
//     seg_lin, seg_plan, seg_scat, seg_vert, seg_dirz: eigen-features of the whole segment's
//       covariance; seg_logsize = log10(points); seg_zext (m): z extent; seg_ext (m): sqrt(lambda0);
//       seg_height (m): mean height above ground of the segment
//     height (m): z minus the local ground (below)
//     col_below, col_above, col_ext: vertical context in the point's 0.5 m xy column, cut into
//       0.25 m slabs of height above ground: the occupied share of the slabs between the ground
//       slab and the point's (1 for poles, trunks and walls, ~0 for wires), of the 8 slabs above
//       the point, and the column's z extent (m)
//     ndvier, seg_ndvier: eq. 8.3 per point and its segment mean (only with `ndvier`, organised)
// - Organised-grid mode (neighbourhood = Grid; organised clouds only, else sylva::Error
//   "features.neighbourhood"): the dissertation's depth-image-native form (§8.2.2, Fig. 8.4).
//   Segments as for organised clouds above. Columns:
//     per window w = (2 halfRows + 1) x (2 halfCols + 1) in `windows` (rings x columns, azimuth
//       wrap; features::GridWindow, running sums, O(1) per point):
//       lin_wRxC, plan_wRxC, scat_wRxC, vert_wRxC, dirz_wRxC, logn_wRxC (valid pixels in the window)
//     cond_lin .. cond_dirz: SameSegment{GridWindow{conditionalWindow}} — the M pixels of the
//       window around the point that lie in its range-image segment (Fig. 8.4)
//     seg_*, height, col_below, col_above, col_ext: as above
//     range (m): distance from the sensor (the window's metric size grows with it)
//     ndvier, seg_ndvier: as above (with `ndvier`)
//   Optional groups (flags above): logn_r only with neighbourCounts; seg_* only with
//   segmentShape; with contextRadii, per context radius R: clin_R, cplan_R, cscat_R, cvert_R,
//   cdirz_R (eigen-features over the contextVoxel centroids); with heightContext: top (m) = the
//   highest z in the (2 groundWindow + 1)^2 ground cells around the point minus z, rel_height =
//   height / (height + top) in [0, 1] (the point's place in its local vertical extent).
//   Column order: per-radius groups, cond_*, seg_*, height, col_*, context, height context, ndvier.
// - Voxels (voxelSize > 0, unorganised): cubes aligned to multiples of voxelSize; a voxel's
//   representative is the mean of its usable points; voxels are numbered in order of their first
//   point, so results are deterministic. Every feature (height included) is that of the voxel's
//   centroid; segments are segments of voxels (segment[i] = the segment of point i's voxel) and
//   graphMinSize counts voxels. Complexity then O(voxels * voxel density * r_max^3).
// - Local ground: the xy plane is cut into square cells of `groundCell` metres; a cell's floor is
//   the lowest z among its points; the ground under a point is the lowest floor in the
//   (2 groundWindow + 1)^2 cells around its cell (so a cell fully covered by a canopy or a facade
//   borrows the floor of its neighbours). height = z - ground >= 0.
// - Determinism: identical for any thread count (features/geometry.hpp guarantees it for the
//   eigen-features; the rest is serial or per-point independent).
// - Complexity: the multi-scale radius query dominates, O(N * density * r_max^3).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/param_table.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/core/stage_timings.hpp"

namespace sylva::terrain {

struct CloudSegmentationParams {
  // organised (range image)
  double rangeK = 1.5;   // metres x vertices (= the text's c = 150 with ranges in cm)
  int rangeMinSize = 100;
  // unorganised (k-NN graph)
  int knn = 8;
  double graphK = 1.0;         // metres x vertices
  int graphMinSize = 100;
  double featureWeight = 0.5;  // metres per unit of mean absolute feature difference
  // Throws sylva::Error("<prefix>.<field>", ...).
  void validate(const std::string& prefix = "segmentation") const;
  static const ParamTable<CloudSegmentationParams>& table();
};

// Where the per-point eigen-features and the conditional statistics take their neighbours.
enum class StructureNeighbourhood { Radius, Grid };
const char* toString(StructureNeighbourhood n) noexcept;              // "radius" | "grid"
StructureNeighbourhood parseStructureNeighbourhood(const std::string& text);  // throws sylva::Error

// A grid window of (2 halfRows + 1) x (2 halfCols + 1) pixels (rings x columns).
struct GridWindowSize {
  int halfRows = 1, halfCols = 2;
  bool operator==(const GridWindowSize&) const = default;
};

struct StructureFeatureParams {
  StructureNeighbourhood neighbourhood = StructureNeighbourhood::Radius;
  // grid mode (organised scans): window scales and the conditional window. Ouster OS1-64 pixels
  // are ~0.5 deg (rings) x 0.18 deg (columns), so halfCols ~ 2.5 halfRows keeps windows square.
  std::vector<GridWindowSize> windows{{1, 2}, {2, 5}, {4, 10}};  // 1..8 scales
  GridWindowSize conditionalWindow{2, 5};
  // radius mode
  std::vector<float> radii{0.4f, 0.8f, 1.6f};  // metres, 1..8 scales
  int minPoints = 3;
  float conditionalRadius = 0.8f;  // metres
  CloudSegmentationParams segmentation;
  float groundCell = 1.0f;  // metres
  int groundWindow = 3;     // cells each side
  bool ndvier = false;      // organised clouds only (throws otherwise)
  // Density normalisation (unorganised clouds only; organised scans keep their grid): every
  // feature is computed on the centroids of the usable points in cubes of voxelSize metres, and
  // each point takes its voxel's row. 0 = off (features on the points themselves).
  float voxelSize = 0.1f;
  // Large-context scales: eigen-features at these radii over the centroids of a coarser voxel
  // grid (contextVoxel metres, built from the working points), inherited by every working point
  // of a coarse voxel. Empty = none.
  std::vector<float> contextRadii;
  float contextVoxel = 0.4f;
  bool neighbourCounts = false;  // logn_r columns (density-dependent; off: they hurt across files)
  bool segmentShape = false;     // seg_* columns (whole-segment statistics; off: they cost recall)
  bool heightContext = false;    // top, rel_height columns (below)
  // Throws sylva::Error("<prefix>.<field>", ...), e.g. "features.segmentation.knn"; inside a
  // StructureClassifierParams the prefix is "structure.features".
  void validate(const std::string& prefix = "features") const;

  // The parameter table (core/param_table.hpp): camelCase keys, ranges, docs. toJson writes it;
  // fromJson reads it and also documents written with the snake_case keys of earlier versions
  // (those take the earlier defaults for options they predate), then validates.
  static const ParamTable<StructureFeatureParams>& table();
  nlohmann::json toJson() const;
  static StructureFeatureParams fromJson(const nlohmann::json& j, const std::string& subject);
};

std::vector<std::string> structureFeatureNames(const StructureFeatureParams& params);

// The stages of one computeStructureFeatures call, in this order (wall clock; a stage the
// parameters switch off, e.g. "ndvier" or the grid mode's "context", stays "not run").
inline constexpr const char* kStructureStages[] = {"prepare",     "eigen_multiscale", "segmentation",
                                                   "conditional", "ground",           "segment_stats",
                                                   "context",     "ndvier"};

struct StructureFeatures {
  cv::Mat matrix;                     // N x D CV_32F, NaN where undefined
  std::vector<std::string> names;     // D names
  std::vector<std::uint8_t> usable;   // per point: 1 = a row with features
  std::vector<std::int32_t> segment;  // per point: segment id or -1
  // per point: the first input point with the same working point (its voxel's first point with
  // voxelSize > 0, else the point itself), so identical rows need classifying once; -1 = unusable
  std::vector<std::int32_t> representative;
  int segmentCount = 0;
  StageTimings times;  // kStructureStages
};

StructureFeatures computeStructureFeatures(const PointCloud& cloud, const StructureFeatureParams& params);

// Height of every point above the local ground (contract above); NaN for unusable points.
std::vector<float> heightAboveGround(const PointCloud& cloud, const std::vector<std::uint8_t>& usable,
                                     float cell, int window);

// Per-point usability (contract above).
std::vector<std::uint8_t> usablePoints(const PointCloud& cloud);

}  // namespace sylva::terrain
