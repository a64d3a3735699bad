// sylva train terrain / sylva classify terrain: the ch. 9 six-class terrain classifier
// (terrain/terrain_classifier.hpp) trained on a frame dataset's truth through its terrain grouping,
// and applied to the frames of a dataset (outputs: terrain_support.hpp).
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "fusion_support.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "terrain_support.hpp"

namespace sylva::cli {
namespace {

struct TrainTerrainOptions {
  std::string dataset, split = "all", classifier = "ova", grouping, out;
  std::vector<std::string> sets;
  bool overwrite = false;
};

terrain::TerrainParams terrainParams(const std::string& classifier, const std::vector<std::string>& sets) {
  terrain::TerrainParams p;
  try {
    terrain::TerrainParams::table().set(p, "learner", classifier, "terrain");
  } catch (const Error& e) {
    throw Error("--classifier", e.problem());
  }
  try {
    applySetEntries(p, terrain::TerrainParams::table(), "terrain", sets);
    p.validate();
  } catch (const Error& e) {
    if (e.subject() == "--set") throw;
    throw Error("--set", e.what());
  }
  return p;
}

void runTrainTerrain(const TrainTerrainOptions& o, Context& ctx) {
  const terrain::TerrainParams params = terrainParams(o.classifier, o.sets);
  const std::filesystem::path out(o.out);
  if (std::filesystem::is_directory(out)) throw Error(o.out, "is a folder; --out takes the model file to write");
  if (std::filesystem::exists(out) && !o.overwrite) throw Error(o.out, "exists; give --overwrite to replace it");
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  const LabelGrouping grouping = terrainGrouping(ds, o.grouping);
  io::SplitSpec split;
  const std::vector<io::FrameItem> items = fusionItems(ds, o.split, split);
  const bool withScan = params.regions == terrain::TerrainRegionMode::Regions;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Frame> frames;
  std::vector<terrain::TerrainTruth> truths;
  Progress progress(items.size(), ctx, "frames");
  for (const io::FrameItem& item : items) {
    Frame f = loadTerrainFrame(ds, item, withScan, true);
    terrain::TerrainTruth t = terrainTruth(f, grouping);
    if (t.pixelClasses.empty() && t.pointClasses.empty())
      throw Error(item.id, "training item has no pixel or point truth");
    frames.push_back(std::move(f));
    truths.push_back(std::move(t));
    progress.step(item.id);
    throwIfInterrupted();
  }
  const double readMs = millisecondsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  const terrain::TerrainClassifier model = terrain::TerrainClassifier::train(frames, truths, params);
  throwIfInterrupted();
  nlohmann::json doc = model.toDocument();
  nlohmann::json ids = nlohmann::json::array();
  for (const io::FrameItem& item : items) ids.push_back(item.id);
  doc["training"] = {{"dataset", ds.spec}, {"grouping", grouping.name}, {"split", io::toString(split)},
                     {"items", ids}, {"read_ms", readMs}, {"train_ms", millisecondsSince(t1)}};
  io::writeJsonAtomic(out, doc);
  std::printf("sylva train terrain: %s, %s features, %zu region(s) of %zu frame(s) [%s], classes",
              terrain::toString(params.learner), model.uses3d() ? "2D + 3D" : "2D-only", model.trainingRegions(),
              frames.size(), io::toString(split).c_str());
  for (const std::string& c : model.trainedClasses()) std::printf(" %s", c.c_str());
  std::printf("\n");
  for (const terrain::ClassSelection& s : model.selection()) {
    std::printf("  %-14s features:", s.className.c_str());
    for (const terrain::SelectionStep& st : s.steps) std::printf(" +%s (CV %.3f)", st.group.c_str(), st.score);
    std::printf("\n");
  }
  std::printf("written to %s\n", o.out.c_str());
  std::fflush(stdout);
}

struct ClassifyTerrainOptions {
  std::string dataset, split = "all", model, grouping, out;
  RerunOptions rerun;
};

void runClassifyTerrain(const ClassifyTerrainOptions& o, Context& ctx) {
  const terrain::TerrainClassifier model = readTerrainModel(o.model);
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  const LabelGrouping grouping = terrainGrouping(ds, o.grouping);
  io::SplitSpec split;
  const std::vector<io::FrameItem> items = fusionItems(ds, o.split, split);
  const std::filesystem::path outDir(o.out);
  prepareOutputFolder(outDir, o.rerun, "classify terrain");
  RunReport report("classify terrain", outDir);
  report.parameters() = {{"inputs", {{"dataset", ds.spec}, {"kind", ds.kind}, {"split", io::toString(split)}}},
                         {"model", o.model},
                         {"terrain", terrain::TerrainParams::table().toJson(model.params())}};
  report.extra()["classes"] = terrain::terrainClassNames();
  report.extra()["trained_classes"] = model.trainedClasses();
  report.setPlanned(items.size());
  Progress progress(items.size(), ctx);
  for (const io::FrameItem& item : items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& [role, p] : item.files) files.push_back(p);
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const Frame frame = loadTerrainFrame(ds, item, model.uses3d(), false);
      if (model.uses3d() && frame.scan() == nullptr)
        throw Error(item.id, "the model uses 3D features and the item has no lidar scan");
      const double readMs = millisecondsSince(t0);
      const terrain::TerrainResult r = model.classify(frame);
      const auto t1 = std::chrono::steady_clock::now();
      const std::filesystem::path base = outDir / item.id;
      const std::filesystem::path classes = base.string() + "_classes.png", labels = base.string() + "_labels.png",
                                  label = base.string() + ".label";
      std::vector<Product> products = {imageProduct(classes, terrainClassPicture(r.classes, grouping)),
                                       imageProduct(labels, r.classes)};
      std::vector<std::pair<std::string, std::filesystem::path>> outputs = {{"classes", classes}, {"labels", labels}};
      std::size_t seen = 0;
      if (model.uses3d()) {
        std::vector<std::uint32_t> words(r.pointClasses.size(), 65535u);
        for (std::size_t i = 0; i < words.size(); ++i)
          if (r.pointClasses[i] != terrain::kTerrainUnknown) {
            words[i] = r.pointClasses[i];
            ++seen;
          }
        products.push_back(Product{label, [words](const std::filesystem::path& p) { io::writeLabelFile(p, words); }});
        outputs.emplace_back("label", label);
      }
      writeAllOrNothing(products);
      report.addStages(r.timings);
      report.addStage("read", readMs);
      report.addStage("write", millisecondsSince(t1));
      nlohmann::json share = nlohmann::json::object();
      const double pixels = static_cast<double>(r.classes.total());
      for (std::size_t c = 0; c < terrain::terrainClassNames().size(); ++c)
        share[terrain::terrainClassNames()[c]] = cv::countNonZero(r.classes == c) / pixels;
      report.addItem(item.id,
                     {{"regions", r.regions}, {"lidar_regions", r.lidarRegions}, {"points_in_view", seen},
                      {"class_fraction", share}},
                     outputs);
    } catch (const std::exception& e) {
      report.addFailedItem(item.id, reportItemError(ctx, files, e));
    }
    progress.step(item.id);
  }
  report.write();
  finishBatch(ctx, report);
  if (report.interrupted())
    throw Interrupted(std::to_string(report.written() + report.failed()) + " of " + std::to_string(items.size()) +
                      " item(s) done; " + (outDir / "report.json").string() + " lists them");
  std::printf("sylva classify terrain: %zu of %zu item(s) written to %s", report.written(), items.size(),
              outDir.string().c_str());
  if (report.failed()) std::printf(" (%zu failed)", report.failed());
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

void registerTrainTerrainCommand(CLI::App& app, Context& ctx) {
  CLI::App* cmd = trainGroup(app)->add_subcommand(
      "terrain", "Six-class terrain classifier (ch. 9: trunk, human, wall/building, sky, vegetation, road + other)");
  auto o = std::make_shared<TrainTerrainOptions>();
  cmd->add_option("--dataset", o->dataset,
                  "Frames with truth: sim:DIR, rellis:DIR, semantickitti:DIR (camera + lidar) or camvid:DIR (2D only)")
      ->required();
  cmd->add_option("--split", o->split, "Items to train on (io split grammar: all, train@group, ...)")->capture_default_str();
  cmd->add_option("--classifier", o->classifier, "multiclass | ova | forest")->capture_default_str();
  cmd->add_option("--grouping", o->grouping,
                  "Label grouping (built-in name or YAML file); default <kind>-terrain (data/groupings)");
  cmd->add_option("--set", o->sets, "Override one terrain parameter, KEY=VALUE (repeatable), e.g. terrain.regions=blocks");
  cmd->add_option("-o,--out", o->out, "Model file to write (JSON)")->required();
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing model file");
  cmd->footer(
      "The one-vs-all classifier prints the feature groups forward selection chose for each class.\n"
      "Parameters and feature definitions: docs/methods.md \"Terrain classifier\".\n\n"
      "Examples:\n"
      "  sylva synth scene --preset campus --seed 21 --size 320x240 --out terrain-sims/campus_21\n"
      "  sylva train terrain --dataset sim:terrain-sims --classifier ova --out terrain-ova.json\n"
      "  sylva train terrain --dataset sim:terrain-sims --classifier multiclass --out terrain-mc.json");
  cmd->callback([o, &ctx] { runTrainTerrain(*o, ctx); });
}

void registerClassifyTerrainCommand(CLI::App& app, Context& ctx) {
  CLI::App* group = app.get_subcommand("classify");  // registered by classify_command.cpp (main.cpp order)
  CLI::App* cmd = group->add_subcommand("terrain", "Six terrain classes per pixel and per scan point (ch. 9 model)");
  auto o = std::make_shared<ClassifyTerrainOptions>();
  cmd->add_option("--model", o->model, "Model file from sylva train terrain")->required();
  cmd->add_option("--dataset", o->dataset, "Frames: sim:DIR, rellis:DIR, semantickitti:DIR, camvid:DIR")->required();
  cmd->add_option("--split", o->split, "Items to classify (io split grammar)")->capture_default_str();
  cmd->add_option("--grouping", o->grouping, "Grouping for the class colours; default <kind>-terrain");
  cmd->add_option("-o,--out", o->out, "Output folder")->required();
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer(
      "Writes <id>_classes.png (colour), <id>_labels.png (class index, 255 unknown), <id>.label (per scan\n"
      "point, 65535 unseen) and report.json.\n\n"
      "Example:\n"
      "  sylva classify terrain --model terrain-ova.json --dataset sim:terrain-sims --out terrain-out");
  cmd->callback([o, &ctx] { runClassifyTerrain(*o, ctx); });
}

}  // namespace sylva::cli
