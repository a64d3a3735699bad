// sylva train spreading — learn w1, w2 of eq. 6.17 from a dataset with truth (§6.4's constraint
// D_ij <= D_ip for joined vegetation pixels) and write a spreading parameter file.
//
//   sylva train spreading --dataset D [--layout L] [--params BASE.json] [--set key=value ...]
//                         [--split all|even|odd] [--step 0.01] --out PARAMS.json
//
// Output (JSON, written atomically): {"spreading": {every SpreadingParams field, w1/w2 learned},
// "training": {"dataset", "split", "items", "w1", "w2", "score", "positives", "negatives",
// "curve": [[w1, score], ...]}}. The file loads back with --params (and loadSpreadingParams()).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::cli {

namespace {

struct TrainSpreadingOptions {
  std::string dataset;
  std::string layout;
  std::string params;
  std::vector<std::string> sets;
  std::string split = "all";
  double step = 0.01;
  std::string out;
};

void runTrainSpreading(const TrainSpreadingOptions& o, Context& ctx) {
  vegetation::SpreadingParams p;
  if (!o.params.empty()) p = vegetation::loadSpreadingParams(o.params, p);
  vegetation::applyOverrides(p, o.sets);
  if (o.split != "all" && o.split != "even" && o.split != "odd")
    throw Error("--split", "must be all, even or odd, got '" + o.split + "'");
  const io::Dataset ds = io::openDataset(o.dataset);
  std::vector<io::DatasetItem> items;
  for (std::size_t i = 0; i < ds.items.size(); ++i) {
    if ((o.split == "even" && i % 2) || (o.split == "odd" && !(i % 2))) continue;
    io::DatasetItem item = ds.items[i];
    if (!o.layout.empty()) item.layout = o.layout;
    items.push_back(std::move(item));
  }
  if (!ctx.quiet)
    std::fprintf(stderr, "train spreading: %zu item(s) of %s (split %s)\n", items.size(), ds.spec.c_str(),
                 o.split.c_str());
  vegetation::WeightLearningOptions wl;
  wl.step = o.step;
  const vegetation::WeightLearningResult r = vegetation::learnSpreadingWeights(items, p, wl);
  p.w1 = r.w1;
  p.w2 = r.w2;
  p.validate();
  nlohmann::json ids = nlohmann::json::array();
  for (const io::DatasetItem& it : items) ids.push_back(it.id);
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& [w, s] : r.curve) curve.push_back({w, s});
  const nlohmann::json out = {{"spreading", vegetation::toJson(p)},
                              {"training",
                               {{"dataset", ds.spec},
                                {"split", o.split},
                                {"items", ids},
                                {"w1", r.w1},
                                {"w2", r.w2},
                                {"score", r.score},
                                {"positives", r.positives},
                                {"negatives", r.negatives},
                                {"curve", curve}}}};
  io::writeJsonAtomic(o.out, out);
  if (!ctx.quiet)
    std::fprintf(stderr, "train spreading: w1 %.3f w2 %.3f (balanced constraint score %.4f over %zu + %zu triples) -> %s\n",
                 r.w1, r.w2, r.score, r.positives, r.negatives, o.out.c_str());
}

}  // namespace

void registerTrainSpreadingCommand(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<TrainSpreadingOptions>();
  CLI::App* cmd = trainGroup(app)->add_subcommand(
      "spreading", "Learn w1, w2 of the spreading detector (eq. 6.17) from the constraint D_ij <= D_ip");
  cmd->add_option("--dataset", o->dataset, "Dataset with truth: cwfid:DIR, csv:FILE or synthetic:DIR")->required();
  cmd->add_option("--layout", o->layout, "Override every item's band layout (" + knownLayouts() + ")");
  cmd->add_option("--params", o->params, "Start from this spreading parameter file (JSON)");
  cmd->add_option("--set", o->sets, "Override a parameter, e.g. --set spreading.useMndvi=false (repeatable)");
  cmd->add_option("--split", o->split, "Items used: all, or every other item (even = 1st, 3rd, ...; odd)")
      ->capture_default_str();
  cmd->add_option("--step", o->step, "Grid step of w1 in [0, 1]")->capture_default_str();
  cmd->add_option("--out", o->out, "Parameter file to write (JSON)")->required();
  cmd->footer(
      "Example (the shipped CWFID parameters, see docs/methods.md):\n"
      "  sylva train spreading --dataset cwfid:../shared/data/cwfid --split even \\\n"
      "      --set spreading.useMndvi=false --out cwfid-spreading.json");
  cmd->callback([o, &ctx] { runTrainSpreading(*o, ctx); });
}

}  // namespace sylva::cli
