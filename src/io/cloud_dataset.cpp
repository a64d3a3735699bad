// Point-cloud dataset listing and split. Contract: include/sylva/io/cloud_dataset.hpp.
#include "sylva/io/cloud_dataset.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <system_error>

#include "sylva/core/error.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva/io/split.hpp"

#include <yaml-cpp/yaml.h>

namespace sylva::io {
namespace {

std::vector<std::filesystem::path> filesWithExtension(const std::filesystem::path& dir,
                                                      const std::string& ext) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ext) out.push_back(entry.path());
  }
  if (ec) throw Error(dir.string(), "cannot list folder: " + ec.message());
  return out;
}

void oaklandHeaderNames(const std::filesystem::path& file, std::map<std::uint32_t, std::string>& names) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') {
    std::istringstream ss(line.substr(1));
    long long id = -1;
    std::string dash, name;
    if (ss >> id >> dash >> name && dash == "--" && id >= 0 && id <= 0xFFFFFFFFLL)
      names.emplace(static_cast<std::uint32_t>(id), name);
  }
}

void rellisOntologyNames(const std::filesystem::path& file, std::map<std::uint32_t, std::string>& names) {
  if (!std::filesystem::is_regular_file(file)) return;
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    const YAML::Node labels = root["labels"];
    if (!labels || !labels.IsMap()) return;
    for (const auto& kv : labels) names.emplace(kv.first.as<std::uint32_t>(), kv.second.as<std::string>());
  } catch (const YAML::Exception&) {
    // Names are decoration for reports; a malformed ontology file just leaves them out.
  }
}

}  // namespace

CloudSplit parseCloudSplit(std::string_view text) {
  if (text == "all") return CloudSplit::All;
  if (text == "train") return CloudSplit::Train;
  if (text == "test") return CloudSplit::Test;
  throw Error("split", "expected all, train or test, got '" + std::string(text) + "'");
}

const char* toString(CloudSplit split) noexcept {
  switch (split) {
    case CloudSplit::Train: return "train";
    case CloudSplit::Test: return "test";
    case CloudSplit::All: break;
  }
  return "all";
}

CloudDataset openCloudDataset(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos || colon == 0)
    throw Error(spec, "expected a dataset spec KIND:DIR (oakland:DIR or rellis:DIR)");
  CloudDataset ds;
  ds.kind = spec.substr(0, colon);
  ds.root = spec.substr(colon + 1);
  if (ds.kind != "oakland" && ds.kind != "rellis")
    throw Error(spec, "unknown point-cloud dataset kind '" + ds.kind + "' (known: oakland, rellis)");
  if (!std::filesystem::is_directory(ds.root)) throw Error(ds.root.string(), "dataset folder not found");
  if (ds.kind == "oakland") {
    for (const auto& p : filesWithExtension(ds.root, ".xyz_label_conf"))
      ds.items.push_back({p.stem().string(), p, {}, true});
  } else {
    ds.layout = CloudLayout::Ouster64;
    for (const auto& p : filesWithExtension(ds.root, ".bin")) {
      std::filesystem::path label = p;
      label.replace_extension(".label");
      // Only labelled scans are items: RELLIS folders also hold other .bin files (the example's
      // vel000104.bin is a Velodyne scan, not an Ouster one).
      if (std::filesystem::is_regular_file(label)) ds.items.push_back({p.stem().string(), p, label, true});
    }
  }
  if (ds.items.empty())
    throw Error(ds.root.string(), ds.kind == "oakland" ? "no *.xyz_label_conf files" : "no *.bin scans with a .label");
  if (ds.kind == "oakland") {
    for (const auto& it : ds.items) oaklandHeaderNames(it.cloud, ds.labelNames);
  } else {
    rellisOntologyNames(ds.root / "rellis_ontology.yaml", ds.labelNames);
  }
  std::sort(ds.items.begin(), ds.items.end(),
            [](const CloudItem& a, const CloudItem& b) { return a.id < b.id; });
  return ds;
}

std::vector<CloudItem> splitItems(const CloudDataset& dataset, CloudSplit split) {
  // The by-item rule of every dataset kind (split.hpp): even positions train, odd test.
  SplitSpec spec;
  spec.part = split == CloudSplit::Train ? SplitPart::Train : split == CloudSplit::Test ? SplitPart::Test : SplitPart::All;
  const std::vector<std::string> none(dataset.items.size());
  std::vector<CloudItem> out;
  for (std::size_t i : splitPositions(none, none, spec)) out.push_back(dataset.items[i]);
  return out;
}

PointCloud loadCloudItem(const CloudItem& item) {
  PointCloud cloud = readPointCloud(item.cloud);
  if (!item.labels.empty()) {
    const auto raw = readLabelFile(item.labels, static_cast<long long>(cloud.size()));
    attachLabels(cloud, raw, item.labels.string());
  }
  return cloud;
}

}  // namespace sylva::io
