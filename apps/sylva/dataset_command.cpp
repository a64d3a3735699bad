// `sylva dataset info --dataset KIND:DIR [--split SPEC] [--check [--sensors LIST]]`: what a frame
// dataset holds — items, the sensors of each, split sizes — without opening a sensor file; with
// --check every item of the split is loaded and summarised (bad items: one error line each, the
// rest go on, exit code 2).
#include <cstdio>
#include <memory>
#include <set>
#include <string>

#include "cli_util.hpp"
#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/frame_dataset.hpp"

namespace sylva::cli {
namespace {

struct DatasetInfoOptions {
  std::string dataset;
  std::string split = "all";
  bool check = false;
  std::string sensors = "all";
};

std::string sizeText(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

std::string ontologyText(const std::shared_ptr<const Ontology>& o) {
  return o ? std::to_string(o->size()) + " classes" : std::string("none");
}

// One line per loaded frame: what each part holds.
std::string frameSummary(const Frame& f) {
  std::string out;
  auto add = [&out](const std::string& part) { out += (out.empty() ? "" : "; ") + part; };
  for (const CameraImage& c : f.cameras) {
    std::string bands;
    for (Band b : c.image.bands()) bands += std::string(bands.empty() ? "" : "+") + std::string(bandName(b));
    std::string part = c.name + " " + sizeText(c.image.size()) + " " + bands;
    if (c.truth && !c.truth->classes.empty()) part += ", classes";
    if (c.truth && !c.truth->vegetation.empty()) part += ", vegetation";
    if (c.truth && !c.truth->depth.empty()) part += ", depth";
    if (c.motion && !c.motion->flow.empty()) part += ", flow";
    add(part);
  }
  for (const LidarSweep& s : f.scans) {
    std::string part = s.name + " " + std::to_string(s.cloud.size()) + " points";
    if (s.order != ScanOrder::Unknown) part += " (" + std::string(scanOrderName(s.order)) + ")";
    if (s.cloud.hasLabels()) part += ", labels";
    add(part);
  }
  if (f.pmd) {
    char mhz[32];
    std::snprintf(mhz, sizeof mhz, "%.0f MHz", f.pmd->modulationHz / 1e6);
    add("pmd " + sizeText(f.pmd->size()) + " x4 samples, " + mhz + (f.pmd->truth ? ", range truth" : ""));
  }
  if (f.stereo) {
    char b[48];
    std::snprintf(b, sizeof b, "baseline %.3f m", f.stereo->baselineM);
    add("stereo " + sizeText(f.stereo->left.size()) + ", " + b + (f.stereo->truth ? ", disparity truth" : ""));
  }
  if (!f.calibration.tables.empty()) {
    std::string roles;
    for (const auto& [role, table] : f.calibration.tables) roles += (roles.empty() ? "" : ",") + role;
    add("calibration " + roles);
  }
  return out.empty() ? "(nothing loaded)" : out;
}

void runDatasetInfo(const DatasetInfoOptions& o, Context& ctx) {
  io::SplitSpec split;
  try {
    split = io::parseSplitSpec(o.split);
  } catch (const Error& e) {
    throw Error("--split", e.problem());
  }
  SensorSet wanted;
  try {
    wanted = parseSensorSet(o.sensors);
  } catch (const Error& e) {
    throw Error("--sensors", e.problem());
  }
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  const std::vector<io::FrameItem> items = io::splitItems(ds, split);

  std::set<std::string> groups, subsets;
  for (const io::FrameItem& item : ds.items) {
    groups.insert(item.group.empty() ? item.id : item.group);
    if (!item.subset.empty()) subsets.insert(item.subset);
  }
  std::printf("dataset %s: %s, %zu items, %zu groups", o.dataset.c_str(), ds.kind.c_str(), ds.items.size(),
              groups.size());
  if (!subsets.empty()) {
    std::string s;
    for (const std::string& name : subsets) s += (s.empty() ? "" : ", ") + name;
    std::printf(", subsets %s", s.c_str());
  }
  std::printf("\nsensors: %s in some items, %s in every item\n", toString(io::sensorsOfAny(ds)).c_str(),
              toString(io::sensorsOfAll(ds)).c_str());
  std::printf("classes: pixel %s, point %s\n", ontologyText(ds.pixelOntology).c_str(),
              ontologyText(ds.pointOntology).c_str());
  const std::size_t trainItems = io::splitItems(ds, io::parseSplitSpec("train")).size();
  const std::size_t trainGroups = io::splitItems(ds, io::parseSplitSpec("train@group")).size();
  std::printf("splits: by item train %zu / test %zu; by group train %zu / test %zu\n", trainItems,
              ds.items.size() - trainItems, trainGroups, ds.items.size() - trainGroups);
  std::printf("split %s: %zu items%s\n", io::toString(split).c_str(), items.size(),
              split.itemLevel() ? "" : " (every item; points split by azimuth sector)");

  std::size_t idWidth = 2, groupWidth = 5;
  for (const io::FrameItem& item : items) {
    idWidth = std::max(idWidth, item.id.size());
    groupWidth = std::max(groupWidth, item.group.size());
  }
  std::printf("%-*s  %-*s  %s\n", static_cast<int>(idWidth), "id", static_cast<int>(groupWidth), "group",
              o.check ? "loaded" : "sensors");
  for (const io::FrameItem& item : items) {
    std::string what = toString(item.sensors);
    if (o.check) {
      try {
        what = frameSummary(io::loadFrame(ds, item, wanted));
      } catch (const std::exception& e) {
        std::vector<std::filesystem::path> files;
        for (const auto& [role, path] : item.files) files.push_back(path);
        what = "error: " + reportItemError(ctx, files, e);
      }
    }
    std::printf("%-*s  %-*s  %s\n", static_cast<int>(idWidth), item.id.c_str(), static_cast<int>(groupWidth),
                item.group.c_str(), what.c_str());
  }
}

}  // namespace

void registerDatasetCommand(CLI::App& app, Context& ctx) {
  CLI::App* group = app.add_subcommand("dataset", "Inspect frame datasets (sim:, rellis:, kitti:, semantickitti:, camvid:, ...)");
  group->require_subcommand(1);
  CLI::App* cmd = group->add_subcommand("info", "List a dataset's items, the sensors of each and its split sizes");
  auto o = std::make_shared<DatasetInfoOptions>();
  std::string kinds;
  for (const std::string& k : io::frameDatasetKinds()) kinds += (kinds.empty() ? "" : ", ") + k + ":";
  cmd->add_option("--dataset", o->dataset, "Dataset spec KIND:DIR (" + kinds + ")")->required();
  cmd->add_option("--split", o->split,
                  "Split spec: all | train | test [@item | @group | @seed | @sectors=N] | subset=NAME")
      ->capture_default_str();
  cmd->add_flag("--check", o->check, "Load every item of the split and summarise what it holds");
  cmd->add_option("--sensors", o->sensors,
                  "With --check: parts to load (all, camera, lidar, pmd, stereo, truth, motion, calibration)")
      ->capture_default_str();
  cmd->footer(
      "Listing reads file names only; --check opens the files (a bad item prints one error line,\n"
      "the others are still checked, and the exit code is 2). Layouts: docs/formats.md.\n\n"
      "Examples:\n"
      "  sylva dataset info --dataset semantickitti:../shared/data/semantickitti-mini --split test@group\n"
      "  sylva dataset info --dataset camvid:../shared/data/camvid --split subset=train\n"
      "  sylva dataset info --dataset sim:DIR --check --sensors camera,pmd");
  cmd->callback([o, &ctx] { runDatasetInfo(*o, ctx); });
}

}  // namespace sylva::cli
