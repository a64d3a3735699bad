// sim:DIR — the frames of `sylva synth scene` runs (file names of include/sylva/sim/frames.hpp,
// multicam.hpp, stereo.hpp). Contract: include/sylva/io/frame_dataset.hpp.
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <system_error>

#include "frame_files.hpp"
#include "frame_kinds.hpp"
#include "sylva/core/error.hpp"

namespace sylva::io::detail {
namespace fs = std::filesystem;

namespace {

// <sensor>_<frame>[_<what>].<ext>, frame = 4 digits.
const std::regex& simFileName() {
  static const std::regex re(R"(^(camera|lidar|multicam|stereo)_([0-9]{4})(?:_([a-z0-9_]+))?\.(png|tiff|bin|label|flo)$)");
  return re;
}

// Calibration and run files: role -> file name.
const std::vector<std::pair<std::string, std::string>>& runFiles() {
  static const std::vector<std::pair<std::string, std::string>> files = {
      {"calib.camera_lidar", "calib.txt"},       {"calib.lidar_to_camera", "transforms.yaml"},
      {"calib.camera", "camera_info.yaml"},      {"calib.multicam", "multicam_calib.yaml"},
      {"calib.stereo", "stereo_calib.yaml"},     {"calib.motion", "motion.yaml"},
      {"calib.poses", "poses.txt"},
  };
  return files;
}

bool isRun(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_regular_file(dir / "ontology.csv", ec)) return true;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), simFileName())) return true;
  return false;
}

// Role of one frame file: "camera.rgb", "lidar", "lidar.label", "pmd.a1", "multicam.class", ...
std::string roleOf(const std::string& sensor, const std::string& what, const std::string& ext) {
  if (sensor == "lidar") return ext == "label" ? "lidar.label" : "lidar";
  if (sensor == "multicam" && what.compare(0, 4, "pmd_") == 0) return "pmd." + what.substr(4);
  return sensor + "." + what;
}

SensorSet sensorsOf(const FrameItem& item) {
  SensorSet s;
  if ((hasRole(item, "camera.rgb") && hasRole(item, "camera.nir")) || hasRole(item, "multicam.rgb")) s |= Sensor::Camera;
  if (hasRole(item, "lidar")) s |= Sensor::Lidar;
  if (hasRole(item, "pmd.a1")) s |= Sensor::Pmd;
  if (hasRole(item, "stereo.left") && hasRole(item, "stereo.right")) s |= Sensor::Stereo;
  for (const char* truth : {"camera.class", "camera.truth", "multicam.class", "lidar.label", "pmd.range_truth",
                            "stereo.disparity"})
    if (hasRole(item, truth)) s |= Sensor::Truth;
  if (hasRole(item, "camera.flow") || hasRole(item, "multicam.flow")) s |= Sensor::Motion;
  if (hasRolePrefix(item, "calib.")) s |= Sensor::Calibration;
  return s;
}

void listRun(const fs::path& dir, const std::string& runName, bool prefixIds, FrameDataset& ds) {
  std::map<int, FrameItem> frames;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    std::smatch m;
    if (!std::regex_match(name, m, simFileName())) continue;
    const int k = std::stoi(m[2].str());
    FrameItem& item = frames[k];
    item.files[roleOf(m[1].str(), m[3].str(), m[4].str())] = entry.path();
  }
  if (ec) throw Error(dir.string(), "cannot list folder: " + ec.message());
  for (auto& [k, item] : frames) {
    char number[16];
    std::snprintf(number, sizeof number, "%04d", k);
    item.id = prefixIds ? runName + "/" + number : std::string(number);
    item.group = runName;
    item.frameIndex = k;
    item.tags["run"] = runName;
    for (const auto& [role, file] : runFiles())
      if (fs::is_regular_file(dir / file)) item.files[role] = dir / file;
    item.sensors = sensorsOf(item);
    ds.items.push_back(std::move(item));
  }
}

PixelTruth readPixelTruth(const FrameItem& item, const std::string& prefix, cv::Size size,
                          const std::shared_ptr<const Ontology>& ontology) {
  PixelTruth t;
  if (hasRole(item, prefix + ".class")) {
    t.classes = readPlane(*item.file(prefix + ".class"), kDepth8U, size);
    t.ontology = ontology;
    t.source = item.file(prefix + ".class")->string();
  }
  if (hasRole(item, prefix + ".truth")) {
    t.vegetation = readPlane(*item.file(prefix + ".truth"), kDepth8U, size);
    if (t.source.empty()) t.source = item.file(prefix + ".truth")->string();
  }
  if (hasRole(item, prefix + ".depth")) t.depth = readPlane(*item.file(prefix + ".depth"), kDepth32F, size);
  if (hasRole(item, prefix + ".instance"))
    t.instances = readPlane(*item.file(prefix + ".instance"), kDepth8U | kDepth16U, size);
  return t;
}

MotionTruth readMotionTruth(const FrameItem& item, const std::string& prefix, cv::Size size) {
  MotionTruth m;
  if (hasRole(item, prefix + ".flow")) m.flow = readFlo(*item.file(prefix + ".flow"), size);
  if (hasRole(item, prefix + ".moved")) m.moved = readPlane(*item.file(prefix + ".moved"), kDepth8U, size);
  if (hasRole(item, prefix + ".displacement"))
    m.displacement = readPlane(*item.file(prefix + ".displacement"), kDepth32F, size);
  return m;
}

void addCamera(const FrameDataset& ds, const FrameItem& item, SensorSet wanted, const std::string& prefix,
               const std::string& layout, const std::vector<std::string>& roles, Frame& frame) {
  CameraImage cam = readCamera(item, prefix, layout, roles);
  if (wanted.has(Sensor::Truth)) {
    PixelTruth t = readPixelTruth(item, prefix, cam.image.size(), ds.pixelOntology);
    if (!t.empty()) cam.truth = std::move(t);
  }
  if (wanted.has(Sensor::Motion)) {
    MotionTruth m = readMotionTruth(item, prefix, cam.image.size());
    if (!m.empty()) cam.motion = std::move(m);
  }
  frame.cameras.push_back(std::move(cam));
}

double yamlValue(const CalibrationTable& t, const std::string& key, double fallback) {
  const std::vector<double>* v = t.find(key);
  return v != nullptr && !v->empty() ? v->front() : fallback;
}

void addPmd(const FrameDataset& ds, const FrameItem& item, SensorSet wanted, Frame& frame) {
  PmdSamples pmd;
  for (int k = 0; k < 4; ++k) {
    const std::string role = "pmd.a" + std::to_string(k + 1);
    requireFile(item, role);
    pmd.samples[k] = readPlane(*item.file(role), kDepth32F, k == 0 ? cv::Size() : pmd.samples[0].size());
  }
  pmd.source = item.file("pmd.a1")->string();
  const cv::Size size = pmd.samples[0].size();
  if (hasRole(item, "pmd.depth")) pmd.distance = readPlane(*item.file("pmd.depth"), kDepth32F, size);
  if (hasRole(item, "pmd.amplitude"))
    readPlane(*item.file("pmd.amplitude"), kDepth16U | kDepth32F, size).convertTo(pmd.amplitude, CV_32F);
  if (hasRole(item, "pmd.intensity")) pmd.intensity = readPlane(*item.file("pmd.intensity"), kDepth32F, size);
  if (hasRole(item, "pmd.valid")) pmd.valid = readPlane(*item.file("pmd.valid"), kDepth8U, size);
  if (hasRole(item, "calib.multicam")) {
    // The sensor's constants live in the run's calibration file, needed to decode the samples.
    const CalibrationTable t = readYamlCalibration(*item.file("calib.multicam"), "sim-multicam");
    pmd.modulationHz = yamlValue(t, "modulation_hz", 0.0);
    pmd.integrationMs = yamlValue(t, "integration_ms", 0.0);
    pmd.block = static_cast<int>(yamlValue(t, "registration.block", 0.0));
    pmd.registrationOffsetPx = {static_cast<int>(yamlValue(t, "registration.offset_x", 0.0)),
                                static_cast<int>(yamlValue(t, "registration.offset_y", 0.0))};
  }
  if (wanted.has(Sensor::Truth) && (hasRole(item, "pmd.range_truth") || hasRole(item, "pmd.class"))) {
    PmdTruth t;
    if (hasRole(item, "pmd.range_truth")) t.rangeTruth = readPlane(*item.file("pmd.range_truth"), kDepth32F, size);
    if (hasRole(item, "pmd.class")) t.classes = readPlane(*item.file("pmd.class"), kDepth8U, size);
    t.ontology = ds.pixelOntology;
    pmd.truth = std::move(t);
  }
  frame.pmd = std::move(pmd);
}

void addStereo(const FrameDataset& ds, const FrameItem& item, SensorSet wanted, Frame& frame) {
  const CameraImage left = readCamera(item, "left", "rgb", {"stereo.left"});
  const CameraImage right = readCamera(item, "right", "rgb", {"stereo.right"});
  if (right.image.size() != left.image.size())
    throw Error(right.source, "size differs from the left view " + left.source);
  StereoPair pair;
  pair.left = left.image;
  pair.right = right.image;
  pair.layout = "rgb";
  pair.source = left.source;
  if (hasRole(item, "calib.stereo")) {
    const CalibrationTable t = readYamlCalibration(*item.file("calib.stereo"), "sim-stereo");
    pair.baselineM = yamlValue(t, "baseline_m", 0.0);
    pair.focalPx = yamlValue(t, "camera_matrix", 0.0);
  }
  if (wanted.has(Sensor::Truth)) {
    const cv::Size size = left.image.size();
    StereoTruth t;
    if (hasRole(item, "stereo.disparity")) t.disparity = readPlane(*item.file("stereo.disparity"), kDepth32F, size);
    if (hasRole(item, "stereo.depth")) t.depth = readPlane(*item.file("stereo.depth"), kDepth32F, size);
    if (hasRole(item, "stereo.occlusion")) t.occluded = readPlane(*item.file("stereo.occlusion"), kDepth8U, size);
    if (hasRole(item, "stereo.class")) t.classes = readPlane(*item.file("stereo.class"), kDepth8U, size);
    t.ontology = ds.pixelOntology;
    pair.truth = std::move(t);
  }
  frame.stereo = std::move(pair);
}

void addCalibration(const FrameItem& item, Frame& frame) {
  auto& tables = frame.calibration.tables;
  if (hasRole(item, "calib.camera_lidar"))
    tables["camera_lidar"] = readTextCalibration(*item.file("calib.camera_lidar"), "kitti-object");
  if (hasRole(item, "calib.lidar_to_camera"))
    tables["lidar_to_camera"] = readYamlCalibration(*item.file("calib.lidar_to_camera"), "sim-transforms");
  if (hasRole(item, "calib.camera"))
    tables["camera"] = readYamlCalibration(*item.file("calib.camera"), "ros-camera-info");
  if (hasRole(item, "calib.multicam"))
    tables["multicam"] = readYamlCalibration(*item.file("calib.multicam"), "sim-multicam");
  if (hasRole(item, "calib.stereo"))
    tables["stereo"] = readYamlCalibration(*item.file("calib.stereo"), "sim-stereo");
  if (hasRole(item, "calib.motion")) tables["motion"] = readYamlCalibration(*item.file("calib.motion"), "sim-motion");
  if (hasRole(item, "calib.poses")) {
    CalibrationTable pose;
    pose.format = "pose-3x4";
    pose.source = item.file("calib.poses")->string();
    const auto row = poseRow(*item.file("calib.poses"), item.frameIndex);
    if (!row) throw Error(pose.source, "no pose for frame " + std::to_string(item.frameIndex));
    pose.values["camera_to_world"] = *row;
    tables["pose"] = std::move(pose);
  }
  if (const CalibrationTable* motion = frame.calibration.find("motion")) {
    if (const auto* fps = motion->find("fps"); fps != nullptr && !fps->empty() && fps->front() > 0)
      frame.timeS = item.frameIndex / fps->front();
  }
}

}  // namespace

FrameDataset openSimFrames(const std::string& rest) {
  FrameDataset ds;
  ds.root = rest;
  std::error_code ec;
  if (!fs::is_directory(ds.root, ec)) throw Error(rest, "dataset folder not found");
  std::vector<fs::path> runs;
  if (isRun(ds.root)) {
    runs.push_back(ds.root);
  } else {
    for (const auto& entry : fs::directory_iterator(ds.root, ec))
      if (entry.is_directory() && isRun(entry.path())) runs.push_back(entry.path());
    std::sort(runs.begin(), runs.end());
    if (runs.empty()) throw Error(rest, "no `sylva synth scene` output here or in its subfolders (no ontology.csv, camera_NNNN_* or lidar_NNNN.bin files)");
  }
  const bool nested = runs.size() > 1 || runs.front() != ds.root;
  for (const fs::path& run : runs) {
    const std::string name = run == ds.root ? fs::absolute(run).lexically_normal().filename().string() : run.filename().string();
    listRun(run, name, nested, ds);
  }
  // Every run of one simulator shares the class table; the first run's copy names it.
  ds.pixelOntology = readCsvOntology(runs.front() / "ontology.csv");
  ds.pointOntology = ds.pixelOntology;
  return ds;
}

void loadSimFrame(const FrameDataset& ds, const FrameItem& item, SensorSet wanted, Frame& frame) {
  if (wanted.has(Sensor::Camera)) {
    if (hasRole(item, "camera.rgb") && hasRole(item, "camera.nir")) addCamera(ds, item, wanted, "camera", "rgb+nir", {"camera.rgb", "camera.nir"}, frame);
    if (hasRole(item, "multicam.rgb")) addCamera(ds, item, wanted, "multicam", "rgb", {"multicam.rgb"}, frame);
  }
  if (wanted.has(Sensor::Lidar)) {
    LidarSweep sweep = readSweep(item, "lidar", wanted.has(Sensor::Truth));
    sweep.name = "lidar";
    sweep.ontology = ds.pointOntology;
    frame.scans.push_back(std::move(sweep));
  }
  if (wanted.has(Sensor::Pmd)) addPmd(ds, item, wanted, frame);
  if (wanted.has(Sensor::Stereo)) addStereo(ds, item, wanted, frame);
  if (wanted.has(Sensor::Calibration)) addCalibration(item, frame);
}

}  // namespace sylva::io::detail
