// sylva train structure: train the ch. 8 structure classifier or the Lalonde 2006 baseline on a
// labelled point-cloud dataset (Oakland), writing a model file (docs/formats.md).
#include <chrono>
#include <cstdio>
#include <memory>

#include "cli_util.hpp"
#include "cloud_support.hpp"
#include "command.hpp"
#include "sylva/core/error.hpp"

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
};

io::LabelGrouping groupingFor(const std::string& name, const io::CloudDataset& ds) {
  if (name == "structure" || name == "munoz") return io::builtinGrouping(ds.kind + "-" + name);
  return io::resolveGrouping(name);
}

void runTrain(const TrainStructureOptions& o, Context& ctx) {
  const io::CloudDataset ds = io::openCloudDataset(o.dataset);
  const io::LabelGrouping grouping = groupingFor(o.grouping, ds);
  const std::vector<io::CloudItem> items = splitItems(ds, resolveSplit(o.split, ds, true));
  if (items.empty()) throw Error(o.dataset, "the split holds no items");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<PointCloud> clouds;
  Progress progress(items.size(), ctx.quiet, "clouds");
  for (const auto& it : items) {
    PointCloud c = io::loadCloudItem(it);
    if (!c.hasLabels()) throw Error(it.cloud.string(), "training item has no labels");
    if (ds.layout == io::CloudLayout::Ouster64) {
      io::RangeImage ri = io::ousterRangeImage(c);
      c = std::move(ri.organised);
    }
    clouds.push_back(std::move(c));
    progress.step("read " + it.id);
  }
  const terrain::ProgressFn report = [&ctx](const std::string& line) {
    if (!ctx.quiet) {
      std::fprintf(stderr, "  %s\n", line.c_str());
      std::fflush(stderr);
    }
  };
  if (o.method == "structure") {
    terrain::StructureClassifierParams p;
    p.learner = terrain::parseStructureLearner(o.classifier);
    p.maxSamplesPerClass = o.samplesPerClass;
    p.seed = o.seed;
    p.forest.seed = o.seed;
    p.svm.seed = static_cast<std::uint32_t>(o.seed);
    terrain::StructureClassifier sc(p);
    sc.train(clouds, grouping, report);
    sc.save(o.out);
  } else if (o.method == "lalonde") {
    terrain::LalondeParams p;
    p.seed = o.seed;
    if (o.samplesPerClass) p.maxSamplesPerClass = o.samplesPerClass;
    terrain::LalondeClassifier lc(p);
    lc.train(clouds, grouping, report);
    lc.save(o.out);
  } else {
    throw Error("--method", "expected structure or lalonde, got '" + o.method + "'");
  }
  std::printf("sylva train structure: %s model (%s, grouping %s) trained on %zu cloud(s) [%s] in %.1f s, written to %s\n",
              o.method.c_str(), o.method == "structure" ? o.classifier.c_str() : "gmm", grouping.name.c_str(),
              items.size(), io::toString(resolveSplit(o.split, ds, true)), millisecondsSince(t0) / 1000.0,
              o.out.c_str());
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
  cmd->add_option("--out", o->out, "Model file to write (plus MODEL.classifier[.json] for --method structure)")
      ->required();
  cmd->footer(
      "Split: items sorted by id; even positions train, odd positions test (Oakland: 5 / 5 files).\n\n"
      "Examples:\n"
      "  sylva train structure --dataset oakland:../shared/data/oakland --grouping structure --out m3.json\n"
      "  sylva train structure --dataset oakland:../shared/data/oakland --grouping munoz --method lalonde "
      "--out lalonde5.json");
  cmd->callback([o, &ctx] { runTrain(*o, ctx); });
}

}  // namespace sylva::cli
