// One-call simulation: build a scene from a preset (or YAML file) and a seed, drive a sensor rig
// along the trail, render camera and lidar frames, and write them with ground truth, calibration
// and a dataset manifest. This is the library function behind `sylva synth scene`.
//
// Rig (robot frame: x forward, y left, z up, origin on the ground under the lidar): camera at
// (cameraForwardM, 0, cameraHeightM) pitched down by cameraPitchDeg (then turned by cameraYawDeg); lidar at (0, 0,
// lidarHeightM), axes = robot axes. Frame k: the robot stands on the trail centre at x = startX +
// k * frameStepM, heading along the trail, on the terrain surface.
//
// Files in `outDir` (names <sensor>_<frame>_<what>.<ext>, frame = 4 digits), every write atomic:
//   camera_NNNN_rgb.png (BGR), camera_NNNN_nir.png     8- or 16-bit digital numbers
//   camera_NNNN_labels.png    class colours of sim::simOntology()
//   camera_NNNN_class.png     8-bit SimClass ids;  camera_NNNN_instance.png 16-bit instance ids
//   camera_NNNN_truth.png     255 = vegetation (grass, bush, tree canopy)
//   camera_NNNN_depth.tiff    float32 z-depth in metres, +inf = sky
//   lidar_NNNN.bin            KITTI: valid points only, x y z intensity float32 little-endian, lidar frame
//   lidar_NNNN.label          uint32 per .bin point: SimClass id | (instance & 0xFFFF) << 16
//   calib.txt                 KITTI object calib: P0..P3 = K [I | 0], R0_rect = I, Tr_velo_to_cam, Tr_imu_to_velo = I
//   transforms.yaml           lidar -> camera rigid transform (quaternion q w x y z, translation t x y z)
//   camera_info.yaml          ROS camera_info (image_width/height, camera_matrix, distortion, R, P)
//   poses.txt                 per frame one row: camera -> world 3x4, row-major (KITTI odometry layout)
//   ontology.csv              id,name,r,g,b of the class table
//   manifest.csv              camera frames as rgb+nir items with truth (readable as synthetic:DIR)
// With motion (params.motion.active(): wind and/or camera vibration, sim/motion.hpp), per camera
// frame also
//   camera_NNNN_flow.flo      Middlebury flow, frame k -> k + 1, pixels (wind + vibration)
//   camera_NNNN_moved.png     255 = the visible point moved by the wind between k and k + 1
//   camera_NNNN_displacement.tiff  float32 metres: wind displacement of the visible point from rest
// and once motion.yaml (fps, blow start / end, blower pose, vibration). Frame k is at time k / fps;
// the robot halts while blowing (frameStepM must be 0), so the sequence is §7.4's M frames before
// and N frames after the blower is switched on.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sylva/core/stage_timings.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/sim/camera.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/motion.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::sim {

struct RigGeometry {
  double cameraForwardM = 0.3, cameraHeightM = 1.2, cameraPitchDeg = 5.0;
  double cameraYawDeg = 0.0;  // camera turned left (+) / right (-) about the robot's z axis, after the pitch
  double lidarHeightM = 1.8;
};

struct SimulationParams {
  std::string preset = "forest-trail";              // used when sceneFile is empty
  std::optional<std::filesystem::path> sceneFile;   // YAML description instead of a preset
  std::uint64_t seed = 1;
  int frames = 1;
  double frameStepM = 1.0;
  double startX = 0.0;
  bool camera = true, lidar = true;
  int width = 640, height = 480;
  double hfovDeg = 70.0;
  CameraParams cameraParams;
  std::string lidarModel = "hdl64e";               // LidarModel::preset names
  RigGeometry rig;
  std::optional<std::filesystem::path> spectraDir; // measured spectra; default the baked table
  MotionParams motion;                              // wind + vibration (off by default)
  int externalSensors = 0;  // sensors a FrameHook writes (multicam, stereo); count as selected
  void validate() const;                            // throws sylva::Error("sim.<field>", ...)
};

// Parses "camera,lidar" (also accepts "multicam" and "stereo" names for later sensors by throwing
// a clear "not yet supported" error). Sets params.camera / params.lidar.
void parseSensors(const std::string& list, SimulationParams& params);

// Camera and lidar poses of frame k (world frame) for a scene. With motion.vibration enabled the
// robot body (and so both sensors) carries frame k's vibrationOffset.
struct RigPoses {
  Pose robot, camera, lidar;
};
RigPoses rigPoses(const Scene& scene, const SimulationParams& params, int frame);

// Camera model of the rig (intrinsics from width/height/hfov, pose unset).
CameraModel rigCamera(const SimulationParams& params);

// Calibration files for a camera model and the lidar -> camera transform.
void writeKittiCalib(const std::filesystem::path& path, const CameraModel& camera, const Pose& lidarToCamera);
void writeTransformsYaml(const std::filesystem::path& path, const Pose& lidarToCamera);
void writeCameraInfoYaml(const std::filesystem::path& path, const CameraModel& camera);
// KITTI .bin (valid points only) and .label for a scan, in the same point order.
void writeKittiScan(const std::filesystem::path& binPath, const std::filesystem::path& labelPath, const LidarScan& scan);

struct SimulationResult {
  std::vector<io::DatasetItem> items;  // camera frames
  std::filesystem::path manifest;      // empty when no camera frames
  int frames = 0;
  // One stage, "render": building the scene, rendering and writing every frame (wall ms).
  StageTimings timings;
};

// Called once per frame after the camera and lidar files of that frame are written (other
// sensors' writers, progress output). `scene` is the frame's scene (wind-displaced); `animator`
// gives other sensors their motion truth (renderMotionTruth), frame k + 1's poses come from
// rigPoses(scene, params, k + 1).
struct FrameContext {
  int frame = 0;
  double timeS = 0;
  const Scene& scene;
  const RigPoses& poses;
  const synth::BandTable& table;
  const WindAnimator& animator;
};
using FrameHook = std::function<void(const FrameContext&)>;

SimulationResult writeFrames(const SimulationParams& params, const std::filesystem::path& outDir,
                             const FrameHook& hook = {});

}  // namespace sylva::sim
