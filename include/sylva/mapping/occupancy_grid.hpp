// toOccupancyGrid — a ROS nav_msgs/OccupancyGrid of a terrain map for 2D planners, in which
// vegetation is not a wall: only rigid things taller than the robot can step over block a cell.
//
// Contract
// - Cell costs (nav_msgs/OccupancyGrid: 0 free ... 100 occupied, -1 unknown):
//   -1  no point in the cell (points layer 0);
//   100 obstacle_height > obstacleHeight (something that is not vegetation rises above the
//       ground more than the robot can drive over);
//   vegetationCost  otherwise, when vegetation_height > obstacleHeight (tall vegetation: passable
//       but slower and riskier; 0 makes it free, 100 a wall as a classifier-less map would);
//   0   otherwise.
// - Layout (nav_msgs/MapMetaData): width = cells along x, height = cells along y; data row-major
//   with x fastest, data[x + y * width]; cell (0, 0) is the -x / -y corner and `origin` its outer
//   corner, in the map's frame (yaw 0). This is grid_map's index turned around both axes:
//   grid cell (i, j) is occupancy cell (rows - 1 - i, cols - 1 - j).
// - Errors: sylva::Error("map.<field>", ...) for bad parameters; Error("map", ...) when the map
//   lacks the points / obstacle_height layers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sylva/core/param_table.hpp"
#include "sylva/mapping/grid_map.hpp"

namespace sylva::mapping {

struct OccupancyParams {
  double obstacleHeight = 0.3;  // m above the ground the robot can drive over
  int vegetationCost = 30;      // cost of a cell of tall vegetation, [0, 100]

  static const ParamTable<OccupancyParams>& table();
  void validate(const std::string& prefix = "map") const;
};

struct OccupancyGrid {
  std::string frameId;
  double resolution = 0;
  int width = 0, height = 0;           // cells along x, along y
  double originX = 0, originY = 0;     // m, outer corner of cell (0, 0)
  std::vector<std::int8_t> data;       // width * height, x fastest
  std::int8_t at(int x, int y) const { return data[static_cast<std::size_t>(x + y * width)]; }
};

OccupancyGrid toOccupancyGrid(const GridMap& map, const OccupancyParams& params = {});

}  // namespace sylva::mapping
