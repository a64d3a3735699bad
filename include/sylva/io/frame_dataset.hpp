// Frame datasets: one API over every dataset sylva reads — simulator runs, camera + lidar
// datasets, image-only and cloud-only datasets — yielding core::Frame values lazily.
//
// Specs accepted by openFrameDataset() (layouts in docs/formats.md "## Frame datasets"):
//   sim:DIR            one `sylva synth scene` output folder, or a folder of such folders (each
//                      one run = one preset + seed; group = the run folder); every sensor written:
//                      camera (rgb+nir), lidar, multicam (colour camera "multicam" + PMD), stereo,
//                      their truth, motion truth and calibration files. Ids "NNNN" or "RUN/NNNN".
//   rellis:DIR         RELLIS-3D: every DIR/*.bin with a .label of the same stem (Ouster OS1-64,
//                      column-major), plus, where present, the camera image frameSTEM-*.jpg and its
//                      label PNG frameSTEM-*.png, camera_info.txt and transforms.yaml. Ids = stems.
//   kitti:DIR          KITTI object layout: DIR/{image_2,velodyne,calib,label_2}/NNNNNN.*, any
//                      subset of the folders (an item exists when one of them has the stem).
//   semantickitti:DIR  odometry layout: DIR/sequences/SS/{image_2,image_3,velodyne,labels}/NNNNNN.*
//                      and SS/calib.txt; ids "SS/NNNNNN", group = the sequence SS.
//   camvid:DIR         any of DIR/{train,val,test}/NAME.png with labels in DIR/{train,val,test}annot/;
//                      ids "SUBSET/NAME", subset = the folder, group = the clip prefix (0016E5).
//   cwfid:DIR, csv:FILE, synthetic:DIR   the image datasets of io/dataset.hpp (one camera "image",
//                      vegetation truth), and any other image kind openDataset() accepts;
//                      oakland:DIR the cloud dataset of io/cloud_dataset.hpp.
//
// Contract
// - Listing (openFrameDataset) looks at file names only: no sensor file is opened. An item's
//   `sensors` says what its files offer (Truth when a truth file exists, Calibration when a
//   calibration file exists). Items are sorted by id (byte order) so splits do not depend on
//   directory order.
// - loadFrame(dataset, item, wanted) reads only the parts in `wanted` that the item offers (truth
//   only for the parts loaded, motion truth only with cameras); asking for a part the item lacks is
//   not an error — the frame simply does not have it (check frame.has()).
// - Errors: sylva::Error(path, problem) for an unknown kind or a missing folder at open time, and
//   when loading, the file at fault (missing, truncated, wrong size, unparsable calibration). A
//   label file whose count differs from its scan, or a truth image whose size differs from its
//   image, is an error naming the truth file.
// - Thread safety: a FrameDataset is immutable after open; loadFrame may run concurrently.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/frame.hpp"
#include "sylva/core/ontology.hpp"
#include "sylva/io/split.hpp"

namespace sylva::io {

struct FrameItem {
  std::string id;        // unique, sorted
  std::string group;     // split group (run folder, sequence, clip); empty = the item itself
  std::string subset;    // the dataset's own split folder (camvid train / val / test), may be empty
  SensorSet sensors;     // what the files offer
  // role -> file, e.g. "camera.rgb", "camera.nir", "camera.class", "lidar", "lidar.label",
  // "calib"; docs/formats.md lists the roles of each kind.
  std::map<std::string, std::filesystem::path> files;
  // Facts read from listing files, never from sensor files: "layout" (band layout of the image
  // datasets), "truth_encoding", "lighting_group" (io/dataset.hpp), "run" (sim run folder).
  std::map<std::string, std::string> tags;
  int frameIndex = -1;   // frame number inside its run / sequence when the name has one

  const std::filesystem::path* file(const std::string& role) const noexcept;
};

struct FrameDataset {
  std::string spec;  // as given
  std::string kind;  // "sim", "rellis", "kitti", "semantickitti", "camvid", "cwfid", ...
  std::filesystem::path root;
  std::vector<FrameItem> items;
  // Class tables shared by every item (null when the dataset has none): pixel classes of the
  // cameras and point classes of the scans (sim: ontology.csv; rellis: rellis_ontology.yaml;
  // semantickitti: semantic-kitti.yaml next to sequences/ when present; camvid: the 11 classes).
  std::shared_ptr<const Ontology> pixelOntology, pointOntology;
};

// Dataset kinds of the frame table, sorted (image kinds added to io::openDataset() later are
// accepted too, without being listed here).
std::vector<std::string> frameDatasetKinds();

FrameDataset openFrameDataset(std::string_view spec);

Frame loadFrame(const FrameDataset& dataset, const FrameItem& item, SensorSet wanted = SensorSet::all());

// The items of a split (split.hpp), in sorted order. Sector specs keep every item; apply
// pointSplitMask() to each scan.
std::vector<FrameItem> splitItems(const FrameDataset& dataset, const SplitSpec& spec);

// Sensors offered by at least one item / by every item.
SensorSet sensorsOfAny(const FrameDataset& dataset);
SensorSet sensorsOfAll(const FrameDataset& dataset);

}  // namespace sylva::io
