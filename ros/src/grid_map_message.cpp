#include "sylva_ros/grid_map_message.hpp"

#include <cmath>

#include "sylva/core/error.hpp"
#include "sylva_ros/message_definition.hpp"

namespace sylva::ros1 {

const std::string& gridMapMd5() {
  static const std::string md5 = genmsgMd5(kGridMapType);
  return md5;
}

const std::string& gridMapDefinition() {
  static const std::string text = fullDefinition(kGridMapType);
  return text;
}

GridMapMessage toGridMapMessage(const mapping::GridMap& map, ::ros::Time stamp) {
  const mapping::GridGeometry& g = map.geometry();
  const int rows = g.rows(), cols = g.cols();
  GridMapMessage m;
  m.info.header.stamp = stamp;
  m.info.header.frame_id = toRos(g.frameId);
  m.info.resolution = g.resolution;
  m.info.length_x = rows * g.resolution;
  m.info.length_y = cols * g.resolution;
  m.info.pose.position.x = g.centreX;
  m.info.pose.position.y = g.centreY;
  m.info.pose.position.z = 0.0;
  m.info.pose.orientation.w = 1.0;
  for (const std::string& name : map.layers()) m.layers.push_back(toRos(name));
  for (const std::string& name : map.layers()) {
    const Eigen::MatrixXf& layer = map.layer(name);  // column-major, like grid_map's storage
    msg::Float32MultiArray a;
    a.layout.dim.resize(2);
    a.layout.dim[0].label = "column_index";
    a.layout.dim[0].size = static_cast<std::uint32_t>(cols);
    a.layout.dim[0].stride = static_cast<std::uint32_t>(rows * cols);
    a.layout.dim[1].label = "row_index";
    a.layout.dim[1].size = static_cast<std::uint32_t>(rows);
    a.layout.dim[1].stride = static_cast<std::uint32_t>(rows);
    a.layout.data_offset = 0;
    a.data.assign(layer.data(), layer.data() + layer.size());
    m.data.push_back(std::move(a));
  }
  return m;
}

mapping::GridMap fromGridMapMessage(const GridMapMessage& m) {
  const std::string subject = kGridMapType;
  if (m.layers.size() != m.data.size())
    throw Error(subject, std::to_string(m.layers.size()) + " layer names but " + std::to_string(m.data.size()) + " data arrays");
  if (m.outer_start_index != 0 || m.inner_start_index != 0)
    throw Error(subject, "circular-buffer start index (" + std::to_string(m.outer_start_index) + ", " +
                             std::to_string(m.inner_start_index) + ") is not supported: only (0, 0)");
  mapping::GridGeometry g;
  g.resolution = m.info.resolution;
  g.lengthX = m.info.length_x;
  g.lengthY = m.info.length_y;
  g.centreX = m.info.pose.position.x;
  g.centreY = m.info.pose.position.y;
  g.frameId = toStd(m.info.header.frame_id);
  mapping::GridMap map(g);  // validates the geometry
  const auto rows = static_cast<std::uint32_t>(g.rows()), cols = static_cast<std::uint32_t>(g.cols());
  for (std::size_t k = 0; k < m.layers.size(); ++k) {
    const msg::Float32MultiArray& a = m.data[k];
    const std::string where = "layer '" + toStd(m.layers[k]) + "': ";
    if (a.layout.dim.size() != 2 || a.layout.dim[0].label != "column_index" || a.layout.dim[1].label != "row_index")
      throw Error(subject, where + "layout is not grid_map's column-major (column_index, row_index)");
    if (a.layout.dim[0].size != cols || a.layout.dim[1].size != rows)
      throw Error(subject, where + "layout " + std::to_string(a.layout.dim[1].size) + " x " +
                               std::to_string(a.layout.dim[0].size) + " but the geometry gives " + std::to_string(rows) +
                               " x " + std::to_string(cols));
    if (a.data.size() != static_cast<std::size_t>(a.layout.data_offset) + rows * cols)
      throw Error(subject, where + std::to_string(a.data.size()) + " values, expected " + std::to_string(rows * cols));
    Eigen::MatrixXf& layer = map.add(toStd(m.layers[k]));
    std::copy(a.data.begin() + a.layout.data_offset, a.data.end(), layer.data());
  }
  return map;
}

}  // namespace sylva::ros1
