// Detector — one interface for every vegetation detection method, so that the CLI
// (`sylva detect vegetation --method SPEC`) and the evaluation (`sylva eval vegetation --methods
// SPEC,SPEC,...`) treat index thresholds and the spreading detector alike.
//
// Contract
// - detect() is const and thread-safe; one virtual call per image (never per pixel).
// - Multi-sensor frames (core/frame.hpp): sensors() declares the parts of a Frame a detector needs
//   (default: Sensor::Camera); detectFrame(frame) receives them. The default detectFrame runs
//   detect() on the frame's first camera image, so image-only detectors need nothing else. A
//   detector that needs more (camera + lidar, PMD) overrides both. detectFrame throws
//   sylva::Error(frame id, "needs ... (frame has ...)") when a declared part is missing;
//   requireSensors(frame, set) is that check for overriding detectors.
// - VegetationDetection::mask is CV_8UC1 of the image size, 0 / 255 (255 = vegetation).
//   score is optional (empty or CV_32FC1, NaN where undefined). debug holds named intermediate
//   products: masks (CV_8UC1, 0/255) and maps (CV_32FC1, shown over [lo, hi], NaN-aware).
//   info is a JSON object of per-image facts: "threshold" (index methods), "iterations",
//   "stage_ms" {...} (spreading), ...
// - Errors: a spec that does not parse throws sylva::Error(spec, "... (valid: ...)"), naming the
//   spec and listing the grammar; a band the method needs but the image lacks throws from detect().
//
// Method spec grammar (case-insensitive; no spaces; several specs are joined by ',' in lists):
//   index:NAME              NAME = any index of spectral/indices.hpp, at its default threshold
//                           (defaultIndexThreshold(): ndvi 0.3, ipvi 0.65, rvi 13/7, mndvi 0.956,
//                           vinorm 0.956/0.3, exgr 0, every other index Otsu)
//   index:NAME@T            fixed threshold T (vegetation where index >= T; <= for cive)
//   index:NAME@otsu         per-image Otsu threshold on the index's finite values
//   index:vinorm@M/N        VI_norm with one threshold per branch: M where the MNDVI branch is
//                           taken (normalised red > T_expo), N where the NDVI branch is taken
//   seed                    the two-index rule of §6.4 step 1 (NDVI >= 0.429 AND MNDVI >= 0.961)
//   seed@TAU/ETA            the same rule with other thresholds
//   spreading               the spreading detector of §6.4 (vegetation/spreading_detector.hpp),
//                           parameters from DetectorConfig::spreading (a params file and
//                           `--set spreading.key=value` overrides in the CLI); debug images
//                           "seed", "vision", "spectral" (masks) and "texture" (T_R map, [0, 1])
//   spreading@K=V[/K=V...]  the same with SpreadingParams overrides on top of the configuration
//                           (keys as SpreadingParams::applyOverride takes them, case-sensitive),
//                           e.g. spreading@useMndvi=false, spreading@spreadScale=1.8/autoSpreadScale=false
//   spreading@params=FILE   the spreading parameter file FILE (loadSpreadingParams(), over the
//                           configuration); FILE is the rest of the spec and may contain '/'.
//                           Keys before it apply on top of the file: spreading@useMndvi=false/params=FILE
//   Spreading detections carry score = SpreadingResult::score (2^-k for a pixel that joined in
//   round k, 1 for seeds, 0 never).
// Thresholds are finite decimal numbers ("0.3", "-0.05", "1e-2"). The two-value forms use '/'
// because ',' separates specs in lists.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sylva/core/frame.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/vegetation/index_detector.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::vegetation {

struct DebugImage {
  std::string name;  // file-name friendly: "seed", "vision", "spectral", "texture", ...
  cv::Mat image;     // CV_8UC1 0/255 mask or CV_32FC1 map
  // Display range of a CV_32FC1 map; lo >= hi means "choose from the data" (1st..99th percentile).
  double lo = 0.0, hi = 0.0;
};

struct VegetationDetection {
  cv::Mat mask;                     // CV_8UC1, 255 = vegetation
  cv::Mat score;                    // optional CV_32FC1 (e.g. the index map)
  std::vector<DebugImage> debug;    // intermediate products, in a fixed order per method
  nlohmann::json info = nlohmann::json::object();
  double milliseconds = 0.0;        // wall time of detect()
};

class Detector {
 public:
  virtual ~Detector() = default;
  // Canonical spec with defaults filled in, e.g. "index:ndvi@0.3", "index:mndvi@otsu", "spreading".
  virtual const std::string& name() const noexcept = 0;
  // The parameters as JSON (for reports); {"method": "index" | "seed" | "spreading", ...}.
  virtual nlohmann::json parameters() const = 0;
  virtual VegetationDetection detect(const MultispectralImage& image) const = 0;

  // What a frame must hold for detectFrame (loaders ask io::loadFrame for exactly this).
  virtual SensorSet sensors() const { return Sensor::Camera; }
  virtual VegetationDetection detectFrame(const Frame& frame) const;
};

// Throws sylva::Error(frame.id or "frame", ...) unless frame.sensors() contains every member of `needed`.
void requireSensors(const Frame& frame, SensorSet needed);

// What a spec does not say: index parameters (index and seed methods), spreading parameters
// (the spreading method; it keeps its own SpreadingParams::indexParams).
struct DetectorConfig {
  spectral::IndexParams indexParams;
  SpreadingParams spreading;
};

// A threshold choice for an index method.
struct IndexThreshold {
  ThresholdMode mode = ThresholdMode::Fixed;  // Fixed or Otsu
  double value = 0.0;                         // Fixed
  std::optional<double> ndviBranch;           // vinorm only: N of "vinorm@M/N" (value = M)
};
// The documented default of each index (see the grammar above).
IndexThreshold defaultIndexThreshold(spectral::IndexKind kind);

// One spec -> one detector. Throws sylva::Error(spec, ...) for an unknown or malformed spec and
// sylva::Error("<field>", ...) for invalid parameters in `config`.
std::unique_ptr<Detector> makeDetector(std::string_view spec, const DetectorConfig& config = {});
// A comma-separated list of specs; duplicates (same canonical name) are an Error. Empty list, or
// an empty entry ("ndvi,,mndvi"), is an Error("methods", ...).
std::vector<std::unique_ptr<Detector>> makeDetectors(std::string_view specList,
                                                     const DetectorConfig& config = {});
// The IndexDetector behind `sylva detect vegetation --method index --index ... --threshold ...`.
std::unique_ptr<Detector> makeIndexDetector(const IndexDetectorParams& params);

// "index:NAME[@T|@otsu] (NAME: ndvi, ipvi, ...), index:vinorm@M/N, seed[@TAU/ETA], spreading" —
// the text errors and help pages list.
std::string detectorSpecSummary();

// Report JSON of the index detector's parameters: {"method": "index", "mode", "index",
// "threshold" | "tau"/"eta", "index_params": {...}}.
nlohmann::json toJson(const IndexDetectorParams& params);
nlohmann::json toJson(const spectral::IndexParams& params);

}  // namespace sylva::vegetation
