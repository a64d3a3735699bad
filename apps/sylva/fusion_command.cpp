// sylva train fusion: train the ch. 4 camera + lidar fusion classifier on the frames of a dataset
// split (camera truth per pixel) and write its model file (docs/formats.md "Fusion model files").
// Detection with the model is `sylva detect vegetation --method fusion` (fusion_support.hpp).
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "fusion_support.hpp"
#include "interrupt.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/split.hpp"

namespace sylva::cli {
namespace {

struct TrainFusionOptions {
  std::string dataset;
  std::string split = "train@group";
  std::string features = "all";
  std::vector<std::string> sets;
  std::string out;
  bool overwrite = false;
};

vegetation::FusionParams fusionParams(const TrainFusionOptions& o) {
  vegetation::FusionParams p;
  try {
    vegetation::FusionParams::table().set(p, "features", o.features, "fusion");
  } catch (const Error& e) {
    throw Error("--features", e.problem());
  }
  try {
    applySetEntries(p, vegetation::FusionParams::table(), "fusion", o.sets);
    p.validate();
  } catch (const Error& e) {
    if (e.subject() == "--set") throw;
    throw Error("--set", e.what());
  }
  return p;
}

void runTrainFusion(const TrainFusionOptions& o, Context& ctx) {
  const vegetation::FusionParams params = fusionParams(o);
  const std::filesystem::path out(o.out);
  if (std::filesystem::is_directory(out)) throw Error(o.out, "is a folder; --out takes the model file to write");
  if (std::filesystem::exists(out) && !o.overwrite) throw Error(o.out, "exists; give --overwrite to replace it");
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  io::SplitSpec split;
  const std::vector<io::FrameItem> items = fusionItems(ds, o.split, split);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Frame> frames;
  Progress progress(items.size(), ctx, "frames");
  for (const io::FrameItem& item : items) {
    Frame f = loadFusionFrame(ds, item, true);
    const CameraImage* cam = f.camera();
    if (!cam->truth || cam->truth->vegetation.empty())
      throw Error(item.id, "training item has no per-pixel vegetation truth");
    frames.push_back(std::move(f));
    progress.step(item.id);
    throwIfInterrupted();
  }
  const double readMs = millisecondsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  const vegetation::FusionClassifier model = vegetation::FusionClassifier::train(frames, params);
  throwIfInterrupted();
  nlohmann::json doc = model.toDocument();
  nlohmann::json ids = nlohmann::json::array();
  for (const io::FrameItem& item : items) ids.push_back(item.id);
  doc["training"] = {{"dataset", ds.spec}, {"split", io::toString(split)}, {"items", ids},
                     {"read_ms", readMs}, {"train_ms", millisecondsSince(t1)}};
  io::writeJsonAtomic(out, doc);
  std::printf(
      "sylva train fusion: %s features, %zu region(s) of %zu frame(s) [%s], C %g gamma %g (CV balanced accuracy "
      "%.3f), written to %s\n",
      o.features.c_str(), model.trainingRegions(), frames.size(), io::toString(split).c_str(),
      model.gridSearch().bestC, model.gridSearch().bestGamma, model.gridSearch().bestScore, o.out.c_str());
  std::fflush(stdout);
}

}  // namespace

void registerTrainFusionCommand(CLI::App& app, Context& ctx) {
  CLI::App* cmd = trainGroup(app)->add_subcommand(
      "fusion", "Camera + lidar fusion vegetation classifier (ch. 4: depth + colour regions, Table 4.2 features, "
                "RBF SVM)");
  auto o = std::make_shared<TrainFusionOptions>();
  cmd->add_option("--dataset", o->dataset, "Camera + lidar frames with pixel truth: sim:DIR (or rellis:DIR)")
      ->required();
  cmd->add_option("--split", o->split, "Items to train on (io split grammar: train@group, all, train@item, ...)")
      ->capture_default_str();
  cmd->add_option("--features", o->features, "all | 2d | 3d (Table 4.2's six, or the ablations)")
      ->capture_default_str();
  cmd->add_option("--set", o->sets, "Override one fusion parameter, KEY=VALUE (repeatable), e.g. fusion.colourWeight=2");
  cmd->add_option("-o,--out", o->out, "Model file to write (JSON)")->required();
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing model file");
  cmd->footer(
      "Split: groups are the simulator's run folders (one preset + seed) or the SemanticKITTI sequences,\n"
      "sorted by name; train@group keeps the even ones. Parameters: docs/methods.md \"Fusion\".\n\n"
      "Examples:\n"
      "  sylva synth scene --preset forest-trail --seed 21 --size 320x240 --out sims/forest-trail_21\n"
      "  sylva train fusion --dataset sim:sims --split all --out fusion.json\n"
      "  sylva train fusion --dataset sim:sims --features 2d --set fusion.colourWeight=0 --out fusion2d.json");
  cmd->callback([o, &ctx] { runTrainFusion(*o, ctx); });
}

}  // namespace sylva::cli
