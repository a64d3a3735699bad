// buildTerrainMap — the planner's 2.5D grid map of one (classified) lidar cloud: ground elevation,
// vegetation probability, structure class, obstacle height and point count per cell.
//
// Contract
// - Input: points in the map's frame (metres, z up; unusable points are skipped: invalid, non-finite
//   or exactly (0, 0, 0), the "no return" of KITTI-layout and Ouster scans, terrain::usablePoints), and
//   optionally a class per point (`classOfPoint`, index into `classNames`; < 0 = unclassified or
//   ignored) with `vegetationClass[k]` telling which classes are vegetation (grass, bush, tree
//   crowns, the scatter class of ch. 8).
// - Layers (grid_map.hpp conventions; NaN = no data):
//   points          number of points in the cell (0, never NaN);
//   elevation       the ground height: the cell's z values sorted, split into clusters wherever two
//                   consecutive values are more than groundClusterGap apart, the lowest cluster of
//                   at least minGroundPoints points; elevation = its mean z (a cell whose every
//                   cluster is smaller uses its lowest cluster). Taking the lowest cluster, not the
//                   lowest point, keeps one stray return below the ground from pulling the surface
//                   down, and a canopy or roof above it from lifting it;
//   obstacle_height max (z - elevation) over the cell's points that are not vegetation (all points
//                   when no classes are given): how far something rigid rises above the ground;
//   vegetation_height max (z - elevation) over vegetation points (only with classes);
//   vegetation      share of the classified points that are vegetation, in [0, 1] (only with
//                   classes; NaN where no point is classified);
//   structure       the majority class index (ties: the lower index), NaN where none.
// - Deterministic and independent of the point order (up to float summation order in the mean).
// - Errors: sylva::Error("map", ...) when classOfPoint's size differs from the cloud's or a class
//   index is >= classNames.size(); Error("map.<field>", ...) for bad parameters.
#pragma once

#include <string>
#include <vector>

#include "sylva/core/param_table.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/mapping/grid_map.hpp"

namespace sylva::mapping {

struct TerrainMapParams {
  double groundClusterGap = 0.15;  // m
  int minGroundPoints = 2;

  static const ParamTable<TerrainMapParams>& table();
  void validate(const std::string& prefix = "map") const;
};

struct PointClasses {
  std::vector<int> classOfPoint;      // per point, < 0 = none
  std::vector<std::string> classNames;
  std::vector<bool> vegetationClass;  // per class
  bool empty() const noexcept { return classOfPoint.empty(); }
};

struct TerrainMap {
  GridMap map;
  std::size_t pointsInMap = 0;  // finite points that fell inside the grid
  StageTimings timings;
};

TerrainMap buildTerrainMap(const PointCloud& cloud, const PointClasses& classes, const GridGeometry& geometry,
                           const TerrainMapParams& params = {});

// Which classes are vegetation by name: "vegetation", "scatter", "grass", "bush", "tree",
// "tree_canopy", "canopy", "shrub", "foliage" (case-insensitive; the names of our groupings).
std::vector<bool> vegetationByName(const std::vector<std::string>& classNames);

}  // namespace sylva::mapping
