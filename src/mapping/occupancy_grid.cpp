// The planner's occupancy grid of a terrain map (occupancy_grid.hpp).
#include "sylva/mapping/occupancy_grid.hpp"

#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva::mapping {

const ParamTable<OccupancyParams>& OccupancyParams::table() {
  using P = OccupancyParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("obstacleHeight", &P::obstacleHeight, Bounds::above(0),
                "m; rigid (non-vegetation) points higher above the ground block the cell")
          .integer("vegetationCost", &P::vegetationCost, Bounds::between(0, 100),
                   "occupancy of a cell of vegetation taller than obstacleHeight (0 free ... 100 wall)");
  return t;
}

void OccupancyParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

OccupancyGrid toOccupancyGrid(const GridMap& map, const OccupancyParams& params) {
  params.validate();
  for (const char* needed : {"points", "obstacle_height"})
    if (!map.has(needed)) throw Error("map", std::string("an occupancy grid needs the '") + needed + "' layer");
  const GridGeometry& g = map.geometry();
  const int rows = g.rows(), cols = g.cols();
  OccupancyGrid o;
  o.frameId = g.frameId;
  o.resolution = g.resolution;
  o.width = rows;
  o.height = cols;
  o.originX = g.centreX - 0.5 * rows * g.resolution;
  o.originY = g.centreY - 0.5 * cols * g.resolution;
  o.data.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), -1);
  const Eigen::MatrixXf& points = map.layer("points");
  const Eigen::MatrixXf& obstacle = map.layer("obstacle_height");
  const Eigen::MatrixXf* vegHeight = map.has("vegetation_height") ? &map.layer("vegetation_height") : nullptr;
  const float limit = static_cast<float>(params.obstacleHeight);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) {
      if (!(points(i, j) > 0)) continue;
      std::int8_t cost = 0;
      if (obstacle(i, j) > limit)  // NaN (no rigid point) compares false
        cost = 100;
      else if (vegHeight && (*vegHeight)(i, j) > limit)
        cost = static_cast<std::int8_t>(params.vegetationCost);
      const int x = rows - 1 - i, y = cols - 1 - j;
      o.data[static_cast<std::size_t>(x + y * o.width)] = cost;
    }
  return o;
}

}  // namespace sylva::mapping
