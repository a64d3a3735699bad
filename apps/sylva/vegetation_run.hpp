// The vegetation pipeline shared by `sylva detect vegetation`, `sylva eval vegetation` and
// `sylva demo`: run a detector (vegetation/detector.hpp) over dataset items, write the per-item
// products, score against truth, and describe all of it in report.json / eval.json.
//
// Per-item outputs in the output folder (docs/formats.md "## Outputs"):
//   <id>_mask.png     8-bit, 0 / 255, 255 = vegetation
//   <id>_score.tiff   float32 score map (the index), NaN where undefined — when the method has one
//   <id>_overlay.png  the image (RGB, else false colour NIR/red/green) with vegetation tinted green
// With debugImages also every intermediate product of the method:
//   <id>_<name>.png   masks 0/255 as they are; float maps colour-mapped (viridis), NaN black
//   <id>_<name>.tiff  float maps as float32
//   <id>_score.png    the score map colour-mapped
// All files of an item are computed before any is written; if a write fails the others are
// removed, so a bad item leaves nothing behind.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "command.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/eval/superpixel_protocol.hpp"
#include "sylva/eval/vegetation_report.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/vegetation/detector.hpp"
#include "sylva/vegetation/index_detector.hpp"

namespace sylva::cli {

struct DetectRun {
  std::vector<io::DatasetItem> items;
  vegetation::IndexDetectorParams params;          // used when `detector` is null
  const vegetation::Detector* detector = nullptr;  // any method; not owned
  bool debugImages = false;
  std::filesystem::path outDir;
  nlohmann::json inputs;  // how the items were given (dataset spec or files + layout)
};

struct DetectOutcome {
  eval::VegetationReport report;  // items that had truth
  std::size_t truthItems = 0;
  std::size_t failed = 0;
  std::size_t written = 0;
  nlohmann::json json;            // what went to report.json
};

// Runs the detector on every item, writes the products and outDir/report.json. Bad items are
// reported (one error line each) and skipped; ctx.exitCode is set when any failed.
DetectOutcome runDetection(const DetectRun& run, Context& ctx);
// The name `sylva demo` uses (index detector of run.params).
inline DetectOutcome runIndexDetection(const DetectRun& run, Context& ctx) { return runDetection(run, ctx); }

struct EvalOutcome {
  eval::VegetationReport report;
  std::size_t failed = 0;
  nlohmann::json json;  // report.toJson() plus dataset, pred, errors, version
};

// Compares predDir/<id>_mask.png with each item's truth, per pixel or (protocol Superpixel) per
// superpixel of the item's image (eval/superpixel_protocol.hpp). Items without truth or with a
// missing / unreadable / wrongly sized prediction are reported and skipped.
EvalOutcome evaluatePredictions(const io::Dataset& dataset, const std::filesystem::path& predDir,
                                Context& ctx, eval::Protocol protocol = eval::Protocol::Pixel,
                                const eval::SuperpixelProtocolParams& superpixels = {});

// Several methods side by side on one dataset (§6.5, Table 6.1): every item is loaded once, its
// superpixels computed once, and every detector scored on it.
struct MethodsRun {
  const io::Dataset* dataset = nullptr;
  std::vector<const vegetation::Detector*> detectors;
  std::vector<std::string> specs;  // as the user typed them, one per detector
  eval::Protocol protocol = eval::Protocol::Superpixel;
  eval::SuperpixelProtocolParams superpixels;
};
struct MethodsOutcome {
  std::vector<eval::MethodReport> methods;
  std::size_t failed = 0;  // item or (item, method) failures
  nlohmann::json json;     // docs/formats.md "eval.json with --methods"
  std::string table;       // formatLightingTable
};
// An item without truth, or whose image / truth cannot be read, is an error for every method; a
// method that fails on an item (e.g. a band it needs is absent) is an error for that pair only.
MethodsOutcome evaluateMethods(const MethodsRun& run, Context& ctx);

// Options of the spreading method: --params FILE (JSON, docs/formats.md "Spreading parameter
// files") and repeated --set KEY=VALUE (KEY with or without the "spreading." prefix, e.g.
// --set spreading.spreadScale=1.8), applied in this order on the defaults.
struct SpreadingOptions {
  std::string paramsFile;
  std::vector<std::string> sets;
  CLI::Option* paramsOpt = nullptr;
  CLI::Option* setOpt = nullptr;
  bool given() const { return (paramsOpt && paramsOpt->count()) || (setOpt && setOpt->count()); }
};
void addSpreadingOptions(CLI::App& cmd, SpreadingOptions& options);
// Throws Error("--params", ...) / Error("--set", ...) naming the file or key.
vegetation::SpreadingParams spreadingParams(const SpreadingOptions& options);

// Parameters as JSON (for reports): index, mode, threshold or tau/eta, index parameters
// (vegetation::toJson).
nlohmann::json paramsJson(const vegetation::IndexDetectorParams& p);
nlohmann::json indexParamsJson(const spectral::IndexParams& p);

// 8-bit BGR view of an image: RGB when it has red, green and blue; else false colour
// (R <- NIR, G <- red, B <- green or red); else the single band in grey.
cv::Mat displayImage(const MultispectralImage& image);
// displayImage with mask pixels (non-zero) tinted green.
cv::Mat vegetationOverlay(const MultispectralImage& image, const cv::Mat& mask);
// Colour-mapped (viridis) view of a float map over [lo, hi]; NaN pixels black.
cv::Mat colourMap(const cv::Mat& score, double lo, double hi);
// Display range for an index map: the 1st..99th percentile of its finite values (a fixed [-1, 1]
// leaves real scenes, whose NDVI spans ~[-0.1, 0.7], as a flat wash of one colour).
std::pair<double, double> displayRange(const cv::Mat& score);

// Writes a set of (path, image) pairs atomically, all or nothing: on a failure the ones already
// written are removed before the error propagates.
void writeAllOrNothing(const std::vector<std::pair<std::filesystem::path, cv::Mat>>& files);

// {"sylva_version", "command"} — the common head of every report.
nlohmann::json reportHead(const std::string& command);

}  // namespace sylva::cli
