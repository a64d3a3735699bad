// Camera + lidar driving datasets as frame datasets: kitti:DIR (object layout), semantickitti:DIR
// (odometry layout) and rellis:DIR (RELLIS-3D). Contract: include/sylva/io/frame_dataset.hpp.
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "frame_files.hpp"
#include "frame_kinds.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/cloud_dataset.hpp"

namespace sylva::io::detail {
namespace fs = std::filesystem;

namespace {

void requireFolder(const std::string& rest) {
  std::error_code ec;
  if (!fs::is_directory(rest, ec)) throw Error(rest, "dataset folder not found");
}

// Items of one KITTI-style folder set: the union of stems over (sub-folder, extension, role).
struct FolderRole {
  const char* folder;
  const char* ext;
  const char* role;
};

std::map<std::string, FrameItem> itemsByStem(const fs::path& base, const std::vector<FolderRole>& roles) {
  std::map<std::string, FrameItem> items;
  for (const FolderRole& r : roles)
    for (const auto& [stem, path] : filesByStem(base / r.folder, r.ext)) items[stem].files[r.role] = path;
  return items;
}

SensorSet driveSensors(const FrameItem& item) {
  SensorSet s;
  if (hasRole(item, "camera.image_2") || hasRole(item, "camera.image_3") || hasRole(item, "camera.rgb"))
    s |= Sensor::Camera;
  if (hasRole(item, "lidar")) s |= Sensor::Lidar;
  if (hasRole(item, "lidar.label") || hasRole(item, "camera.class")) s |= Sensor::Truth;
  if (hasRolePrefix(item, "calib")) s |= Sensor::Calibration;
  // A rectified stereo pair needs both views and the calibration that gives the baseline.
  if (hasRole(item, "camera.image_2") && hasRole(item, "camera.image_3") && hasRole(item, "calib"))
    s |= Sensor::Stereo;
  return s;
}

LidarSweep hdl64Sweep(const FrameDataset& ds, const FrameItem& item, bool truth) {
  LidarSweep sweep = readSweep(item, "lidar", truth);
  sweep.name = "velodyne";
  sweep.model = "hdl64e";
  sweep.order = ScanOrder::KittiLaserOrder;
  sweep.scanGrid = {64, 2048};
  sweep.ontology = ds.pointOntology;
  return sweep;
}

// The rectified pair image_2 / image_3: baseline from the projection matrices P2 and P3
// (P = K [I | t], t_x = P[3] / fx, so B = (P2[3] - P3[3]) / fx).
void addKittiStereo(const Frame& frameSoFar, const FrameItem& item, const CalibrationTable& calib, Frame& frame) {
  const CameraImage* left = frameSoFar.camera("image_2");
  const CameraImage* right = frameSoFar.camera("image_3");
  CameraImage l, r;
  if (left == nullptr) l = readCamera(item, "image_2", "rgb", {"camera.image_2"});
  if (right == nullptr) r = readCamera(item, "image_3", "rgb", {"camera.image_3"});
  if (left == nullptr) left = &l;
  if (right == nullptr) right = &r;
  if (left->image.size() != right->image.size())
    throw Error(right->source, "size differs from the left view " + left->source);
  const std::vector<double>* p2 = calib.find("P2");
  const std::vector<double>* p3 = calib.find("P3");
  if (p2 == nullptr || p3 == nullptr || p2->size() != 12 || p3->size() != 12 || (*p2)[0] <= 0)
    throw Error(calib.source, "expected P2 and P3 with 12 numbers each for the stereo baseline");
  StereoPair pair;
  pair.left = left->image;
  pair.right = right->image;
  pair.layout = "rgb";
  pair.focalPx = (*p2)[0];
  pair.baselineM = ((*p2)[3] - (*p3)[3]) / (*p2)[0];
  pair.source = left->source;
  frame.stereo = std::move(pair);
}

}  // namespace

// ---- kitti: object layout ---------------------------------------------------------------------

FrameDataset openKittiFrames(const std::string& rest) {
  requireFolder(rest);
  FrameDataset ds;
  ds.root = rest;
  auto items = itemsByStem(ds.root, {{"image_2", ".png", "camera.image_2"},
                                     {"image_3", ".png", "camera.image_3"},
                                     {"velodyne", ".bin", "lidar"},
                                     {"calib", ".txt", "calib"},
                                     {"label_2", ".txt", "objects"}});
  for (auto& [stem, item] : items) {
    item.id = stem;
    item.sensors = driveSensors(item);
    ds.items.push_back(std::move(item));
  }
  return ds;
}

void loadKittiFrame(const FrameDataset& ds, const FrameItem& item, SensorSet wanted, Frame& frame) {
  if (wanted.has(Sensor::Camera)) {
    for (const char* cam : {"image_2", "image_3"})
      if (hasRole(item, std::string("camera.") + cam))
        frame.cameras.push_back(readCamera(item, cam, "rgb", {std::string("camera.") + cam}));
  }
  if (wanted.has(Sensor::Lidar)) frame.scans.push_back(hdl64Sweep(ds, item, false));
  if (wanted.has(Sensor::Calibration) || wanted.has(Sensor::Stereo)) {
    const CalibrationTable calib = readTextCalibration(*item.file("calib"), "kitti-object");
    if (wanted.has(Sensor::Stereo)) addKittiStereo(frame, item, calib, frame);
    if (wanted.has(Sensor::Calibration)) frame.calibration.tables["camera_lidar"] = calib;
  }
}

// ---- semantickitti: odometry layout -----------------------------------------------------------

FrameDataset openSemanticKittiFrames(const std::string& rest) {
  requireFolder(rest);
  FrameDataset ds;
  ds.root = rest;
  const fs::path sequences = ds.root / "sequences";
  std::error_code ec;
  if (!fs::is_directory(sequences, ec)) throw Error(sequences.string(), "folder not found (expected sequences/NN/...)");
  std::set<std::string> seqs;
  for (const auto& entry : fs::directory_iterator(sequences, ec))
    if (entry.is_directory()) seqs.insert(entry.path().filename().string());
  for (const std::string& seq : seqs) {
    const fs::path dir = sequences / seq;
    auto items = itemsByStem(dir, {{"image_2", ".png", "camera.image_2"},
                                   {"image_3", ".png", "camera.image_3"},
                                   {"velodyne", ".bin", "lidar"},
                                   {"labels", ".label", "lidar.label"}});
    for (auto& [stem, item] : items) {
      item.id = seq + "/" + stem;
      item.group = seq;
      try {
        item.frameIndex = std::stoi(stem);
      } catch (const std::exception&) {
        item.frameIndex = -1;
      }
      for (const auto& [role, file] : {std::pair{"calib", "calib.txt"}, {"calib.poses", "poses.txt"},
                                       {"calib.times", "times.txt"}})
        if (fs::is_regular_file(dir / file)) item.files[role] = dir / file;
      item.sensors = driveSensors(item);
      ds.items.push_back(std::move(item));
    }
  }
  ds.pointOntology = readYamlOntology(ds.root / "semantic-kitti.yaml");
  return ds;
}

void loadSemanticKittiFrame(const FrameDataset& ds, const FrameItem& item, SensorSet wanted, Frame& frame) {
  if (wanted.has(Sensor::Camera)) {
    for (const char* cam : {"image_2", "image_3"})
      if (hasRole(item, std::string("camera.") + cam))
        frame.cameras.push_back(readCamera(item, cam, "rgb", {std::string("camera.") + cam}));
  }
  if (wanted.has(Sensor::Lidar)) frame.scans.push_back(hdl64Sweep(ds, item, wanted.has(Sensor::Truth)));
  if (!wanted.has(Sensor::Calibration) && !wanted.has(Sensor::Stereo)) return;
  const CalibrationTable calib = readTextCalibration(*item.file("calib"), "kitti-odometry");
  if (wanted.has(Sensor::Stereo)) addKittiStereo(frame, item, calib, frame);
  if (!wanted.has(Sensor::Calibration)) return;
  frame.calibration.tables["camera_lidar"] = calib;
  // poses.txt / times.txt hold one line per scan of the whole sequence; line k is frame k.
  if (item.frameIndex < 0) return;
  if (hasRole(item, "calib.poses")) {
    if (const auto row = poseRow(*item.file("calib.poses"), item.frameIndex)) {
      CalibrationTable pose;
      pose.format = "pose-3x4";
      pose.source = item.file("calib.poses")->string();
      pose.values["camera_to_world"] = *row;
      frame.calibration.tables["pose"] = std::move(pose);
    }
  }
  if (hasRole(item, "calib.times")) {
    if (const auto line = lineOf(*item.file("calib.times"), item.frameIndex)) {
      try {
        frame.timeS = std::stod(*line);
      } catch (const std::exception&) {
        throw Error(item.file("calib.times")->string() + ":" + std::to_string(item.frameIndex + 1), "not a time in seconds");
      }
    }
  }
}

// ---- rellis: RELLIS-3D ------------------------------------------------------------------------

FrameDataset openRellisFrames(const std::string& rest) {
  // The scans are exactly the items of the cloud dataset rellis:DIR, so both views split alike.
  const CloudDataset clouds = openCloudDataset("rellis:" + rest);
  FrameDataset ds;
  ds.root = clouds.root;
  ds.pointOntology = readYamlOntology(ds.root / "rellis_ontology.yaml");
  ds.pixelOntology = ds.pointOntology;  // RELLIS image and scan labels share the ids
  // Camera frames are named frame<stem>-<timestamp>.jpg with the label image as .png beside them.
  const auto jpgs = filesByStem(ds.root, ".jpg");
  const auto pngs = filesByStem(ds.root, ".png");
  for (const CloudItem& ci : clouds.items) {
    FrameItem item;
    item.id = ci.id;
    item.files["lidar"] = ci.cloud;
    item.files["lidar.label"] = ci.labels;
    const std::string prefix = "frame" + ci.id + "-";
    for (const auto& [stem, path] : jpgs) {
      if (stem.compare(0, prefix.size(), prefix) != 0) continue;
      item.files["camera.rgb"] = path;
      if (const auto png = pngs.find(stem); png != pngs.end()) item.files["camera.class"] = png->second;
      break;
    }
    if (fs::is_regular_file(ds.root / "camera_info.txt")) item.files["calib.camera"] = ds.root / "camera_info.txt";
    if (fs::is_regular_file(ds.root / "transforms.yaml")) item.files["calib.lidar_to_camera"] = ds.root / "transforms.yaml";
    item.sensors = driveSensors(item);
    ds.items.push_back(std::move(item));
  }
  return ds;
}

void loadRellisFrame(const FrameDataset& ds, const FrameItem& item, SensorSet wanted, Frame& frame) {
  if (wanted.has(Sensor::Camera) && hasRole(item, "camera.rgb")) {
    CameraImage cam = readCamera(item, "pylon", "rgb", {"camera.rgb"});
    if (wanted.has(Sensor::Truth) && hasRole(item, "camera.class")) {
      PixelTruth t;
      t.classes = readPlane(*item.file("camera.class"), kDepth8U | kDepth16U, cam.image.size());
      t.ontology = ds.pixelOntology;
      t.source = item.file("camera.class")->string();
      cam.truth = std::move(t);
    }
    frame.cameras.push_back(std::move(cam));
  }
  if (wanted.has(Sensor::Lidar)) {
    LidarSweep sweep = readSweep(item, "lidar", wanted.has(Sensor::Truth));
    sweep.name = "os1";
    sweep.model = "os1-64";
    sweep.order = ScanOrder::OusterColumnMajor;
    sweep.scanGrid = {64, 2048};
    sweep.ontology = ds.pointOntology;
    frame.scans.push_back(std::move(sweep));
  }
  if (wanted.has(Sensor::Calibration)) {
    if (hasRole(item, "calib.camera"))
      frame.calibration.tables["camera"] = readTextCalibration(*item.file("calib.camera"), "rellis-camera-info");
    if (hasRole(item, "calib.lidar_to_camera"))
      frame.calibration.tables["lidar_to_camera"] =
          readYamlCalibration(*item.file("calib.lidar_to_camera"), "rellis-transforms");
  }
}

}  // namespace sylva::io::detail
