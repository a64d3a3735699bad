#include "sylva/sim/frames.hpp"

#include <opencv2/core.hpp>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"

namespace sylva::sim {
namespace {

std::string frameName(int k) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", k);
  return buf;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12e", v);
  return buf;
}

// 3x4 [R | t] row-major.
std::string rowMajor34(const Pose& p) {
  std::string s;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) s += num(p.R.m[i][j]) + " ";
    s += num(p.t[i]);
    if (i < 2) s += " ";
  }
  return s;
}

std::string kMatrix34(const CameraModel& c) {
  const double P[12] = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
  std::string s;
  for (int i = 0; i < 12; ++i) s += num(P[i]) + (i < 11 ? " " : "");
  return s;
}

}  // namespace

void SimulationParams::validate() const {
  if (frames < 1 || frames > 100000) throw Error("sim.frames", "must be in [1, 100000]");
  if (!(frameStepM >= 0) || !std::isfinite(frameStepM)) throw Error("sim.frameStepM", "must be >= 0");
  if (!std::isfinite(startX)) throw Error("sim.startX", "must be finite");
  if (!camera && !lidar && externalSensors <= 0) throw Error("sim.sensors", "no sensor selected");
  if (width < 16 || width > 8192 || height < 16 || height > 8192) throw Error("sim.width", "image size must be in [16, 8192]");
  if (!(hfovDeg > 1 && hfovDeg < 170)) throw Error("sim.hfovDeg", "must be in (1, 170)");
  if (!(rig.cameraHeightM > 0) || !(rig.lidarHeightM > 0)) throw Error("sim.rig", "sensor heights must be positive");
  cameraParams.validate();
  LidarModel::preset(lidarModel).validate();
  motion.validate();
  if (motion.wind.enabled && frameStepM != 0)
    throw Error("sim.frameStepM", "must be 0 while the blower runs: the robot halts to test vegetation (§7.4)");
}

void parseSensors(const std::string& list, SimulationParams& params) {
  params.camera = params.lidar = false;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "camera") params.camera = true;
    else if (item == "lidar") params.lidar = true;
    else if (item == "multicam" || item == "stereo")
      throw Error("sim.sensors", "sensor '" + item + "' is not supported yet (camera, lidar)");
    else
      throw Error("sim.sensors", "unknown sensor '" + item + "' (camera, lidar)");
  }
  if (!params.camera && !params.lidar) throw Error("sim.sensors", "no sensor selected");
}

CameraModel rigCamera(const SimulationParams& params) {
  return CameraModel::fromFov(params.width, params.height, params.hfovDeg);
}

RigPoses rigPoses(const Scene& scene, const SimulationParams& params, int frame) {
  const float x = static_cast<float>(params.startX + frame * params.frameStepM);
  float heading = 0;
  const Vec3 c = scene.trail().centreAt(x, &heading);
  RigPoses p;
  p.robot.R = Mat3::rotZ(heading);
  p.robot.t = {c.x, c.y, scene.terrain().heightAt(c.x, c.y)};
  // OpenCV camera axes in the robot frame: x_cam = -y, y_cam = -z, z_cam = +x; then pitch down.
  Mat3 M;
  M.m[0][0] = 0; M.m[0][1] = 0; M.m[0][2] = 1;
  M.m[1][0] = -1; M.m[1][1] = 0; M.m[1][2] = 0;
  M.m[2][0] = 0; M.m[2][1] = -1; M.m[2][2] = 0;
  Pose camInRobot{Mat3::rotZ(static_cast<float>(params.rig.cameraYawDeg * M_PI / 180.0)) *
                      Mat3::rotY(static_cast<float>(params.rig.cameraPitchDeg * M_PI / 180.0)) * M,
                  {static_cast<float>(params.rig.cameraForwardM), 0, static_cast<float>(params.rig.cameraHeightM)}};
  Pose lidarInRobot{Mat3{}, {0, 0, static_cast<float>(params.rig.lidarHeightM)}};
  p.robot = p.robot * vibrationOffset(params.motion.vibration, params.seed, frame);
  p.camera = p.robot * camInRobot;
  p.lidar = p.robot * lidarInRobot;
  return p;
}

void writeKittiCalib(const std::filesystem::path& path, const CameraModel& camera, const Pose& lidarToCamera) {
  const std::string P = kMatrix34(camera);
  std::string s;
  for (int i = 0; i < 4; ++i) s += "P" + std::to_string(i) + ": " + P + "\n";
  s += "R0_rect:";
  for (int i = 0; i < 9; ++i) s += " " + num(i % 4 == 0 ? 1.0 : 0.0);
  s += "\nTr_velo_to_cam: " + rowMajor34(lidarToCamera) + "\n";
  s += "Tr_imu_to_velo: " + rowMajor34(Pose{}) + "\n";
  io::writeFileAtomic(path, s);
}

void writeTransformsYaml(const std::filesystem::path& path, const Pose& T) {
  // Rotation matrix -> unit quaternion (Shepperd's method, numerically stable branch).
  const auto& m = T.R.m;
  double w, x, y, z;
  const double tr = m[0][0] + m[1][1] + m[2][2];
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    w = 0.25 * s; x = (m[2][1] - m[1][2]) / s; y = (m[0][2] - m[2][0]) / s; z = (m[1][0] - m[0][1]) / s;
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double s = std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2;
    w = (m[2][1] - m[1][2]) / s; x = 0.25 * s; y = (m[0][1] + m[1][0]) / s; z = (m[0][2] + m[2][0]) / s;
  } else if (m[1][1] > m[2][2]) {
    const double s = std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2;
    w = (m[0][2] - m[2][0]) / s; x = (m[0][1] + m[1][0]) / s; y = 0.25 * s; z = (m[1][2] + m[2][1]) / s;
  } else {
    const double s = std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2;
    w = (m[1][0] - m[0][1]) / s; x = (m[0][2] + m[2][0]) / s; y = (m[1][2] + m[2][1]) / s; z = 0.25 * s;
  }
  std::string s = "# sylva simulator: rigid transform mapping lidar-frame points into the camera frame\n"
                  "# (p_camera = R(q) p_lidar + t), same as Tr_velo_to_cam in calib.txt.\n";
  s += "lidar-camera:\n  q:\n    w: " + num(w) + "\n    x: " + num(x) + "\n    y: " + num(y) + "\n    z: " + num(z) +
       "\n  t:\n    x: " + num(T.t.x) + "\n    y: " + num(T.t.y) + "\n    z: " + num(T.t.z) + "\n";
  io::writeFileAtomic(path, s);
}

void writeCameraInfoYaml(const std::filesystem::path& path, const CameraModel& c) {
  auto list = [](std::initializer_list<double> v) {
    std::string s = "[";
    bool first = true;
    for (double d : v) {
      s += (first ? "" : ", ") + num(d);
      first = false;
    }
    return s + "]";
  };
  std::string s;
  s += "image_width: " + std::to_string(c.width) + "\nimage_height: " + std::to_string(c.height) + "\n";
  s += "camera_name: sylva_sim_camera\n";
  s += "camera_matrix:\n  rows: 3\n  cols: 3\n  data: " + list({c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}) + "\n";
  s += "distortion_model: plumb_bob\n";
  s += "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: " + list({0, 0, 0, 0, 0}) + "\n";
  s += "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: " + list({1, 0, 0, 0, 1, 0, 0, 0, 1}) + "\n";
  s += "projection_matrix:\n  rows: 3\n  cols: 4\n  data: " + list({c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0}) + "\n";
  io::writeFileAtomic(path, s);
}

void writeKittiScan(const std::filesystem::path& binPath, const std::filesystem::path& labelPath, const LidarScan& scan) {
  static_assert(std::endian::native == std::endian::little, "KITTI files are little-endian");
  const PointCloud& pc = scan.cloud;
  std::string bin, lab;
  bin.reserve(pc.size() * 16);
  lab.reserve(pc.size() * 4);
  const int cols = pc.grid.cols > 0 ? pc.grid.cols : 1;
  for (std::size_t i = 0; i < pc.size(); ++i) {
    if (!pc.isValid(i)) continue;
    const float v[4] = {pc.x[i], pc.y[i], pc.z[i], pc.hasIntensity() ? pc.intensity[i] : 0.0f};
    bin.append(reinterpret_cast<const char*>(v), sizeof v);
    std::uint32_t inst = 0;
    if (!scan.instanceIds.empty())
      inst = static_cast<std::uint32_t>(scan.instanceIds.at<std::int32_t>(static_cast<int>(i) / cols, static_cast<int>(i) % cols));
    const std::uint32_t label = (pc.hasLabels() ? pc.labels[i] & 0xFFFFu : 0u) | ((inst & 0xFFFFu) << 16);
    lab.append(reinterpret_cast<const char*>(&label), sizeof label);
  }
  io::writeFileAtomic(binPath, bin);
  io::writeFileAtomic(labelPath, lab);
}

SimulationResult writeFrames(const SimulationParams& params, const std::filesystem::path& outDir, const FrameHook& hook) {
  params.validate();
  const SceneDescription desc = params.sceneFile ? loadSceneDescription(*params.sceneFile) : presetDescription(params.preset);
  const synth::BandTable table =
      params.spectraDir ? synth::SpectralLibrary::load(*params.spectraDir).integrate() : synth::bakedBandTable();
  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = buildScene(desc, params.seed);
  LidarModel lidar = LidarModel::preset(params.lidarModel);
  CameraModel camera = rigCamera(params);
  const MotionParams& motion = params.motion;
  CameraParams cameraParams = params.cameraParams;
  // Static foliage renders the same leaves in every frame of a motion sequence.
  if (motion.active() && cameraParams.leafFrame < 0) cameraParams.leafFrame = 0;
  std::optional<WindAnimator> animator;
  {
    SimulationParams still = params;
    still.motion.vibration.enabled = false;
    animator.emplace(scene, motion, rigPoses(scene, still, 0).robot, params.seed);
  }

  SimulationResult result;
  std::string poses;
  for (int k = 0; k < params.frames; ++k) {
    const RigPoses rp = rigPoses(scene, params, k);
    const std::string f = frameName(k);
    const double timeS = motion.timeOfFrame(k);
    std::optional<Scene> moved;
    if (motion.wind.enabled) moved.emplace(animator->sceneAt(timeS));
    const Scene& frameScene = moved ? *moved : scene;
    poses += rowMajor34(rp.camera) + "\n";
    if (params.camera) {
      camera.pose = rp.camera;
      const CameraFrame cf = renderCamera(frameScene, camera, cameraParams, table, params.seed, static_cast<std::uint64_t>(k));
      const int depth = cf.image.sourceMax() > 255.0 ? CV_16U : CV_8U;
      auto plane = [&](Band b) {
        cv::Mat out;
        cf.image.band(b).convertTo(out, depth);
        return out;
      };
      cv::Mat rgb, inst16;
      cv::merge(std::vector<cv::Mat>{plane(Band::Blue), plane(Band::Green), plane(Band::Red)}, rgb);
      cf.instanceIds.convertTo(inst16, CV_16U);  // saturates above 65535
      io::DatasetItem item;
      item.id = "camera_" + f;
      item.layout = "rgb+nir";
      item.files = {outDir / (item.id + "_rgb.png"), outDir / (item.id + "_nir.png")};
      item.truth = outDir / (item.id + "_truth.png");
      item.truthEncoding = io::TruthEncoding::VegIs255;
      item.group = std::string(synth::lightingName(params.cameraParams.lighting));
      io::writeImageAtomic(item.files[0], rgb);
      io::writeImageAtomic(item.files[1], plane(Band::Nir));
      io::writeImageAtomic(outDir / (item.id + "_labels.png"), simOntology().colorize(cf.classIds));
      io::writeImageAtomic(outDir / (item.id + "_class.png"), cf.classIds);
      io::writeImageAtomic(outDir / (item.id + "_instance.png"), inst16);
      io::writeImageAtomic(outDir / (item.id + "_depth.tiff"), cf.depth);
      io::writeImageAtomic(item.truth, cf.vegetationMask);
      if (motion.active()) {
        CameraModel next = camera;
        next.pose = rigPoses(scene, params, k + 1).camera;
        const MotionTruth mt = renderMotionTruth(frameScene, *animator, motion, camera, next, cameraParams, params.seed, k);
        writeFlo(outDir / (item.id + "_flow.flo"), mt.flow);
        io::writeImageAtomic(outDir / (item.id + "_moved.png"), mt.moved);
        io::writeImageAtomic(outDir / (item.id + "_displacement.tiff"), mt.windOffset);
      }
      result.items.push_back(std::move(item));
    }
    if (params.lidar) {
      lidar.pose = rp.lidar;
      const LidarScan scan = renderLidar(frameScene, lidar, table, params.seed, static_cast<std::uint64_t>(k));
      writeKittiScan(outDir / ("lidar_" + f + ".bin"), outDir / ("lidar_" + f + ".label"), scan);
    }
    if (hook) hook(FrameContext{k, timeS, frameScene, rp, table, *animator});
    ++result.frames;
  }
  // Calibration is static (one rigid rig; vibration moves both sensors together).
  const RigPoses rp0 = rigPoses(scene, params, 0);
  const Pose lidarToCamera = rp0.camera.inverse() * rp0.lidar;
  writeKittiCalib(outDir / "calib.txt", camera, lidarToCamera);
  writeTransformsYaml(outDir / "transforms.yaml", lidarToCamera);
  writeCameraInfoYaml(outDir / "camera_info.yaml", camera);
  io::writeFileAtomic(outDir / "poses.txt", poses);
  if (motion.active()) {
    const Pose b = animator->blowerPose();
    std::string m = "# sylva simulator: motion sequence (docs/simulator.md, \"Wind and vibration\")\n";
    m += "fps: " + num(motion.fps) + "\nframes: " + std::to_string(params.frames) + "\n";
    m += "wind:\n  enabled: " + std::string(motion.wind.enabled ? "true" : "false") +
         "\n  start_frame: " + std::to_string(motion.wind.startFrame) +
         "\n  start_s: " + num(motion.timeOfFrame(motion.wind.startFrame)) +
         "\n  end_s: " + num(motion.timeOfFrame(motion.wind.startFrame) + motion.wind.durationS) +
         "\n  strength: " + num(motion.wind.strength) + "\n  plants: " + std::to_string(animator->plants().size()) +
         "\n  blower_to_world: [" + rowMajor34(b) + "]\n";
    m += "vibration:\n  enabled: " + std::string(motion.vibration.enabled ? "true" : "false") +
         "\n  rotation_mrad: " + num(motion.vibration.rotationMrad) + "\n  translation_m: " + num(motion.vibration.translationM) + "\n";
    m += "moved_threshold_m: " + num(motion.movedThresholdM) + "\n";
    io::writeFileAtomic(outDir / "motion.yaml", m);
  }
  std::string onto = "id,name,r,g,b\n";
  for (const OntologyClass& c : simOntology().classes())
    onto += std::to_string(c.id) + "," + c.name + "," + std::to_string(c.colorBgr[2]) + "," +
            std::to_string(c.colorBgr[1]) + "," + std::to_string(c.colorBgr[0]) + "\n";
  io::writeFileAtomic(outDir / "ontology.csv", onto);
  if (!result.items.empty()) {
    result.manifest = outDir / "manifest.csv";
    io::writeManifest(result.manifest, result.items);
  }
  result.timings.record("render", millisecondsSince(t0));
  return result;
}

}  // namespace sylva::sim
