// Frame datasets: the kind table, open / load / split, and today's image and cloud datasets as
// frame datasets. Contract: include/sylva/io/frame_dataset.hpp.
#include "sylva/io/frame_dataset.hpp"

#include <algorithm>
#include <set>

#include "frame_files.hpp"
#include "frame_kinds.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/cloud_dataset.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::io {
namespace fs = std::filesystem;

namespace {

FrameDataset openCwfid(const std::string& rest) { return detail::openImageFrames("cwfid", rest); }
FrameDataset openCsv(const std::string& rest) { return detail::openImageFrames("csv", rest); }
FrameDataset openSynthetic(const std::string& rest) { return detail::openImageFrames("synthetic", rest); }

struct KindEntry {
  const char* name;
  detail::OpenKind open;
  detail::LoadKind load;
  const char* what;  // for the unknown-kind message and `sylva dataset info --help`
};

// Sorted by name.
constexpr KindEntry kKinds[] = {
    {"camvid", detail::openCamvidFrames, detail::loadCamvidFrame, "CamVid train/val/test + *annot/"},
    {"csv", openCsv, detail::loadImageFrame, "image manifest"},
    {"cwfid", openCwfid, detail::loadImageFrame, "CWFID images/ + masks/"},
    {"kitti", detail::openKittiFrames, detail::loadKittiFrame, "KITTI object image_2/velodyne/calib/label_2"},
    {"oakland", detail::openOaklandFrames, detail::loadOaklandFrame, "Oakland 3-D .xyz_label_conf"},
    {"rellis", detail::openRellisFrames, detail::loadRellisFrame, "RELLIS-3D scans + images"},
    {"semantickitti", detail::openSemanticKittiFrames, detail::loadSemanticKittiFrame, "sequences/NN/..."},
    {"sim", detail::openSimFrames, detail::loadSimFrame, "sylva synth scene output"},
    {"synthetic", openSynthetic, detail::loadImageFrame, "sylva synth output"},
};

const KindEntry* lookupKind(const std::string& kind) {
  for (const KindEntry& k : kKinds)
    if (kind == k.name) return &k;
  return nullptr;
}

[[noreturn]] void throwUnknownKind(const std::string& kind, const std::string& spec) {
  std::string known;
  for (const KindEntry& k : kKinds) known += (known.empty() ? "" : ", ") + std::string(k.name) + ":";
  throw Error(spec, "unknown frame dataset kind '" + kind + "' (known: " + known + ")");
}

}  // namespace

const fs::path* FrameItem::file(const std::string& role) const noexcept {
  const auto it = files.find(role);
  return it == files.end() ? nullptr : &it->second;
}

std::vector<std::string> frameDatasetKinds() {
  std::vector<std::string> out;
  for (const KindEntry& k : kKinds) out.emplace_back(k.name);
  return out;
}

FrameDataset openFrameDataset(std::string_view specView) {
  const std::string spec(specView);
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos || colon == 0) {
    if (spec.size() > 4 && spec.compare(spec.size() - 4, 4, ".csv") == 0) return openFrameDataset("csv:" + spec);
    throw Error(spec, "expected a dataset spec KIND:DIR (e.g. sim:DIR, kitti:DIR, camvid:DIR)");
  }
  const std::string kind = spec.substr(0, colon);
  const std::string rest = spec.substr(colon + 1);
  const KindEntry* entry = lookupKind(kind);
  if (rest.empty()) throw Error(spec, "missing folder after '" + kind + ":'");
  FrameDataset ds;
  if (entry != nullptr) {
    ds = entry->open(rest);
  } else {
    // An image dataset kind that io::openDataset() knows but this table does not (one added to
    // io/dataset.cpp later) is read through it, as cwfid: and csv: are.
    try {
      ds = detail::openImageFrames(kind, rest);
    } catch (const Error& e) {
      // openDataset() names the whole spec when it does not know the kind either.
      if (e.subject() == spec) throwUnknownKind(kind, spec);
      throw;
    }
  }
  ds.spec = spec;
  ds.kind = kind;
  std::sort(ds.items.begin(), ds.items.end(), [](const FrameItem& a, const FrameItem& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < ds.items.size(); ++i)
    if (ds.items[i].id == ds.items[i - 1].id) throw Error(spec, "duplicate item id '" + ds.items[i].id + "'");
  if (ds.items.empty())
    throw Error(ds.root.string(), "no " + std::string(entry ? entry->what : kind.c_str()) + " items found");
  return ds;
}

Frame loadFrame(const FrameDataset& dataset, const FrameItem& item, SensorSet wanted) {
  Frame frame;
  frame.id = item.id;
  // Kinds outside the table were opened through io::openDataset() (image datasets).
  const KindEntry* entry = lookupKind(dataset.kind);
  (entry ? entry->load : detail::loadImageFrame)(dataset, item, wanted & item.sensors, frame);
  return frame;
}

std::vector<FrameItem> splitItems(const FrameDataset& dataset, const SplitSpec& spec) {
  std::vector<std::string> groups, subsets;
  for (const FrameItem& item : dataset.items) {
    groups.push_back(item.group);
    subsets.push_back(item.subset);
  }
  std::vector<FrameItem> out;
  for (std::size_t i : splitPositions(groups, subsets, spec)) out.push_back(dataset.items[i]);
  return out;
}

SensorSet sensorsOfAny(const FrameDataset& dataset) {
  SensorSet out;
  for (const FrameItem& item : dataset.items) out |= item.sensors;
  return out;
}

SensorSet sensorsOfAll(const FrameDataset& dataset) {
  SensorSet out = SensorSet::all();
  for (const FrameItem& item : dataset.items) out = out & item.sensors;
  return dataset.items.empty() ? SensorSet() : out;
}

namespace detail {

bool hasRole(const FrameItem& item, const std::string& role) { return item.files.count(role) != 0; }

bool hasRolePrefix(const FrameItem& item, const std::string& prefix) {
  const auto it = item.files.lower_bound(prefix);
  return it != item.files.end() && it->first.compare(0, prefix.size(), prefix) == 0;
}

LidarSweep readSweep(const FrameItem& item, const std::string& role, bool truth) {
  requireFile(item, role);
  LidarSweep sweep;
  sweep.source = item.file(role)->string();
  sweep.cloud = readPointCloud(*item.file(role));
  if (truth && hasRole(item, role + ".label")) {
    const fs::path& labelPath = *item.file(role + ".label");
    const auto raw = readLabelFile(labelPath, static_cast<long long>(sweep.cloud.size()));
    attachLabels(sweep.cloud, raw, labelPath.string());
    sweep.instances.resize(raw.size());
    bool anyInstance = false;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      sweep.instances[i] = instanceId(raw[i]);
      anyInstance = anyInstance || sweep.instances[i] != 0;
    }
    if (!anyInstance) sweep.instances.clear();
  }
  return sweep;
}

// ---- today's image datasets -------------------------------------------------------------------

FrameDataset openImageFrames(const std::string& kind, const std::string& rest) {
  const Dataset images = openDataset(kind + ":" + rest);
  FrameDataset ds;
  ds.root = images.root.empty() ? fs::path(rest).parent_path() : images.root;
  for (const DatasetItem& di : images.items) {
    FrameItem item;
    item.id = di.id;
    item.sensors = Sensor::Camera;
    const BandLayout& layout = findLayout(di.layout);
    for (std::size_t s = 0; s < di.files.size() && s < layout.slots.size(); ++s)
      item.files["camera." + layout.slots[s]] = di.files[s];
    if (!di.truth.empty()) {
      item.files["camera.truth"] = di.truth;
      item.sensors |= Sensor::Truth;
    }
    item.tags["layout"] = di.layout;
    item.tags["truth_encoding"] = std::string(truthEncodingName(di.truthEncoding));
    if (!di.group.empty()) item.tags["lighting_group"] = di.group;
    ds.items.push_back(std::move(item));
  }
  return ds;
}

void loadImageFrame(const FrameDataset&, const FrameItem& item, SensorSet wanted, Frame& frame) {
  if (!wanted.has(Sensor::Camera)) return;
  const std::string& layout = item.tags.at("layout");
  std::vector<std::string> roles;
  for (const std::string& slot : findLayout(layout).slots) roles.push_back("camera." + slot);
  CameraImage cam = readCamera(item, "image", layout, roles);
  if (wanted.has(Sensor::Truth) && hasRole(item, "camera.truth")) {
    DatasetItem di;
    di.id = item.id;
    di.layout = layout;
    di.truth = *item.file("camera.truth");
    di.truthEncoding = parseTruthEncoding(item.tags.at("truth_encoding"));
    PixelTruth truth;
    truth.vegetation = loadItemTruth(di, cam.image.size());
    truth.source = di.truth.string();
    cam.truth = std::move(truth);
  }
  frame.cameras.push_back(std::move(cam));
}

// ---- the Oakland cloud dataset ----------------------------------------------------------------

FrameDataset openOaklandFrames(const std::string& rest) {
  const CloudDataset clouds = openCloudDataset("oakland:" + rest);
  FrameDataset ds;
  ds.root = clouds.root;
  std::vector<OntologyClass> classes;
  for (const auto& [id, name] : clouds.labelNames)
    classes.push_back({static_cast<int>(id), name, oaklandColor(static_cast<int>(id))});
  // Header names may repeat across ids in odd files; a table that Ontology refuses is left out.
  try {
    if (!classes.empty()) ds.pointOntology = std::make_shared<const Ontology>(std::move(classes));
  } catch (const Error&) {
    ds.pointOntology = nullptr;
  }
  for (const CloudItem& ci : clouds.items) {
    FrameItem item;
    item.id = ci.id;
    item.files["lidar"] = ci.cloud;
    item.sensors = Sensor::Lidar | Sensor::Truth;
    ds.items.push_back(std::move(item));
  }
  return ds;
}

void loadOaklandFrame(const FrameDataset& dataset, const FrameItem& item, SensorSet wanted, Frame& frame) {
  if (!wanted.has(Sensor::Lidar)) return;
  LidarSweep sweep = readSweep(item, "lidar", false);  // labels are inside the file
  if (!wanted.has(Sensor::Truth)) sweep.cloud.labels.clear();
  sweep.name = "lidar";
  sweep.ontology = dataset.pointOntology;
  frame.scans.push_back(std::move(sweep));
}

}  // namespace detail
}  // namespace sylva::io
