// Shared pieces of the MultiCam commands (train multicam, detect vegetation --method multicam, eval
// vegetation on sim:, bench multicam): loading a frame as a vegetation::MultiCamView with its
// flat-ground reference, model files, and the per-item products.
//
// - The flat-ground reference of a sim run is RUN/multicam_ground_reference.tiff + .yaml (sylva
//   synth scene --ground-reference N), found next to the item's multicam_calib.yaml; `--ground-reference
//   FILE.tiff` names one for every item (its .yaml beside it). Missing -> Error(<tiff path>,
//   "missing flat-ground reference ..."); a .yaml without height_m / pitch_deg -> Error(<yaml>).
// - Model files: one JSON document (vegetation::MultiCamClassifier::toJson), written atomically.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sylva/io/frame_dataset.hpp"
#include "sylva/vegetation/multicam_classifier.hpp"

namespace sylva::cli {

// The view of one item; the reference is attached when `withReference`.
vegetation::MultiCamView loadMultiCamView(const io::FrameDataset& dataset, const io::FrameItem& item,
                                          const std::string& referenceOverride, bool withReference);
// The reference file of an item (override or RUN/multicam_ground_reference.tiff).
std::filesystem::path groundReferencePath(const io::FrameItem& item, const std::string& referenceOverride);
calibration::FlatGroundReference readGroundReference(const std::filesystem::path& tiff);

// Items of a sim: dataset that carry a MultiCam (colour + PMD); Error(spec) when there are none.
std::vector<io::FrameItem> multiCamItems(const io::FrameDataset& dataset);

void writeMultiCamModel(const std::filesystem::path& path, const vegetation::MultiCamClassifier& model);
vegetation::MultiCamClassifier readMultiCamModel(const std::filesystem::path& path);

// Truth of an item on the colour grid: vegetation (255 = vegetation) and the class ids with their
// ontology (may be empty / null). Error(item) without vegetation truth.
struct MultiCamTruth {
  cv::Mat vegetation, classes;
  std::shared_ptr<const Ontology> ontology;
};
MultiCamTruth multiCamTruth(const io::FrameDataset& dataset, const io::FrameItem& item);

}  // namespace sylva::cli

#include "command.hpp"
#include "output_folder.hpp"
#include "vegetation_run.hpp"

namespace sylva::cli {

// `sylva detect vegetation --method multicam --model MODEL --dataset sim:DIR --out OUT`: per MultiCam
// item OUT/<id>_mask.png (0/255, colour image), <id>_score.tiff (float32), <id>_overlay.png,
// <id>_points.ply (the reconstructed PMD points in the vehicle frame, coloured by the colour image;
// label 2 vegetation, 1 other, 0 no point) and report.json (metrics in the colour image when the
// items have truth). Bad items: one error line each, skipped (exit 2; 1 when all failed).
struct MultiCamDetectRun {
  std::string dataset, model, groundReference, out;
  RerunOptions rerun;
  Products products;
};
void runMultiCamDetection(const MultiCamDetectRun& run, Context& ctx);

// `sylva eval vegetation --dataset sim:DIR --pred OUT`: OUT/<id>_mask.png against the MultiCam
// colour-image truth of every MultiCam item, per pixel (groups = the sim run folders). eval.json
// also gets "per_class": for every truth class, its pixels and how many were predicted vegetation
// (the hard non-vegetation materials of §5.5 are the classes human and vehicle).
EvalOutcome evaluateMultiCamPredictions(const io::FrameDataset& dataset, const std::filesystem::path& predDir,
                                        Context& ctx, const std::filesystem::path& outDir);

}  // namespace sylva::cli
