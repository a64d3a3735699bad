// sylva train structure: train the ch. 8 structure classifier or the Lalonde 2006 baseline on a
// labelled point-cloud dataset (Oakland), writing a model file (docs/formats.md).
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "cloud_support.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"

namespace sylva::cli {
namespace {

struct TrainStructureOptions {
  std::string dataset;
  std::string grouping = "structure";
  std::string method = "structure";
  std::string classifier = "forest";
  std::string split = "auto";
  std::string out;
  std::size_t samplesPerClass = 0;
  std::uint64_t seed = 1;
  std::string neighbourhood = "radius";
  int sectors = 0;
  int trees = 0;     // 0 = ForestParams default
  int maxDepth = 0;  // 0 = ForestParams default
  std::string tuneDecision = "auto";
  double precisionKeep = 0.8;
  RerunOptions rerun;
};

// Keeps the labels of the split's azimuth sectors (cloud_support.hpp) and sets every other cell
// to an id the grouping ignores, so those points are neither drawn nor seen as truth.
void maskSectors(PointCloud& organised, int sectors, io::CloudSplit split, const io::LabelGrouping& g,
                 const std::string& subject) {
  std::uint32_t ignoreId = 0;
  bool found = false;
  for (const auto& [id, cls] : g.map)
    if (cls == io::LabelGrouping::kIgnore) {
      ignoreId = id;
      found = true;
      break;
    }
  if (!found) throw Error("--sectors", "grouping " + g.name + " ignores no id, so sectors cannot be left out");
  if (!organised.grid.organised()) throw Error(subject, "--sectors needs an organised scan");
  const int cols = organised.grid.cols;
  for (std::size_t i = 0; i < organised.size(); ++i)
    if (!columnInSplit(static_cast<int>(i % static_cast<std::size_t>(cols)), cols, sectors, split))
      organised.labels[i] = ignoreId;
}

io::LabelGrouping groupingFor(const std::string& name, const io::CloudDataset& ds) {
  if (name == "structure" || name == "munoz") return io::builtinGrouping(ds.kind + "-" + name);
  return io::resolveGrouping(name);
}

void runTrain(const TrainStructureOptions& o, Context& ctx) {
  const io::CloudDataset ds = io::openCloudDataset(o.dataset);
  const io::LabelGrouping grouping = groupingFor(o.grouping, ds);
  if (o.sectors < 0 || o.sectors > 1024) throw Error("--sectors", "must be in 0..1024");
  if (o.sectors > 0 && ds.layout != io::CloudLayout::Ouster64)
    throw Error("--sectors", "azimuth sectors need an organised (Ouster) dataset such as rellis:DIR");
  // With sectors the split is over azimuth sectors of every item, not over items.
  const io::CloudSplit split = o.sectors ? resolveSectorSplit(o.split, o.sectors, true) : resolveSplit(o.split, ds, true);
  const std::vector<io::CloudItem> items = splitItems(ds, o.sectors ? io::CloudSplit::All : split);
  if (items.empty()) throw Error(o.dataset, "the split holds no items");
  // --out DIR (DIR/model.json + its classifier files + DIR/report.json); --out FILE.json is the
  // deprecated form. The folder is checked before the clouds are read.
  const bool fileOut = deprecatedFileOut(o.out, "train structure", "model.json");
  if (!fileOut) prepareOutputFolder(o.out, o.rerun, "train structure");
  const std::filesystem::path modelPath = fileOut ? std::filesystem::path(o.out) : std::filesystem::path(o.out) / "model.json";
  const auto t0 = std::chrono::steady_clock::now();
  if (!ctx.quiet) std::fprintf(stderr, "train structure [1/2] reading %zu cloud(s)\n", items.size());
  std::vector<PointCloud> clouds;
  Progress progress(items.size(), ctx, "clouds");
  for (const auto& it : items) {
    PointCloud c = io::loadCloudItem(it);
    if (c.size() == 0) throw Error(it.cloud.string(), "empty point cloud (0 points)");
    if (!c.hasLabels()) throw Error(it.cloud.string(), "training item has no labels");
    if (ds.layout == io::CloudLayout::Ouster64) {
      io::RangeImage ri = io::ousterRangeImage(c);
      c = std::move(ri.organised);
      if (o.sectors) maskSectors(c, o.sectors, split, grouping, it.cloud.string());
    }
    clouds.push_back(std::move(c));
    progress.step("read " + it.id);
    throwIfInterrupted();
  }
  const double readMs = millisecondsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  if (!ctx.quiet) std::fprintf(stderr, "train structure [2/2] features and %s training\n", o.method.c_str());
  const terrain::ProgressFn report = [&ctx](const std::string& line) {
    if (!ctx.quiet) {
      std::fprintf(stderr, "  %s\n", line.c_str());
      std::fflush(stderr);
    }
  };
  if (o.method == "structure") {
    terrain::StructureClassifierParams p;
    try {
      p.learner = terrain::parseStructureLearner(o.classifier);
    } catch (const Error& e) {
      throw Error("--classifier", e.problem());  // the library names the parameter, the user typed the flag
    }
    p.maxSamplesPerClass = o.samplesPerClass;
    p.seed = o.seed;
    p.forest.seed = o.seed;
    p.svm.seed = static_cast<std::uint32_t>(o.seed);
    p.features.neighbourhood = terrain::parseStructureNeighbourhood(o.neighbourhood);
    // The organised mode is the dissertation's depth-image form, NDVIER (eq. 8.3) included.
    p.features.ndvier = p.features.neighbourhood == terrain::StructureNeighbourhood::Grid;
    if (o.trees) p.forest.trees = o.trees;
    if (o.maxDepth) p.forest.maxDepth = o.maxDepth;
    if (o.tuneDecision == "cv") p.tuneDecision = true;
    else if (o.tuneDecision == "auto") p.tuneDecision = clouds.size() >= 2;
    else if (o.tuneDecision != "none")
      throw Error("--tune-decision", "expected auto, cv or none, got '" + o.tuneDecision + "'");
    p.tunePrecisionKeep = o.precisionKeep;
    terrain::StructureClassifier sc(p);
    sc.train(clouds, grouping, report);
    throwIfInterrupted();
    saveCloudModel(sc, modelPath);
  } else if (o.method == "lalonde") {
    terrain::LalondeParams p;
    p.seed = o.seed;
    if (o.samplesPerClass) p.maxSamplesPerClass = o.samplesPerClass;
    terrain::LalondeClassifier lc(p);
    lc.train(clouds, grouping, report);
    throwIfInterrupted();
    saveCloudModel(lc, modelPath);
  } else {
    throw Error("--method", "expected structure or lalonde, got '" + o.method + "'");
  }
  if (!fileOut) {
    RunReport run("train structure", o.out);
    run.parameters() = {{"dataset", o.dataset},          {"grouping", grouping.name},  {"method", o.method},
                        {"classifier", o.classifier},    {"split", io::toString(split)}, {"sectors", o.sectors},
                        {"samples_per_class", o.samplesPerClass}, {"seed", o.seed}, {"neighbourhood", o.neighbourhood},
                        {"trees", o.trees},              {"max_depth", o.maxDepth},    {"tune_decision", o.tuneDecision},
                        {"tune_precision_keep", o.precisionKeep}};
    run.setPlanned(1);
    nlohmann::json ids = nlohmann::json::array();
    for (const auto& it : items) ids.push_back(it.id);
    run.addItem("model", {{"training_clouds", ids}}, {{"model", modelPath}});
    run.addFilesUnder(o.out);
    run.addStage("read", readMs);
    run.addStage("train", millisecondsSince(t1));
    run.write();
  }
  std::printf("sylva train structure: %s model (%s, grouping %s) trained on %zu cloud(s) [%s] in %.1f s, written to %s\n",
              o.method.c_str(), o.method == "structure" ? o.classifier.c_str() : "gmm", grouping.name.c_str(),
              items.size(), (std::string(io::toString(split)) + (o.sectors ? " sectors of " + std::to_string(o.sectors) : "")).c_str(),
              millisecondsSince(t0) / 1000.0,
              modelPath.string().c_str());
  std::fflush(stdout);
}

}  // namespace

void registerTrainStructureCommand(CLI::App& app, Context& ctx) {
  CLI::App* train = trainGroup(app);
  CLI::App* cmd = train->add_subcommand(
      "structure", "Lidar structure classifier (ch. 8: segments, NDVIER, conditional eigen-features) or the "
                   "Lalonde 2006 saliency/GMM baseline");
  auto o = std::make_shared<TrainStructureOptions>();
  cmd->add_option("--dataset", o->dataset, "Labelled point clouds: oakland:DIR (or rellis:DIR)")->required();
  cmd->add_option("--grouping", o->grouping,
                  "Classes: structure (scatter/linear/surface), munoz (5 classes) or a grouping YAML file")
      ->capture_default_str();
  cmd->add_option("--method", o->method, "structure | lalonde")->capture_default_str();
  cmd->add_option("--classifier", o->classifier, "structure method: forest | svm (RBF, C = 75)")->capture_default_str();
  cmd->add_option("--split", o->split, "auto | train | test | all (auto: oakland -> train = even files)")
      ->capture_default_str();
  cmd->add_option("--samples-per-class", o->samplesPerClass,
                  "Training points drawn per class (0 = default: forest 10000, svm 4000, lalonde 5000)");
  cmd->add_option("--seed", o->seed, "Sampling / learner seed")->capture_default_str();
  cmd->add_option("--neighbourhood", o->neighbourhood,
                  "structure method: radius (metric spheres, any cloud) | grid (range-image windows + NDVIER, "
                  "organised scans only)")
      ->capture_default_str();
  cmd->add_option("--sectors", o->sectors,
                  "Organised scans: cut every scan into N azimuth sectors; --split train keeps the labels of "
                  "even sectors, test odd ones (0 = off)")
      ->capture_default_str();
  cmd->add_option("--trees", o->trees, "Forest trees (0 = default 100)");
  cmd->add_option("--max-depth", o->maxDepth, "Forest tree depth (0 = default 20)");
  cmd->add_option("--tune-decision", o->tuneDecision,
                  "structure method: per-class score scales learned by leave-one-cloud-out CV on the "
                  "training clouds (cv), none, or auto (cv when there are >= 2 clouds)")
      ->capture_default_str();
  cmd->add_option("--tune-precision-keep", o->precisionKeep,
                  "decision tuning: no class's CV precision may fall below this x its untuned precision")
      ->capture_default_str();
  cmd->add_option("-o,--out", o->out,
                  "Output folder (new or empty): OUT/model.json (plus model.json.classifier[.json] for --method "
                  "structure) and OUT/report.json; a FILE.json is the deprecated form")
      ->required();
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer(
      "Split: items sorted by id; even positions train, odd positions test (Oakland: 5 / 5 files). With\n"
      "--sectors N (organised scans) the split is over azimuth sectors instead: auto = train = even sectors.\n\n"
      "Examples:\n"
      "  sylva train structure --dataset oakland:../shared/data/oakland --grouping structure --tune-decision none \\\n"
      "      --out m3\n"
      "  sylva train structure --dataset oakland:../shared/data/oakland --grouping munoz --method lalonde "
      "--out lalonde5\n"
      "  sylva train structure --dataset rellis:../shared/data/rellis3d-example --grouping structure "
      "--neighbourhood grid --sectors 8 --trees 32 --max-depth 12 --out rellis_grid");
  cmd->callback([o, &ctx] { runTrain(*o, ctx); });
}

}  // namespace sylva::cli
