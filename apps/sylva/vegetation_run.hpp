// The vegetation pipeline shared by `sylva detect vegetation`, `sylva eval vegetation` and
// `sylva demo`: run a detector (vegetation/detector.hpp) over dataset items, write the per-item
// products, score against truth, and describe all of it in report.json / eval.json (the schema of
// run_report.hpp). Detection: vegetation_run.cpp; evaluation: vegetation_eval.cpp; pictures:
// render.hpp; all-or-nothing writes: product_writer.hpp.
//
// Per-item outputs in the output folder (docs/formats.md "## Outputs"):
//   <id>_mask.png     8-bit, 0 / 255, 255 = vegetation
//   <id>_score.tiff   float32 score map (the index), NaN where undefined — when the method has one
//   <id>_overlay.png  the image (RGB, else false colour NIR/red/green) with vegetation tinted green
// (DetectRun::products picks which of the three are written; the mask always is).
// With debugImages also every intermediate product of the method:
//   <id>_<name>.png   masks 0/255 as they are; float maps colour-mapped (viridis), NaN black
//   <id>_<name>.tiff  float maps as float32
//   <id>_score.png    the score map colour-mapped, with a colour bar below
// All files of an item are computed before any is written; if a write fails the others are
// removed, so a bad item leaves nothing behind.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <CLI/CLI.hpp>

#include "command.hpp"
#include "product_writer.hpp"
#include "render.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/eval/superpixel_protocol.hpp"
#include "sylva/eval/vegetation_report.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/vegetation/detector.hpp"
#include "sylva/vegetation/index_detector.hpp"

namespace sylva::cli {

// Which per-item products `detect` writes (--products, --no-scores); the mask always.
struct Products {
  bool score = true;
  bool overlay = true;
};
// "mask,score,overlay" (any order, mask implied) -> Products; throws Error("--products", ...).
Products parseProducts(const std::string& list);

struct DetectRun {
  std::vector<io::DatasetItem> items;
  vegetation::IndexDetectorParams params;          // used when `detector` is null
  const vegetation::Detector* detector = nullptr;  // any method; not owned
  bool debugImages = false;
  Products products;
  std::filesystem::path outDir;
  nlohmann::json inputs;  // how the items were given (dataset spec or files + layout)
  // --resume: items an earlier run finished (id -> its report entry), kept instead of redone.
  std::map<std::string, nlohmann::json> finished;
};

struct DetectOutcome {
  eval::VegetationReport report;  // items that had truth
  std::size_t truthItems = 0;
  std::size_t failed = 0;
  std::size_t written = 0;
  nlohmann::json json;            // what went to report.json
};

// Runs the detector on every item, writes the products and outDir/report.json. Bad items are
// reported (one error line each) and skipped; ctx.exitCode is set when any failed (1 when all
// did). An interrupt (interrupt.hpp) stops after the current item: report.json is written marked
// interrupted and Interrupted is thrown.
DetectOutcome runDetection(const DetectRun& run, Context& ctx);
// The name `sylva demo` uses (index detector of run.params).
inline DetectOutcome runIndexDetection(const DetectRun& run, Context& ctx) { return runDetection(run, ctx); }

struct EvalOutcome {
  eval::VegetationReport report;
  std::size_t failed = 0;
  nlohmann::json json;  // the run report (run_report.hpp) with report.toJson()'s metrics
};

// Compares predDir/<id>_mask.png with each item's truth, per pixel or (protocol Superpixel) per
// superpixel of the item's image (eval/superpixel_protocol.hpp). Items without truth or with a
// missing / unreadable / wrongly sized prediction are reported and skipped. `outDir` is the folder
// of the report the caller writes (output paths are relative to it).
EvalOutcome evaluatePredictions(const io::Dataset& dataset, const std::filesystem::path& predDir,
                                Context& ctx, eval::Protocol protocol = eval::Protocol::Pixel,
                                const eval::SuperpixelProtocolParams& superpixels = {},
                                const std::filesystem::path& outDir = {});

// Several methods side by side on one dataset (§6.5, Table 6.1): every item is loaded once, its
// superpixels computed once, and every detector scored on it.
struct MethodsRun {
  const io::Dataset* dataset = nullptr;
  std::vector<const vegetation::Detector*> detectors;
  std::vector<std::string> specs;  // as the user typed them, one per detector
  eval::Protocol protocol = eval::Protocol::Superpixel;
  eval::SuperpixelProtocolParams superpixels;
  std::filesystem::path outDir;  // folder of the report
};
struct MethodsOutcome {
  std::vector<eval::MethodReport> methods;
  std::size_t failed = 0;  // item or (item, method) failures
  nlohmann::json json;     // the run report with docs/formats.md "eval.json with --methods"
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

}  // namespace sylva::cli
