// The camera + lidar fusion classifier (vegetation/fusion_classifier.hpp) in the CLI: frames for
// it from a frame dataset, its model file, and `sylva detect vegetation --method fusion`.
// `sylva train fusion` is fusion_command.cpp; docs/cli.md describes both.
//
// Per-item outputs of detection (docs/formats.md "Fusion outputs"), for item id ID:
//   ID_mask.png    8-bit, 255 = vegetation, 0 = other or unknown (outside the image of interest)
//   ID_known.png   8-bit, 255 = inside the image of interest (the mask and score mean something)
//   ID_score.tiff  float32 SVM decision value (larger = more vegetation), NaN outside the IoI
//   ID_overlay.png the camera image, vegetation tinted green, outside the IoI darkened
//   ID.label       uint32 per scan point in scan order: 0 = vegetation, 1 = other (the class
//                  indices of the `vegetation` grouping), 65535 = not seen by the camera
// Ids with '/' (simulator runs "RUN/NNNN", SemanticKITTI "SS/NNNNNN") put the files in subfolders.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "command.hpp"
#include "output_folder.hpp"
#include "sylva/core/frame.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/io/split.hpp"
#include "sylva/vegetation/fusion_classifier.hpp"

namespace sylva::cli {

// The sensors fusion reads: camera, lidar, calibration (and truth when `truth`).
SensorSet fusionSensors(bool truth);

// Loads one item with its rig attached (calibration::attachRig). Throws sylva::Error naming the
// item's file at fault (missing camera / scan / calibration, bad calibration).
Frame loadFusionFrame(const io::FrameDataset& ds, const io::FrameItem& item, bool truth);

// The items of `splitText` (io/split.hpp grammar; whole items only); `spec` receives the parsed
// split. Throws Error("--split", ...) for a bad or per-point split, Error(dataset, ...) when empty.
std::vector<io::FrameItem> fusionItems(const io::FrameDataset& ds, const std::string& splitText, io::SplitSpec& spec);

// The camera's per-pixel vegetation truth (255 = vegetation) and where it counts (255): the
// frame's vegetation plane, else its class image through the dataset kind's `vegetation` grouping
// (RELLIS: grass, tree, bush; ignored ids do not count). Empty when the frame has neither.
struct VegetationTruth {
  cv::Mat vegetation, valid;
};
VegetationTruth vegetationTruth(const io::FrameDataset& ds, const Frame& frame);

// The item `id` of the dataset, or its first item when `id` is empty (the benches' --item).
// Throws Error(spec, ...) for an empty dataset, Error("--item", ...) for an unknown id.
const io::FrameItem& benchFrameItem(const io::FrameDataset& ds, const std::string& id);

// Reads a fusion model file; another kind of sylva model (or any other JSON) is refused with
// sylva::Error(path, "is a <format> document, not a fusion model ...").
vegetation::FusionClassifier readFusionModel(const std::filesystem::path& path);

struct FusionDetectRun {
  std::string dataset;  // frame dataset spec
  std::string split = "all";
  std::string model;
  std::filesystem::path outDir;
  RerunOptions rerun;
};

// Classifies every item of the split and writes its five files (all or nothing per item) and
// OUT/report.json. A bad item (no point in view, image of the wrong size for its calibration,
// unreadable file) prints one error line and leaves no file; the batch goes on.
void runFusionDetection(const FusionDetectRun& run, Context& ctx);

// `sylva eval vegetation --dataset FRAMES --pred OUT` on frame datasets (sim:, rellis:, ...):
// OUT/<id>_mask.png against the camera truth, counted only where OUT/<id>_known.png is 255 (when
// it exists) and the truth counts; eval.json as for image datasets plus "balanced_accuracy"
// (pooled and per item) and "known_fraction" per item. Written to `evalPath`.
void evaluateFramePredictions(const std::string& datasetSpec, const std::filesystem::path& predDir,
                              const std::filesystem::path& evalPath, Context& ctx);

// True for the frame dataset kinds evaluateFramePredictions handles (sim, rellis, semantickitti, kitti).
bool isCameraLidarSpec(const std::string& spec);

}  // namespace sylva::cli
