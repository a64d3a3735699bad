// The ROS 1 message types sylva uses, instantiated with an allocator that C++20 accepts.
//
// Debian 12's generated ROS 1 headers (gencpp 0.6) name their containers' allocators through
// `ContainerAllocator::template rebind<T>::other`, which std::allocator<void> lost in C++20; a
// message such as sensor_msgs::Image (= Image_<std::allocator<void>>) therefore does not compile
// in a C++20 translation unit. The message templates accept any allocator, and their
// serialisation and traits are templates too, so we instantiate them with RosAllocator (std::allocator
// plus the old rebind): the bytes on the wire, the md5sums, the definitions and the type names are
// the same, so bags and topics interoperate with every other ROS node. Only the C++ types differ:
// string fields are RosString (convert with toStd / toRos), vectors use RosAllocator.
// Include this header instead of <sensor_msgs/Image.h> etc., and never use the std::allocator<void>
// typedefs (sensor_msgs::Image, std_msgs::Header, ...) in sylva code.
#pragma once

#include <memory>
#include <string>

namespace sylva::ros1 {

template <class T>
struct RosAllocator : std::allocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = RosAllocator<U>;
  };
  RosAllocator() noexcept = default;
  template <class U>
  RosAllocator(const RosAllocator<U>&) noexcept {}
};

template <class T, class U>
bool operator==(const RosAllocator<T>&, const RosAllocator<U>&) noexcept {
  return true;
}

}  // namespace sylva::ros1

#include <geometry_msgs/Pose.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/PointField.h>
#include <std_msgs/Float32MultiArray.h>
#include <std_msgs/Header.h>

namespace sylva::ros1 {

using Alloc = RosAllocator<void>;
using RosString = std::basic_string<char, std::char_traits<char>, RosAllocator<char>>;

namespace msg {
using Header = std_msgs::Header_<Alloc>;
using Image = sensor_msgs::Image_<Alloc>;
using CameraInfo = sensor_msgs::CameraInfo_<Alloc>;
using PointCloud2 = sensor_msgs::PointCloud2_<Alloc>;
using PointField = sensor_msgs::PointField_<Alloc>;
using Float32MultiArray = std_msgs::Float32MultiArray_<Alloc>;
using MultiArrayDimension = std_msgs::MultiArrayDimension_<Alloc>;
using MultiArrayLayout = std_msgs::MultiArrayLayout_<Alloc>;
using Pose = geometry_msgs::Pose_<Alloc>;
using Point = geometry_msgs::Point_<Alloc>;
using Quaternion = geometry_msgs::Quaternion_<Alloc>;
using ImageConstPtr = boost::shared_ptr<const Image>;
using PointCloud2ConstPtr = boost::shared_ptr<const PointCloud2>;
using CameraInfoConstPtr = boost::shared_ptr<const CameraInfo>;
}  // namespace msg

inline std::string toStd(const RosString& s) { return std::string(s.data(), s.size()); }
inline RosString toRos(const std::string& s) { return RosString(s.data(), s.size()); }

}  // namespace sylva::ros1
