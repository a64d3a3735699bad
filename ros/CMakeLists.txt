# The ROS 1 adapter (issue 20): grid_map_msgs/GridMap and bag files (library sylva_ros1, used by
# `sylva map --bag` and `sylva bag`) and the `sylva_ros` node. Built only when Debian's ROS 1
# packages are installed (scripts/setup-debian.sh installs them); the library sylva never sees ROS.
#
# rosbag_storage's CMake config drags in pluginlib's ament (ROS 2) tooling and fails on Debian 12,
# so the libraries are found directly; roscpp and message_filters through pkg-config.
set(SYLVA_ROS1_FOUND OFF PARENT_SCOPE)
if(NOT SYLVA_BUILD_ROS)
  message(STATUS "sylva: ROS 1 adapter disabled (SYLVA_BUILD_ROS=OFF): no sylva bag, map --bag, sylva_ros")
  return()
endif()
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(SYLVA_ROSCPP QUIET IMPORTED_TARGET GLOBAL roscpp)
  pkg_check_modules(SYLVA_MESSAGE_FILTERS QUIET IMPORTED_TARGET GLOBAL message_filters)
endif()
find_path(SYLVA_ROSBAG_INCLUDE_DIR rosbag/bag.h)
# rosbag/bag.h includes <pluginlib/class_loader.hpp>; Debian 12's pluginlib is the ROS 2 one, whose
# headers live one folder deeper and pull in class_loader, rcpputils, rcutils and ament_index_cpp.
find_path(SYLVA_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
find_path(SYLVA_CLASS_LOADER_INCLUDE_DIR class_loader/class_loader_core.hpp PATH_SUFFIXES class_loader)
find_path(SYLVA_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(SYLVA_RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils)
find_path(SYLVA_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp)
find_path(SYLVA_ROS_MSGS_INCLUDE_DIR NAMES sensor_msgs/PointCloud2.h std_msgs/Float32MultiArray.h geometry_msgs/Pose.h)
find_library(SYLVA_ROSBAG_STORAGE_LIBRARY rosbag_storage)
find_library(SYLVA_ROSLZ4_LIBRARY roslz4)
find_library(SYLVA_CONSOLE_BRIDGE_LIBRARY console_bridge)
find_library(SYLVA_ROSCPP_SERIALIZATION_LIBRARY roscpp_serialization)
find_library(SYLVA_ROSTIME_LIBRARY rostime)
find_library(SYLVA_CPP_COMMON_LIBRARY cpp_common)
find_package(Boost QUIET COMPONENTS filesystem system)
set(SYLVA_ROS1_MISSING "")
foreach(v SYLVA_ROSCPP_FOUND SYLVA_MESSAGE_FILTERS_FOUND SYLVA_ROSBAG_INCLUDE_DIR SYLVA_ROS_MSGS_INCLUDE_DIR
          SYLVA_PLUGINLIB_INCLUDE_DIR SYLVA_CLASS_LOADER_INCLUDE_DIR SYLVA_RCPPUTILS_INCLUDE_DIR SYLVA_RCUTILS_INCLUDE_DIR
          SYLVA_AMENT_INDEX_INCLUDE_DIR
          SYLVA_ROSBAG_STORAGE_LIBRARY SYLVA_ROSLZ4_LIBRARY SYLVA_CONSOLE_BRIDGE_LIBRARY
          SYLVA_ROSCPP_SERIALIZATION_LIBRARY SYLVA_ROSTIME_LIBRARY SYLVA_CPP_COMMON_LIBRARY Boost_FOUND)
  if(NOT ${v})
    list(APPEND SYLVA_ROS1_MISSING ${v})
  endif()
endforeach()
if(SYLVA_ROS1_MISSING)
  message(STATUS "sylva: ROS 1 not found (${SYLVA_ROS1_MISSING}): not building sylva bag, map --bag, sylva_ros "
                 "(scripts/setup-debian.sh installs libroscpp-dev librosbag-dev ...)")
  return()
endif()
message(STATUS "sylva: ROS 1 found (roscpp ${SYLVA_ROSCPP_VERSION}, rosbag_storage): building sylva_ros1, "
               "sylva bag, map --bag and the sylva_ros node")
set(SYLVA_ROS1_FOUND ON PARENT_SCOPE)
# What a consumer compiling against the adapter needs on its include path (the CLI's ROS files).
set(SYLVA_ROS1_SYSTEM_INCLUDE_DIRS ${SYLVA_ROSBAG_INCLUDE_DIR} ${SYLVA_ROS_MSGS_INCLUDE_DIR} ${SYLVA_ROSCPP_INCLUDE_DIRS}
    ${SYLVA_PLUGINLIB_INCLUDE_DIR} ${SYLVA_CLASS_LOADER_INCLUDE_DIR} ${SYLVA_RCPPUTILS_INCLUDE_DIR} ${SYLVA_RCUTILS_INCLUDE_DIR}
    ${SYLVA_AMENT_INDEX_INCLUDE_DIR})
list(REMOVE_DUPLICATES SYLVA_ROS1_SYSTEM_INCLUDE_DIRS)
list(REMOVE_ITEM SYLVA_ROS1_SYSTEM_INCLUDE_DIRS /usr/include)  # a default path: -isystem on it breaks #include_next
set(SYLVA_ROS1_INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}/include" ${SYLVA_ROS1_SYSTEM_INCLUDE_DIRS} PARENT_SCOPE)

file(GLOB SYLVA_ROS1_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(sylva_ros1 STATIC ${SYLVA_ROS1_SOURCES})
target_include_directories(sylva_ros1 PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_include_directories(sylva_ros1 SYSTEM PUBLIC ${SYLVA_ROS1_SYSTEM_INCLUDE_DIRS})
target_link_libraries(sylva_ros1 PUBLIC sylva::sylva ${SYLVA_ROSBAG_STORAGE_LIBRARY} ${SYLVA_ROSLZ4_LIBRARY}
                      ${SYLVA_CONSOLE_BRIDGE_LIBRARY} ${SYLVA_ROSCPP_SERIALIZATION_LIBRARY} ${SYLVA_ROSTIME_LIBRARY}
                      ${SYLVA_CPP_COMMON_LIBRARY} Boost::filesystem Boost::system)
set_target_properties(sylva_ros1 PROPERTIES POSITION_INDEPENDENT_CODE ON)
sylva_set_warnings(sylva_ros1)

# The node: build/bin/sylva_ros (reuses the CLI's cloud-model loading and Ouster organisation).
add_executable(sylva_ros node/sylva_ros_node.cpp "${PROJECT_SOURCE_DIR}/apps/sylva/cloud_support.cpp")
target_include_directories(sylva_ros PRIVATE "${PROJECT_SOURCE_DIR}/apps/sylva")
target_link_libraries(sylva_ros PRIVATE sylva_ros1 PkgConfig::SYLVA_ROSCPP PkgConfig::SYLVA_MESSAGE_FILTERS)
sylva_set_warnings(sylva_ros)

# The node's benchmark: build/bin/sylva_ros_bench (latency and drops at a camera + lidar rate).
add_executable(sylva_ros_bench bench/sylva_ros_bench.cpp "${PROJECT_SOURCE_DIR}/apps/sylva/cloud_support.cpp")
target_include_directories(sylva_ros_bench PRIVATE "${PROJECT_SOURCE_DIR}/apps/sylva")
target_link_libraries(sylva_ros_bench PRIVATE sylva_ros1 PkgConfig::SYLVA_ROSCPP)
add_dependencies(sylva_ros_bench sylva_ros)
sylva_set_warnings(sylva_ros_bench)
