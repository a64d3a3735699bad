// sylva eval terrain: score `sylva classify terrain` predictions (<id>_labels.png per pixel,
// <id>.label per scan point) against a frame dataset's truth through its terrain grouping. The
// eval.json layout is `sylva eval cloud`'s (eval::MulticlassConfusion::toJson under "metrics")
// plus "mean_iou"; per pixel when the dataset has camera class truth, per point otherwise
// (SemanticKITTI); both when both exist ("metrics" = pixels, "point_metrics" = points).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "fusion_support.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/multiclass_metrics.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "terrain_support.hpp"

namespace sylva::cli {
namespace {
namespace fs = std::filesystem;

struct EvalTerrainOptions {
  std::string dataset, pred, out, split = "all", grouping;
  RerunOptions rerun;
};

// Table 9.1 precision per class (trunk .. road; "other" is not in the table).
constexpr double kTable91Precision[] = {0.543, 0.725, 0.586, 0.882, 0.864, 0.875};

double meanIou(const eval::MulticlassConfusion& c) {
  double s = 0;
  int n = 0;
  for (int k = 0; k < c.classCount(); ++k)
    if (c.truthCount(k) > 0) {
      s += c.iou(k);
      ++n;
    }
  return n ? s / n : std::nan("");
}

nlohmann::json metricsJson(const eval::MulticlassConfusion& c) {
  nlohmann::json j = c.toJson();
  const double m = meanIou(c);
  j["mean_iou"] = std::isfinite(m) ? nlohmann::json(m) : nlohmann::json(nullptr);
  return j;
}

void printTable(const char* what, const eval::MulticlassConfusion& c) {
  std::printf("%s (Table 9.1 layout):\n%-14s %9s %9s %9s %10s %10s\n", what, "class", "precision", "recall", "iou",
              "support", "table_9.1");
  for (int k = 0; k < c.classCount(); ++k) {
    const std::string& name = c.classNames()[static_cast<std::size_t>(k)];
    std::printf("%-14s %9.3f %9.3f %9.3f %10llu", name.c_str(), c.precision(k), c.recall(k), c.iou(k),
                static_cast<unsigned long long>(c.truthCount(k)));
    if (k < 6) std::printf(" %10.3f", kTable91Precision[k]);
    std::printf("\n");
  }
  std::printf("mean IoU %.3f (classes present), balanced accuracy %.3f, overall accuracy %.3f\n", meanIou(c),
              c.balancedAccuracy(), c.overallAccuracy());
}

void runEvalTerrain(const EvalTerrainOptions& o, Context& ctx) {
  const fs::path pred(o.pred);
  if (!fs::is_directory(pred)) throw Error(o.pred, "prediction folder not found (--pred takes the --out of sylva classify terrain)");
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  const LabelGrouping grouping = terrainGrouping(ds, o.grouping);
  const std::vector<std::string>& names = terrain::terrainClassNames();
  if (fs::is_regular_file(pred / "report.json")) {
    std::ifstream in(pred / "report.json");
    const nlohmann::json rep = nlohmann::json::parse(in, nullptr, false);
    if (rep.is_object() && rep.contains("classes") && rep["classes"] != nlohmann::json(names))
      throw Error((pred / "report.json").string(), "predictions are in classes " + rep["classes"].dump() +
                                                      ", the terrain classes are " + nlohmann::json(names).dump());
  }
  io::SplitSpec split;
  const std::vector<io::FrameItem> items = fusionItems(ds, o.split, split);
  const std::string outArg = o.out.empty() ? o.pred : o.out;
  const bool fileOut = deprecatedFileOut(outArg, "eval terrain", "eval.json");
  fs::path out;
  if (fileOut) {
    out = outArg;
    if (fs::exists(out) && !o.rerun.overwrite) throw Error(outArg, "exists; give --overwrite to replace it");
  } else {
    prepareOutputFolder(outArg, o.rerun, "eval terrain", "eval.json", /*exclusive=*/false);
    out = fs::path(outArg) / "eval.json";
  }
  RunReport report("eval terrain", out.parent_path());
  report.parameters() = {{"dataset", ds.spec}, {"grouping", grouping.name}, {"pred", o.pred},
                         {"split", io::toString(split)}};
  report.setPlanned(items.size());
  eval::MulticlassConfusion pixels(names), points(names);
  Progress progress(items.size(), ctx);
  for (const io::FrameItem& item : items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    const fs::path labelsPath = pred / (item.id + "_labels.png"), pointPath = pred / (item.id + ".label");
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const Frame frame = loadTerrainFrame(ds, item, item.sensors.has(Sensor::Lidar), true);
      const terrain::TerrainTruth truth = terrainTruth(frame, grouping);
      if (truth.pixelClasses.empty() && truth.pointClasses.empty()) throw Error(item.id, "item has no truth");
      eval::MulticlassConfusion px(names), pt(names);
      if (!truth.pixelClasses.empty()) {
        if (!fs::is_regular_file(labelsPath)) throw Error(labelsPath.string(), "prediction not found");
        const cv::Mat p = io::readImageFile(labelsPath);
        if (p.type() != CV_8UC1 || p.size() != truth.pixelClasses.size())
          throw Error(labelsPath.string(), "expected an 8-bit class image of " + std::to_string(truth.pixelClasses.cols) +
                                               "x" + std::to_string(truth.pixelClasses.rows));
        for (int y = 0; y < p.rows; ++y) {
          const std::uint8_t* a = truth.pixelClasses.ptr<std::uint8_t>(y);
          const std::uint8_t* b = p.ptr<std::uint8_t>(y);
          for (int x = 0; x < p.cols; ++x)
            if (a[x] < names.size() && b[x] < names.size()) px.add(a[x], b[x]);
        }
      }
      if (!truth.pointClasses.empty() && fs::is_regular_file(pointPath)) {
        const std::vector<std::uint32_t> p =
            io::readLabelFile(pointPath, static_cast<long long>(truth.pointClasses.size()));
        for (std::size_t i = 0; i < p.size(); ++i)
          if (truth.pointClasses[i] >= 0 && p[i] < names.size()) pt.add(truth.pointClasses[i], static_cast<int>(p[i]));
      } else if (truth.pixelClasses.empty()) {
        throw Error(pointPath.string(), "prediction not found (the item's truth is per point)");
      }
      pixels += px;
      points += pt;
      nlohmann::json fields = nlohmann::json::object();
      if (px.total() > 0) fields["pixel_balanced_accuracy"] = px.balancedAccuracy();
      if (pt.total() > 0) fields["point_balanced_accuracy"] = pt.balancedAccuracy();
      report.addStage("score", millisecondsSince(t0));
      report.addItem(item.id, std::move(fields));
    } catch (const std::exception& e) {
      report.addFailedItem(item.id, reportItemError(ctx, {labelsPath}, e));
    }
    progress.step(item.id);
  }
  finishBatch(ctx, report);
  if (report.written() == 0 && !report.interrupted()) {
    std::printf("sylva eval terrain: none of %zu item(s) evaluated, nothing written\n", items.size());
    std::fflush(stdout);
    return;
  }
  const bool perPixel = pixels.total() > 0;
  report.extra() = {{"metrics", metricsJson(perPixel ? pixels : points)},
                    {"protocol", perPixel ? "pixel" : "point"},
                    {"grouping", grouping.name}};
  if (perPixel && points.total() > 0) report.extra()["point_metrics"] = metricsJson(points);
  if (fileOut)
    io::writeJsonAtomic(out, report.toJson());
  else
    report.write("eval.json");
  if (report.interrupted())
    throw Interrupted(std::to_string(report.written() + report.failed()) + " of " + std::to_string(items.size()) +
                      " item(s) evaluated; " + out.string() + " is marked interrupted");
  printTable(perPixel ? "per pixel" : "per point", perPixel ? pixels : points);
  if (perPixel && points.total() > 0) printTable("per scan point", points);
  std::printf("sylva eval terrain: %zu of %zu item(s) evaluated, written to %s\n", report.written(), items.size(),
              out.string().c_str());
  std::fflush(stdout);
}

}  // namespace

void registerEvalTerrainCommand(CLI::App& app, Context& ctx) {
  CLI::App* evalCmd = app.get_subcommand("eval");  // registered by eval_command.cpp (main.cpp order)
  CLI::App* cmd = evalCmd->add_subcommand("terrain", "Score classify terrain predictions (per class precision, recall, IoU)");
  auto o = std::make_shared<EvalTerrainOptions>();
  cmd->add_option("--dataset", o->dataset, "The frames with truth: sim:DIR, rellis:DIR, semantickitti:DIR, camvid:DIR")
      ->required();
  cmd->add_option("--pred", o->pred, "The --out folder of sylva classify terrain")->required();
  cmd->add_option("-o,--out", o->out, "Folder for eval.json (default: PRED)");
  cmd->add_option("--split", o->split, "Items to score (io split grammar)")->capture_default_str();
  cmd->add_option("--grouping", o->grouping, "Label grouping; default <kind>-terrain");
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer(
      "Per pixel where the dataset has camera class truth, per scan point otherwise (and both on the\n"
      "simulator). Prints the Table 9.1 layout with the text's precision beside ours.\n\n"
      "Example:\n"
      "  sylva eval terrain --dataset sim:terrain-sims --pred terrain-out --out terrain-out");
  cmd->callback([o, &ctx] { runEvalTerrain(*o, ctx); });
}

}  // namespace sylva::cli
