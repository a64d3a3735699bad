// The ch. 9 terrain classifier (terrain/terrain_classifier.hpp) in the CLI: frames and truth for
// it from a frame dataset, its model file. Used by `sylva train / classify / eval / bench terrain`
// (terrain_command.cpp, terrain_eval.cpp, bench_terrain_command.cpp; docs/cli.md "terrain").
//
// Per-item outputs of `classify terrain` (docs/formats.md "Terrain outputs"), for item id ID:
//   ID_classes.png  8-bit BGR, each pixel in its class colour (the grouping palette of
//                   data/groupings/*_terrain.yaml), unknown black
//   ID_labels.png   8-bit class index per pixel (0 trunk .. 6 other, terrain_classifier.hpp),
//                   255 = unknown
//   ID.label        (items with a scan) uint32 class index per scan point, 65535 = not seen
// Ids with '/' put the files in subfolders.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "command.hpp"
#include "sylva/core/frame.hpp"
#include "sylva/core/label_grouping.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/terrain/terrain_classifier.hpp"

namespace sylva::cli {

// The terrain commands' register functions (main.cpp calls them after registerClassifyCommand and
// registerEvalCommand, whose groups they join).
void registerTrainTerrainCommand(CLI::App& app, Context& ctx);     // `sylva train terrain` (issue 15)
void registerClassifyTerrainCommand(CLI::App& app, Context& ctx);  // `sylva classify terrain`
void registerEvalTerrainCommand(CLI::App& app, Context& ctx);      // `sylva eval terrain`
void registerBenchTerrainCommand(CLI::App& app, Context& ctx);     // `sylva bench terrain`

// The dataset's terrain grouping: `nameOrPath` (a built-in name or a YAML file) or, empty,
// the built-in "<kind>-terrain". Its classes must be terrainClassNames() in that order, else
// sylva::Error naming both lists.
LabelGrouping terrainGrouping(const io::FrameDataset& ds, const std::string& nameOrPath);

// Loads one item: camera always; scan + calibration (rig attached) when the item has a scan and
// `withScan`; truth when `truth`. Throws sylva::Error naming the file at fault.
Frame loadTerrainFrame(const io::FrameDataset& ds, const io::FrameItem& item, bool withScan, bool truth);

// Per-pixel (camera class image) and per-point (scan labels) class indices through the grouping.
terrain::TerrainTruth terrainTruth(const Frame& frame, const LabelGrouping& grouping);

// Reads a terrain model file; any other JSON is refused with sylva::Error(path, ...).
terrain::TerrainClassifier readTerrainModel(const std::filesystem::path& path);

// Colour picture of a class-index image (255 = unknown, black).
cv::Mat terrainClassPicture(const cv::Mat& classes, const LabelGrouping& grouping);

}  // namespace sylva::cli
