// Frame — what a robot's sensors saw at one moment: camera images, lidar scans, PMD samples, a
// stereo pair, the calibration that ties them, and the ground truth of each modality.
//
// Contract
// - Every part is optional. A frame says what it has: has(Sensor) / sensors(), and each present
//   part is non-empty. Readers (io/frame_dataset.hpp) fill only the parts a caller asked for.
// - Cheap to move and to copy: images are cv::Mat (shared data), clouds are std::vectors (moved),
//   ontologies are shared_ptr<const Ontology>. No file I/O happens here; paths appear only as
//   provenance (`source` fields), so errors downstream can name the file a part came from.
// - Cameras: `cameras` in a fixed order given by the dataset (the reference camera first, e.g.
//   KITTI image_2 before image_3). Band roles, never channel numbers (MultispectralImage); `layout`
//   names the band layout the image was read with ("rgb", "rgb+nir", "cwfid", ...).
// - Pixel truth (per camera, on that camera's pixel grid): `classes` CV_8UC1 / CV_16UC1 / CV_32SC1
//   ids of `ontology` (when the dataset has one); `vegetation` CV_8UC1 255 = vegetation, 0 = other
//   (binary datasets such as CWFID have only this); `depth` CV_32FC1 z-depth in metres (+inf = no
//   surface); `instances` CV_16UC1 / CV_32SC1 (0 = none). Any may be empty.
// - Lidar: `cloud` in the sensor frame (metres, core/point_cloud.hpp); point classes are
//   cloud.labels (semantic ids, low 16 bits of SemanticKITTI words), instance ids in `instances`
//   (same length or empty), their names in `ontology`. `order` states how file order maps onto
//   rings and columns when the cloud is *not* yet organised (cloud.grid set means organised):
//   io/range_image.hpp turns OusterColumnMajor / KittiLaserOrder clouds into range images.
// - PMD (§2.4, calibration/pmd.hpp): the four correlation samples A1..A4 (CV_32FC1, PMD
//   resolution) with their modulation frequency, the colour <-> PMD registration (a PMD pixel covers
//   block x block colour pixels shifted by registrationOffsetPx) and, when the source has them,
//   decoded products and truth (range truth = radial metres along the centre ray, +inf = none).
// - Stereo: a rectified pair, left = reference; disparity d = fx * B / Z pixels (0 = none).
// - Motion truth (per camera, forward to the next frame): flow CV_32FC2 pixels, moved CV_8UC1
//   255 = the wind moved the visible point, displacement CV_32FC1 metres from rest.
// - Calibration: the parsed key -> numbers tables and raw text of every calibration file the frame
//   came with (KITTI "P2: ...", ROS camera_info, RELLIS transforms.yaml, simulator files), keyed by
//   file role; plus a typed slot `rig` for the camera + lidar rig model that the calibration module
//   defines (issue 14, calibration::Rig). Core only forward-declares it, so it never depends on the
//   calibration module; io / calibration fill it.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/ontology.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva {
namespace calibration {
struct Rig;  // camera + lidar rig model: defined by the calibration module (issue 14)
}

// The kinds of part a frame can hold. Values are bits so that a SensorSet can combine them.
enum class Sensor : unsigned {
  Camera = 1u << 0,
  Lidar = 1u << 1,
  Pmd = 1u << 2,
  Stereo = 1u << 3,
  Truth = 1u << 4,        // pixel / point / PMD / stereo truth of the parts that are loaded
  Motion = 1u << 5,       // motion truth of the cameras
  Calibration = 1u << 6,  // calibration tables and raw text
};

// A set of Sensor values (what a frame holds, what a dataset item offers, what a caller wants).
class SensorSet {
 public:
  constexpr SensorSet() = default;
  constexpr SensorSet(Sensor s) : bits_(static_cast<unsigned>(s)) {}  // NOLINT: implicit on purpose
  static constexpr SensorSet all() { return SensorSet(0x7Fu); }
  constexpr bool has(Sensor s) const { return (bits_ & static_cast<unsigned>(s)) != 0; }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr SensorSet operator|(SensorSet o) const { return SensorSet(bits_ | o.bits_); }
  constexpr SensorSet operator&(SensorSet o) const { return SensorSet(bits_ & o.bits_); }
  constexpr SensorSet& operator|=(SensorSet o) { bits_ |= o.bits_; return *this; }
  constexpr bool operator==(const SensorSet&) const = default;
  constexpr unsigned bits() const { return bits_; }

 private:
  constexpr explicit SensorSet(unsigned bits) : bits_(bits) {}
  unsigned bits_ = 0;
};
constexpr SensorSet operator|(Sensor a, Sensor b) { return SensorSet(a) | SensorSet(b); }

// "camera", "lidar", "pmd", "stereo", "truth", "motion", "calibration".
std::string_view sensorName(Sensor sensor) noexcept;
// Names of the members, in the enum's order, joined by ',' ("camera,lidar,truth").
std::string toString(SensorSet set);
// Comma-separated names above, or "all". Throws sylva::Error("sensors", ...) on an unknown name.
SensorSet parseSensorSet(std::string_view list);

struct PixelTruth {
  cv::Mat classes;                          // class ids (8U / 16U / 32S), empty = none
  std::shared_ptr<const Ontology> ontology; // names of `classes` ids, may be null
  cv::Mat vegetation;                       // CV_8UC1 255 = vegetation, empty = none
  cv::Mat depth;                            // CV_32FC1 z-depth, metres, +inf = no surface
  cv::Mat instances;                        // instance ids, 0 = none
  std::string source;                       // file the classes (or vegetation) came from
  bool empty() const noexcept {
    return classes.empty() && vegetation.empty() && depth.empty() && instances.empty();
  }
};

struct MotionTruth {
  cv::Mat flow;          // CV_32FC2, pixels, this frame -> next frame
  cv::Mat moved;         // CV_8UC1, 255 = moved by the wind between this frame and the next
  cv::Mat displacement;  // CV_32FC1, metres, wind displacement from rest
  bool empty() const noexcept { return flow.empty() && moved.empty() && displacement.empty(); }
};

struct CameraImage {
  std::string name;          // dataset's name of the camera: "image_2", "camera", "multicam", ...
  std::string layout;        // band layout it was read with ("rgb", "rgb+nir", "cwfid", ...)
  MultispectralImage image;
  std::optional<PixelTruth> truth;
  std::optional<MotionTruth> motion;
  std::string source;        // first band file
};

// How the points of an unorganised cloud sit on the scanner's rings and columns (file order).
enum class ScanOrder {
  Unknown,            // unorganised or not known (Oakland, PLY, simulator .bin of valid points)
  Organised,          // cloud.grid is set: point i is ring i / cols, column i % cols
  OusterColumnMajor,  // RELLIS-3D Ouster .bin: point i is ring i % rows of column i / rows
  KittiLaserOrder,    // KITTI HDL-64E .bin: laser by laser, top laser first (io::kittiRangeImage)
};
std::string_view scanOrderName(ScanOrder order) noexcept;  // "unknown", "organised", ...

struct LidarSweep {
  std::string name;                         // "velodyne", "os1", "lidar", ...
  std::string model;                        // scanner when known: "os1-64", "hdl64e", ... or empty
  PointCloud cloud;                         // labels = semantic ids when truth was loaded
  ScanOrder order = ScanOrder::Unknown;
  GridShape scanGrid;                       // rings x columns of the scanner when known (64 x 2048)
  std::vector<std::uint32_t> instances;     // instance ids per point, empty = none
  std::shared_ptr<const Ontology> ontology; // names of cloud.labels ids, may be null
  std::string source;                       // the scan file
};

struct PmdTruth {
  cv::Mat rangeTruth;  // CV_32FC1 radial metres along the centre ray, +inf = none
  cv::Mat classes;     // CV_8UC1 majority class of the covered colour block
  std::shared_ptr<const Ontology> ontology;
};

struct PmdSamples {
  std::array<cv::Mat, 4> samples;   // A1..A4, CV_32FC1 (electrons for the simulator)
  double modulationHz = 0.0;        // > 0 when known
  double integrationMs = 0.0;       // 0 = unknown
  int block = 0;                    // colour pixels per PMD pixel side (10 on the MultiCam), 0 = unknown
  cv::Point registrationOffsetPx{0, 0};
  cv::Mat distance, amplitude, intensity, valid;  // decoded products when the source has them
  std::optional<PmdTruth> truth;
  std::string source;               // file of A1
  cv::Size size() const { return samples[0].size(); }
};

struct StereoTruth {
  cv::Mat disparity;   // CV_32FC1 pixels of the left view, 0 = none
  cv::Mat depth;       // CV_32FC1 z-depth of the left view, metres, +inf = none
  cv::Mat occluded;    // CV_8UC1 255 = left pixel not visible in the right view
  cv::Mat classes;     // left-view class ids
  std::shared_ptr<const Ontology> ontology;
};

struct StereoPair {
  MultispectralImage left, right;   // rectified; left = reference
  std::string layout;               // band layout of both views
  double baselineM = 0.0;           // > 0 when known
  double focalPx = 0.0;             // fx of the rectified pair, > 0 when known
  std::optional<StereoTruth> truth;
  std::string source;               // the left image file
};

// One calibration file: its raw text and the numeric rows it holds, keyed as in the file
// ("P2" -> 12 numbers, "Tr_velo_to_cam" -> 12, "camera_matrix.data" -> 9 for YAML files).
struct CalibrationTable {
  std::string format;  // "kitti-object", "kitti-odometry", "ros-camera-info", "rellis-transforms",
                       // "rellis-camera-info", "sim-multicam", "sim-stereo", ...
  std::string source;  // the file
  std::string text;    // raw content
  std::map<std::string, std::vector<double>> values;
  // values[key] or nullptr.
  const std::vector<double>* find(const std::string& key) const noexcept;
};

struct Calibration {
  std::map<std::string, CalibrationTable> tables;   // by role: "camera_lidar", "camera", ...
  std::shared_ptr<const calibration::Rig> rig;      // typed rig model (calibration module), may be null
  bool empty() const noexcept { return tables.empty() && !rig; }
  const CalibrationTable* find(const std::string& role) const noexcept;
};

struct Frame {
  std::string id;                 // dataset item id
  double timeS = std::numeric_limits<double>::quiet_NaN();  // capture time when known
  std::vector<CameraImage> cameras;
  std::vector<LidarSweep> scans;
  std::optional<PmdSamples> pmd;
  std::optional<StereoPair> stereo;
  Calibration calibration;

  // What the frame holds: Camera / Lidar / Pmd / Stereo when present; Truth when any loaded part
  // carries truth; Motion when a camera has motion truth; Calibration when tables or rig exist.
  SensorSet sensors() const;
  bool has(Sensor sensor) const { return sensors().has(sensor); }
  // The camera / scan of that name, or the first one for an empty name; nullptr when absent.
  const CameraImage* camera(std::string_view name = {}) const noexcept;
  const LidarSweep* scan(std::string_view name = {}) const noexcept;
};

}  // namespace sylva
