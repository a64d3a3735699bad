// GridMap — a 2.5D grid of named float layers around a robot, laid out as the ROS grid_map
// library lays its maps out, so that its messages and users' code read our maps unchanged.
//
// Contract (grid_map's conventions, ANYbotics grid_map_core, without its circular buffer)
// - Geometry: a rectangle of lengthX x lengthY metres centred at (centreX, centreY) in frame
//   `frameId`, split into square cells of `resolution` metres: rows() = round(lengthX / resolution)
//   cells along x, cols() = round(lengthY / resolution) along y (the lengths are taken as
//   rows() x resolution and cols() x resolution).
// - Index (i, j): cell (0, 0) is the +x / +y corner; i grows towards -x, j towards -y. The centre
//   of cell (i, j) is x = centreX + lengthX / 2 - (i + 0.5) resolution,
//   y = centreY + lengthY / 2 - (j + 0.5) resolution; i = floor((x_top - x) / resolution) with
//   x_top = centreX + lengthX / 2 (j likewise): cell i covers x in (x_top - (i + 1) res,
//   x_top - i res], its own +x border included, so a position on the border of two cells belongs
//   to the one on its -x (-y) side, the map's +x / +y edges are inside and its -x / -y edges
//   outside. Outside: no index.
// - Layers: Eigen::MatrixXf of rows() x cols(), column-major (Eigen's default, grid_map's
//   storage), element (i, j) = the cell's value; NaN = no data (grid_map's convention).
// - Images of a layer (toImage): CV_32FC1 of rows() x cols(), pixel (row i, column j) = cell
//   (i, j): the top row is the +x edge (ahead of a forward-looking robot) and the left column the
//   +y edge (its left): a top view with forward up.
// - Errors: sylva::Error("map.<field>", ...) for a non-positive or non-finite resolution / length
//   or a grid of more than 2^26 cells; Error("map", ...) for an unknown layer name.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sylva/core/param_table.hpp"

namespace sylva::mapping {

struct GridGeometry {
  double resolution = 0.2;  // m per cell side
  double lengthX = 40.0;    // m
  double lengthY = 40.0;    // m
  double centreX = 0.0;     // m, in frameId
  double centreY = 0.0;     // m
  std::string frameId = "base_link";

  int rows() const noexcept;  // cells along x
  int cols() const noexcept;  // cells along y

  static const ParamTable<GridGeometry>& table();
  void validate(const std::string& prefix = "map") const;
};

struct CellIndex {
  int i = 0;  // along -x from the +x edge
  int j = 0;  // along -y from the +y edge
  bool operator==(const CellIndex&) const = default;
};

// The cell holding (x, y), or nothing outside the map (or for a non-finite position).
std::optional<CellIndex> cellOf(const GridGeometry& g, double x, double y) noexcept;
// The centre of a cell, metres in the map's frame.
cv::Point2d cellCentre(const GridGeometry& g, CellIndex c) noexcept;

class GridMap {
 public:
  explicit GridMap(GridGeometry geometry);  // validates

  const GridGeometry& geometry() const noexcept { return geometry_; }
  // Adds a layer filled with `fill` (NaN by default) or resets an existing one; returns it.
  Eigen::MatrixXf& add(const std::string& name, float fill = std::numeric_limits<float>::quiet_NaN());
  bool has(const std::string& name) const noexcept;
  Eigen::MatrixXf& layer(const std::string& name);
  const Eigen::MatrixXf& layer(const std::string& name) const;
  const std::vector<std::string>& layers() const noexcept { return order_; }  // in the order added

  cv::Mat toImage(const std::string& name) const;  // see the contract

 private:
  GridGeometry geometry_;
  std::vector<std::string> order_;
  std::map<std::string, Eigen::MatrixXf> data_;
};

}  // namespace sylva::mapping
