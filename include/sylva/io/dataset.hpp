// Datasets: a list of items, each an image (band files + layout), an optional truth mask and an
// optional lighting group. Readers pick the band layout themselves.
//
// Dataset specs accepted by openDataset():
//   cwfid:<dir>      CWFID: <dir>/images/NNN_image.png (layout "cwfid"), truth <dir>/masks/NNN_mask.png
//                    with 0 = vegetation; ids "NNN"; without a masks/ folder items have no truth
//   weednet:<dir>    weedNet RGB images with crop/weed labels (io/weednet_dataset.hpp)
//   csv:<file>       a CSV manifest (below); a bare path ending in .csv means the same
//   synthetic:<dir>  <dir>/manifest.csv as written by `sylva synth`
//
// CSV manifest (UTF-8, header row required, '#' lines and blank lines ignored, columns in any
// order, `files` and `truth` relative to the manifest's folder unless absolute):
//   id,layout,files,truth,truth_encoding,group
//   scene_0001,rgb+nir,scene_0001_rgb.png;scene_0001_nir.png,scene_0001_truth.png,veg=255,good
// - files: ';'-separated, one per slot of the layout, in slot order
// - truth (optional column / may be blank), truth_encoding: veg=255 | veg=0 | veg=nonzero
//   (which truth pixels are vegetation; default veg=255)
// - group (optional): lighting group, e.g. good, under-exposure, over-exposure, shining, shadow
// Errors (sylva::Error, subject = manifest path and line "file.csv:12"): missing columns,
// unknown layout, wrong number of files for the layout, duplicate ids, unknown encoding.
// Files are not opened here: a missing band file is reported when the item is loaded, so a batch
// can skip that item and go on.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "sylva/core/multispectral_image.hpp"

namespace sylva::io {

enum class TruthEncoding { VegIs255, VegIs0, VegIsNonzero };
// "veg=255", "veg=0", "veg=nonzero".
std::string_view truthEncodingName(TruthEncoding encoding) noexcept;
TruthEncoding parseTruthEncoding(std::string_view text);  // throws sylva::Error

struct DatasetItem {
  std::string id;
  std::string layout;
  std::vector<std::filesystem::path> files;
  std::filesystem::path truth;  // empty = no ground truth
  TruthEncoding truthEncoding = TruthEncoding::VegIs255;
  std::string group;            // lighting group, may be empty
};

struct Dataset {
  std::string spec;   // as given, e.g. "cwfid:../shared/data/cwfid"
  std::string kind;   // "cwfid", "csv", "synthetic"
  std::filesystem::path root;
  std::vector<DatasetItem> items;  // sorted by id
};

// Throws sylva::Error(spec or path, ...) for an unknown kind, a missing folder, or an empty dataset
// ("no images found in <dir>/images").
Dataset openDataset(std::string_view spec);

MultispectralImage loadItemImage(const DatasetItem& item);
// Truth as CV_8UC1, 255 = vegetation, 0 = other. The mask file must be single-band 8- or 16-bit
// (or 3-channel grey); veg=255 selects full-scale pixels (255 / 65535), veg=0 zeros, veg=nonzero
// everything else than 0. Throws sylva::Error(truth path, ...) when absent,
// unreadable, or its size differs from `expected` (pass cv::Size() to skip the check).
cv::Mat loadItemTruth(const DatasetItem& item, cv::Size expected);

// Writes a manifest in the format above (atomically), with paths relative to its folder.
void writeManifest(const std::filesystem::path& path, const std::vector<DatasetItem>& items);

}  // namespace sylva::io
