// Point-cloud datasets: a sorted list of labelled scans and the train/test split every terrain
// command uses.
//
// Contract
// - Specs accepted by openCloudDataset():
//     oakland:<dir>  every <dir>/*.xyz_label_conf (Oakland 3-D ASCII; labels inside), unorganised;
//                    ids = file stems ("oakland_part3_an")
//     rellis:<dir>   every <dir>/*.bin that has a .label of the same stem (Ouster OS1-64 scans in
//                    RELLIS-3D / KITTI layout; unlabelled .bin files such as the example's Velodyne
//                    scan are not items); organised as an Ouster 64 x 2048 scan
//   Items are sorted by id (byte order), so the split below does not depend on directory order.
// - Split (CloudSplit): item i (0-based, in sorted order) is a training item when i is even and a
//   test item when i is odd; All keeps every item. For the 10 Oakland files this is 5 / 5
//   alternating files (docs/methods.md "## terrain").
// - loadCloudItem() reads the scan and attaches the dataset's label ids (semantic ids for RELLIS)
//   to PointCloud::labels when the item has labels; nothing is reordered or dropped.
// - Errors: sylva::Error(spec or path, problem) for an unknown kind, a missing folder, a folder
//   without scans; file errors come from the readers (point_cloud_io.hpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/point_cloud.hpp"

namespace sylva::io {

enum class CloudLayout { Unorganised, Ouster64 };

struct CloudItem {
  std::string id;
  std::filesystem::path cloud;
  std::filesystem::path labels;  // empty: labels are inside `cloud` (Oakland) or absent
  bool hasTruth = false;
};

struct CloudDataset {
  std::string kind;  // "oakland" | "rellis"
  std::filesystem::path root;
  CloudLayout layout = CloudLayout::Unorganised;
  std::vector<CloudItem> items;
  // Names of the dataset's label ids, for reports: Oakland from the header of every file
  // ("#  <id> -- <name>" lines, first name wins), RELLIS from <dir>/rellis_ontology.yaml
  // ("labels:" map) when present. May be empty; never an error.
  std::map<std::uint32_t, std::string> labelNames;
};

enum class CloudSplit { All, Train, Test };
CloudSplit parseCloudSplit(std::string_view text);  // "all" | "train" | "test"; throws sylva::Error
const char* toString(CloudSplit split) noexcept;

CloudDataset openCloudDataset(const std::string& spec);
// The items of `split` (see the contract), in sorted order.
std::vector<CloudItem> splitItems(const CloudDataset& dataset, CloudSplit split);

// Reads the scan (file order kept) with its labels attached when the item has truth.
PointCloud loadCloudItem(const CloudItem& item);

}  // namespace sylva::io
