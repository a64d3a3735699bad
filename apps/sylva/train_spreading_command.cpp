// sylva train spreading — learn w1, w2 of eq. 6.17 from a dataset with truth (§6.4's constraint
// D_ij <= D_ip for joined vegetation pixels), then the thresholds τ_up, τ_low, η_up, η_low (or
// useMndvi = false) by a grid search over the training items, and write a spreading parameter file.
//
//   sylva train spreading --dataset D [--layout L] [--params BASE.json] [--set key=value ...]
//                         [--split all|even|odd] [--step 0.01] [--learn index,weights,thresholds]
//                         [--criterion iou|balanced] [--tau-up LIST] [--tau-low LIST]
//                         [--eta-up LIST] [--eta-low LIST] [--no-mndvi] --out PARAMS.json
//
// Output (JSON, written atomically): {"spreading": {every SpreadingParams field, learned ones
// replaced}, "training": {"dataset", "split", "items", "learn", "w1", "w2", "score", "positives",
// "negatives", "curve": [[w1, score], ...], "thresholds": {"criterion", "best": {...}, "grid":
// {...}, "candidates": [[tauUp, tauLow, etaUp|null, etaLow|null, useMndvi, meanIou, tpRate, tnRate],
// ...]}, "lighting": {"by_group": {group: {"good": n, "harsh": n}}}}}. The file loads back with
// --params (and loadSpreadingParams()).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/io/labelled_images.hpp"
#include "sylva/vegetation/spreading_training.hpp"

namespace sylva::cli {

namespace {

struct TrainSpreadingOptions {
  std::string dataset;
  std::string layout;
  std::string params;
  std::vector<std::string> sets;
  std::string split = "all";
  double step = 0.01;
  std::string learn = "weights,thresholds";
  std::string criterion = "iou";
  std::string tauUp, tauLow, etaUp, etaLow;  // comma-separated grids; empty = the defaults
  bool noMndvi = false;
  std::string out;
  RerunOptions rerun;
};

// "0.3,0.35" -> {0.3, 0.35}; empty text keeps `fallback`.
std::vector<double> gridList(const std::string& text, const std::string& option, std::vector<double> fallback) {
  if (text.empty()) return fallback;
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw Error(option, "expected comma-separated numbers, got '" + item + "'");
    }
  }
  if (out.empty()) throw Error(option, "needs at least one value");
  return out;
}

void runTrainSpreading(const TrainSpreadingOptions& o, Context& ctx) {
  vegetation::SpreadingParams p;
  if (!o.params.empty()) p = vegetation::loadSpreadingParams(resolveParamsFile(o.params), p);
  // --out DIR (DIR/params.json + DIR/report.json); --out FILE.json is the deprecated form.
  const bool fileOut = deprecatedFileOut(o.out, "train spreading", "params.json");
  if (!fileOut) prepareOutputFolder(o.out, o.rerun, "train spreading");
  const auto start = std::chrono::steady_clock::now();
  applySetEntries(p, vegetation::SpreadingParams::table(), "spreading", o.sets);
  p.validate();
  if (o.split != "all" && o.split != "even" && o.split != "odd")
    throw Error("--split", "must be all, even or odd, got '" + o.split + "'");
  const io::Dataset ds = io::openDataset(o.dataset);
  std::vector<io::DatasetItem> items;
  for (std::size_t i = 0; i < ds.items.size(); ++i) {
    if ((o.split == "even" && i % 2) || (o.split == "odd" && !(i % 2))) continue;
    io::DatasetItem item = ds.items[i];
    if (!o.layout.empty()) item.layout = canonicalLayout(o.layout);
    items.push_back(std::move(item));
  }
  // The learners take labelled images, never files: io adapts the dataset's items.
  const LabelledImages samples = io::labelledImages(items);
  if (!ctx.quiet)
    std::fprintf(stderr, "train spreading: %zu item(s) of %s (split %s)\n", items.size(), ds.spec.c_str(),
                 o.split.c_str());
  bool learnIndex = false, learnWeights = false, learnThresholds = false;
  {
    std::stringstream ss(o.learn);
    std::string part;
    while (std::getline(ss, part, ',')) {
      if (part == "index")
        learnIndex = true;
      else if (part == "weights")
        learnWeights = true;
      else if (part == "thresholds")
        learnThresholds = true;
      else
        throw Error("--learn", "expected index, weights and/or thresholds, got '" + part + "'");
    }
    if (!learnIndex && !learnWeights && !learnThresholds) throw Error("--learn", "nothing to learn");
  }
  if (o.criterion != "iou" && o.criterion != "balanced")
    throw Error("--criterion", "must be iou or balanced, got '" + o.criterion + "'");
  nlohmann::json ids = nlohmann::json::array();
  for (const io::DatasetItem& it : items) ids.push_back(it.id);
  nlohmann::json training = {{"dataset", ds.spec}, {"split", o.split}, {"items", ids}, {"learn", o.learn}};
  const int stages = (learnIndex ? 1 : 0) + (learnWeights ? 1 : 0) + (learnThresholds ? 1 : 0);
  int stage = 0;
  const auto announce = [&](const std::string& what) {
    if (!ctx.quiet) std::fprintf(stderr, "train spreading [%d/%d] %s ...\n", ++stage, stages, what.c_str());
  };
  StageTimings stageMs;
  auto t = std::chrono::steady_clock::now();
  // The RGB-only colour index first: the weights' triples and the threshold grid are read on it.
  if (learnIndex) {
    announce("learning the RGB-only colour index (Fisher LDA of r, g, relative brightness) from " + std::to_string(items.size()) + " item(s)");
    const vegetation::ColourIndexLearningResult r = vegetation::learnColourIndex(samples);
    p.rgbColourIndex = true;
    p.colourIndex = r.weights;
    p.validate();
    training["colour_index"] = {{"r", r.weights.r},
                                {"g", r.weights.g},
                                {"brightness", r.weights.brightness},
                                {"bias", r.weights.bias},
                                {"plant_samples", r.plantSamples},
                                {"background_samples", r.backgroundSamples}};
    if (!ctx.quiet)
      std::fprintf(stderr, "train spreading: colour index %.3f r %+.3f g %+.3f ln(S/S_med) - %.3f (%zu plant, %zu background samples)\n",
                   r.weights.r, r.weights.g, r.weights.brightness, r.weights.bias, r.plantSamples, r.backgroundSamples);
    stageMs.record("colour_index", millisecondsSince(t));
    t = std::chrono::steady_clock::now();
  } else {
    stageMs.declare("colour_index");
  }
  if (learnWeights) {
    announce("learning w1, w2 (eq. 6.17) from the parent-rule triples of " + std::to_string(items.size()) + " item(s)");
    vegetation::WeightLearningOptions wl;
    wl.step = o.step;
    const vegetation::WeightLearningResult r = vegetation::learnSpreadingWeights(samples, p, wl);
    p.w1 = r.w1;
    p.w2 = r.w2;
    p.validate();
    nlohmann::json curve = nlohmann::json::array();
    for (const auto& [w, s] : r.curve) curve.push_back({w, s});
    training.update({{"w1", r.w1},
                     {"w2", r.w2},
                     {"score", r.score},
                     {"positives", r.positives},
                     {"negatives", r.negatives},
                     {"curve", curve}});
    if (!ctx.quiet)
      std::fprintf(stderr, "train spreading: w1 %.3f w2 %.3f (balanced constraint score %.4f over %zu + %zu triples)\n",
                   r.w1, r.w2, r.score, r.positives, r.negatives);
    stageMs.record("weights", millisecondsSince(t));
    t = std::chrono::steady_clock::now();
  } else {
    stageMs.declare("weights");
  }
  if (learnThresholds) {
    vegetation::ThresholdLearningOptions tl;
    tl.tauUp = gridList(o.tauUp, "--tau-up", tl.tauUp);
    tl.tauLow = gridList(o.tauLow, "--tau-low", tl.tauLow);
    tl.etaUp = gridList(o.etaUp, "--eta-up", tl.etaUp);
    tl.etaLow = gridList(o.etaLow, "--eta-low", tl.etaLow);
    tl.tryMndvi = !o.noMndvi;
    tl.criterion = o.criterion == "iou" ? vegetation::ThresholdCriterion::MeanIou
                                        : vegetation::ThresholdCriterion::BalancedRate;
    announce("threshold grid search (the whole detector per candidate and item, " + std::to_string(items.size()) +
             " item(s))");
    const vegetation::ThresholdLearningResult r = vegetation::learnSpreadingThresholds(samples, p, tl);
    const vegetation::ThresholdCandidate& b = r.best;
    vegetation::applyThresholds(p, b, r.rgbOnly);
    p.validate();
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    nlohmann::json cands = nlohmann::json::array();
    for (const vegetation::ThresholdCandidate& c : r.candidates)
      cands.push_back({c.tauUp, c.tauLow, num(c.etaUp), num(c.etaLow), c.useMndvi, c.meanIou, c.tpRate, c.tnRate});
    training["thresholds"] = {
        {"criterion", o.criterion},
        {"index", r.rgbOnly ? std::string(spectral::indexName(p.rgbIndex)) : std::string("ndvi")},
        {"best",
         {{"tauUp", b.tauUp}, {"tauLow", b.tauLow}, {"etaUp", num(b.etaUp)}, {"etaLow", num(b.etaLow)},
          {"useMndvi", b.useMndvi}, {"meanIou", b.meanIou}, {"tpRate", b.tpRate}, {"tnRate", b.tnRate},
          {"score", b.score}}},
        {"grid", {{"tauUp", tl.tauUp}, {"tauLow", tl.tauLow}, {"etaUp", tl.etaUp}, {"etaLow", tl.etaLow},
                  {"tryMndvi", tl.tryMndvi}}},
        {"columns", {"tauUp", "tauLow", "etaUp", "etaLow", "useMndvi", "meanIou", "tpRate", "tnRate"}},
        {"candidates", cands}};
    // The lighting check of every training item against its group (synthetic: the manifest's
    // lighting group), so a file records how its c was chosen.
    std::map<std::string, std::pair<int, int>> byGroup;
    for (std::size_t i = 0; i < items.size(); ++i) {
      auto& g = byGroup[items[i].group.empty() ? "-" : items[i].group];
      (r.lighting[i] == vegetation::Lighting::Good ? g.first : g.second)++;
    }
    nlohmann::json lighting = nlohmann::json::object();
    for (const auto& [group, n] : byGroup) lighting[group] = {{"good", n.first}, {"harsh", n.second}};
    training["lighting"] = {{"by_group", lighting}};
    if (!ctx.quiet) {
      std::fprintf(stderr,
                   "train spreading: %s %.3f %s %.3f %s (mean IoU %.4f, TP %.3f TN %.3f; %zu candidates)\n",
                   r.rgbOnly ? "rgbTauUp" : "tauUp", b.tauUp, r.rgbOnly ? "rgbTauLow" : "tauLow", b.tauLow,
                   b.useMndvi ? ("etaUp " + std::to_string(b.etaUp) + " etaLow " + std::to_string(b.etaLow)).c_str()
                              : "useMndvi false",
                   b.meanIou, b.tpRate, b.tnRate, r.candidates.size());
      for (const auto& [group, n] : byGroup)
        std::fprintf(stderr, "train spreading: lighting check, group %s: %d good, %d harsh\n", group.c_str(),
                     n.first, n.second);
    }
  }
  if (learnThresholds)
    stageMs.record("thresholds", millisecondsSince(t));
  else
    stageMs.declare("thresholds");
  throwIfInterrupted("nothing was written");
  const nlohmann::json out = {{"spreading", vegetation::toJson(p)}, {"training", training}};
  const std::filesystem::path paramsPath = fileOut ? std::filesystem::path(o.out) : std::filesystem::path(o.out) / "params.json";
  io::writeJsonAtomic(paramsPath, out);
  if (!fileOut) {
    RunReport report("train spreading", o.out);
    report.parameters() = {{"dataset", ds.spec}, {"split", o.split},         {"learn", o.learn},
                           {"criterion", o.criterion}, {"base_params", o.params}, {"set", o.sets},
                           {"layout", o.layout}};
    report.setPlanned(1);
    report.addItem("params", {{"training_items", ids}}, {{"params", paramsPath}});
    report.addStages(stageMs);
    report.extra()["training_ms"] = millisecondsSince(start);
    report.write();
  }
  if (!ctx.quiet) std::fprintf(stderr, "train spreading: -> %s\n", paramsPath.string().c_str());
}

}  // namespace

void registerTrainSpreadingCommand(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<TrainSpreadingOptions>();
  CLI::App* cmd = trainGroup(app)->add_subcommand(
      "spreading",
      "Learn the spreading detector's w1, w2 (eq. 6.17, from the constraint D_ij <= D_ip) and its "
      "thresholds tau/eta (grid search, mean IoU on the training items)");
  cmd->add_option("--dataset", o->dataset, "Dataset with truth: cwfid:DIR, csv:FILE or synthetic:DIR")->required();
  cmd->add_option("--layout", o->layout, "Override every item's band layout (" + knownLayouts() + ")");
  cmd->add_option("--params", o->params,
                  "Start from this spreading parameter file (JSON) or built-in set: " + builtinParamsNames());
  cmd->add_option("--set", o->sets, "Override a parameter, e.g. --set spreading.useMndvi=false (repeatable)");
  cmd->add_option("--split", o->split, "Items used: all, or every other item (even = 1st, 3rd, ...; odd)")
      ->capture_default_str();
  cmd->add_option("--step", o->step, "Grid step of w1 in [0, 1]")->capture_default_str();
  cmd->add_option("--learn", o->learn,
                  "What to learn: index (RGB-only colour index), weights, thresholds (comma-separated)")
      ->capture_default_str();
  cmd->add_option("--criterion", o->criterion,
                  "Threshold criterion: iou (mean pixel IoU per item) or balanced ((TP rate + TN rate)/2, pooled)")
      ->capture_default_str();
  cmd->add_option("--tau-up", o->tauUp, "Grid of tau_up (comma-separated; default 0.3,0.35,0.4,0.429,0.5,0.6). RGB-only data: the grid of the RGB index threshold (rgbTauUp, in the index units), with --no-mndvi");
  cmd->add_option("--tau-low", o->tauLow,
                  "Grid of tau_low (default 0,0.05,0.1,0.15,0.2,0.231,0.25,0.3,0.35; only values < tau_up pair)");
  cmd->add_option("--eta-up", o->etaUp, "Grid of eta_up (default 0.92,0.94,0.95,0.961)");
  cmd->add_option("--eta-low", o->etaLow, "Grid of eta_low (default 0.85,0.9,0.92,0.956)");
  cmd->add_flag("--no-mndvi", o->noMndvi, "Only NDVI candidates (useMndvi = false)");
  cmd->add_option("-o,--out", o->out,
                  "Output folder (new or empty): OUT/params.json (the parameter file) and OUT/report.json; "
                  "a FILE.json is the deprecated form")
      ->required();
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer(
      "Examples (how the shipped parameter files were made, docs/methods.md; the second pair is small):\n"
      "  sylva train spreading --dataset cwfid:../shared/data/cwfid --split even --learn weights \\\n"
      "      --set spreading.etaUp=0.92 --set spreading.etaLow=0.90 --set spreading.tauLow=0.25 --out cwfid-params\n"
      "  sylva synth --out train --lighting all --count 1 --size 160x120 --seed 1001\n"
      "  sylva train spreading --dataset synthetic:train --tau-up 0.4,0.5 --tau-low 0.2 --out synthetic-params\n"
      "  sylva detect vegetation --dataset synthetic:train --method spreading --params synthetic-params/params.json \\\n"
      "      --out OUT-trained");
  cmd->callback([o, &ctx] { runTrainSpreading(*o, ctx); });
}

}  // namespace sylva::cli
