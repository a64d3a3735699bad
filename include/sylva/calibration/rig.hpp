// Rig — one camera and one lidar tied by a rigid transform, built from the calibration tables that
// io reads (core/frame.hpp CalibrationTable: the numbers of each file, keyed as in the file).
//
// Contract
// - lidarToCamera maps lidar-frame points (metres) into the camera frame of `camera`
//   (OpenCV axes): p_cam = R p_lidar + t. For KITTI the "camera" is the rectified image_2 and the
//   transform includes the rectification and P2's baseline offset: with P2 = [K | k],
//     object:   x ~ P2 R0_rect Tr_velo_to_cam X  =  K (R0_rect Tr X + K^-1 k)
//     odometry: x ~ P2 Tr X                      =  K (Tr X + K^-1 k)      (SemanticKITTI, no
//     R0_rect)
// - Formats (CalibrationTable::format) and what each contributes (docs/formats.md "Calibration"):
//     "kitti-object"        P2, R0_rect, Tr_velo_to_cam             camera (no size, no distortion)
//     + transform "kitti-odometry"      P2, Tr                                  camera + transform
//     "ros-camera-info"     image_width, image_height, camera_matrix.data (9),
//     distortion_coefficients.data
//                           (plumb_bob, up to 5)                    camera (the raw, distorted
//                           image)
//     "rellis-camera-info"  values = fx fy cx cy                    camera (no size, no distortion)
//     "rellis-transforms"   <pair>.q.{w,x,y,z}, <pair>.t.{x,y,z}    transform; direction:
//     RigOptions "sim-transforms"      lidar-camera.q/t (lidar -> camera as written)  transform
//   A camera_info table wins over P2 for the camera; a transforms table wins over the KITTI
//   transform. The simulator's files (a "sim-transforms" table, or a camera_info naming
//   "sylva_sim_camera") put pixel centres at integer + 0.5 (sim/camera.hpp): cx and cy are moved
//   by -0.5 into this module's convention (calibration/pinhole_camera.hpp).
// - RELLIS-3D transforms.yaml ("os1_cloud_node-pylon_camera_node"): RigOptions::rellisDirection
//   says whether the yaml's (q, t) already maps lidar -> camera (AsWritten) or must be inverted
//   (Inverted, what the official notebook does). The default is the direction measured on the
//   shared RELLIS frame (docs/methods.md "Camera + lidar rigs": share of lidar vegetation points
//   on image vegetation pixels for both directions).
// - Errors: sylva::Error(table.source, problem) naming the file: a missing key, a wrong count, a
//   non-finite number, non-positive focal lengths, a singular / non-orthonormal rotation, no table
//   giving a camera or a transform.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sylva/calibration/pinhole_camera.hpp"
#include "sylva/calibration/rigid_transform.hpp"
#include "sylva/core/frame.hpp"

namespace sylva::calibration {

enum class TransformDirection { AsWritten, Inverted };

struct RigOptions {
  TransformDirection rellisDirection = TransformDirection::Inverted;
};

struct Rig {
  PinholeCamera camera;
  RigidTransform lidarToCamera;
  std::string cameraSource, transformSource;  // the files each part came from
};

// The rig described by these tables (any order; formats above). imageSize (optional, {0, 0} =
// unknown) fills a camera size the files do not state, and must equal a size they do state:
// otherwise sylva::Error(imageSubject, "image is WxH but <camera file> says WxH").
Rig rigFromTables(const std::vector<const CalibrationTable*>& tables, cv::Size imageSize = {},
                  const std::string& imageSubject = "image", const RigOptions& options = {});

// Builds the rig of a frame loaded by io::loadFrame (with Sensor::Calibration) from its tables and
// the size of its first camera, and stores it in frame.calibration.rig. Tables that are not camera
// or lidar calibration (poses, multicam, stereo, motion) are ignored. Errors as rigFromTables.
void attachRig(Frame& frame, const RigOptions& options = {});

// "as-written" / "inverted"; parse throws sylva::Error(subject, ...) for anything else.
const char* directionName(TransformDirection d) noexcept;
TransformDirection parseDirection(const std::string& text, const std::string& subject);

}  // namespace sylva::calibration
