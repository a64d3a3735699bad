// Calibration files -> CalibrationTable (core/frame.hpp): the numbers of one file keyed as in the
// file, with its format recognised from its content. calibration::rigFromTables turns tables into
// a camera + lidar rig; this reader only parses.
//
// Contract
// - readCalibrationFile(path): YAML files (extension .yaml / .yml, or text starting like YAML
//   with "key:" lines that are not all numbers) go through the YAML reader (every numeric scalar
//   or sequence under its dotted path, "camera_matrix.data"); anything else through the "KEY: n n
//   n" text reader (KITTI calib.txt; a line without a colon, such as RELLIS camera_info.txt's
//   "fx fy cx cy", is key "values").
// - format: "kitti-object" (P2 + Tr_velo_to_cam), "kitti-odometry" (P2 + Tr), "ros-camera-info"
//   (camera_matrix), "rellis-camera-info" (4 values), "rellis-transforms" (a
//   "os1_cloud_node-pylon_camera_node" q/t pair), "sim-transforms" (the simulator's
//   "lidar-camera" q/t pair), "transforms" (another q/t pair), else "unknown".
// - Errors: sylva::Error(path, ...) for a missing or unreadable file, a YAML syntax error, a
//   non-numeric KITTI value, an empty file. Files over 1 MB are refused (a calibration is a few
//   kB).
#pragma once

#include <filesystem>

#include "sylva/core/frame.hpp"

namespace sylva::io {

CalibrationTable readCalibrationFile(const std::filesystem::path& path);

}  // namespace sylva::io
