// grid_map_msgs/GridMap for ROS 1 without the grid_map_msgs package: the message as a C++ struct
// with the roscpp message and serialisation traits, so rosbag::Bag and ros::Publisher take it like
// a generated message (md5 95681e052b1f73bf87b7eb984382b401, the published one; computed from the
// definition text by message_definition.hpp at first use).
//
// Contract of toGridMapMessage (grid_map_ros' GridMapRosConverter::toMessage layout)
// - info: header (stamp given, frame_id = the map's frameId), resolution, length_x = rows x res,
//   length_y = cols x res, pose = the map centre (z 0, identity orientation).
// - layers = the map's layers in order, basic_layers empty, start indices 0 (no circular buffer).
// - data[k]: the layer's column-major floats (element (i, j) at j * rows + i); layout.dim[0] =
//   {"column_index", cols, rows * cols}, dim[1] = {"row_index", rows, rows}, data_offset 0. NaN = no
//   data, as in the map.
// fromGridMapMessage inverts it; it throws sylva::Error("grid_map_msgs/GridMap", ...) for layer /
// data count mismatch, a row-major or malformed layout, a data size that is not rows x cols, a
// non-zero start index or a geometry the mapping module rejects.
#pragma once

#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <string>
#include <vector>

#include "sylva/mapping/grid_map.hpp"
#include "sylva_ros/ros_messages.hpp"

namespace sylva::ros1 {

struct GridMapInfoMessage {
  msg::Header header;
  double resolution = 0.0;
  double length_x = 0.0;
  double length_y = 0.0;
  msg::Pose pose;
};

struct GridMapMessage {
  GridMapInfoMessage info;
  // Containers with RosAllocator: ros::serialization rebinds the allocator of every vector it reads.
  std::vector<RosString, RosAllocator<RosString>> layers;
  std::vector<RosString, RosAllocator<RosString>> basic_layers;
  std::vector<msg::Float32MultiArray, RosAllocator<msg::Float32MultiArray>> data;
  std::uint16_t outer_start_index = 0;
  std::uint16_t inner_start_index = 0;
};

inline constexpr const char* kGridMapType = "grid_map_msgs/GridMap";
inline constexpr const char* kGridMapPublishedMd5 = "95681e052b1f73bf87b7eb984382b401";

const std::string& gridMapMd5();         // genmsgMd5("grid_map_msgs/GridMap")
const std::string& gridMapDefinition();  // fullDefinition("grid_map_msgs/GridMap")

GridMapMessage toGridMapMessage(const mapping::GridMap& map, ::ros::Time stamp);
mapping::GridMap fromGridMapMessage(const GridMapMessage& message);

}  // namespace sylva::ros1

namespace ros {
namespace message_traits {

template <>
struct MD5Sum<sylva::ros1::GridMapMessage> {
  static const char* value() { return sylva::ros1::gridMapMd5().c_str(); }
  static const char* value(const sylva::ros1::GridMapMessage&) { return value(); }
};
template <>
struct DataType<sylva::ros1::GridMapMessage> {
  static const char* value() { return sylva::ros1::kGridMapType; }
  static const char* value(const sylva::ros1::GridMapMessage&) { return value(); }
};
template <>
struct Definition<sylva::ros1::GridMapMessage> {
  static const char* value() { return sylva::ros1::gridMapDefinition().c_str(); }
  static const char* value(const sylva::ros1::GridMapMessage&) { return value(); }
};

}  // namespace message_traits

namespace serialization {

template <>
struct Serializer<sylva::ros1::GridMapInfoMessage> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.header);
    stream.next(m.resolution);
    stream.next(m.length_x);
    stream.next(m.length_y);
    stream.next(m.pose);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

template <>
struct Serializer<sylva::ros1::GridMapMessage> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.info);
    stream.next(m.layers);
    stream.next(m.basic_layers);
    stream.next(m.data);
    stream.next(m.outer_start_index);
    stream.next(m.inner_start_index);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

}  // namespace serialization
}  // namespace ros
