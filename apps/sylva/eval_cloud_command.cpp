// sylva eval cloud: score per-point predictions (<id>.label from `sylva classify cloud`) against a
// labelled point-cloud dataset under a grouping.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "cloud_support.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/multiclass_metrics.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::cli {
namespace {

struct EvalCloudOptions {
  std::string dataset;
  std::string grouping = "structure";
  std::string pred;
  std::string out;
  std::string split = "auto";
  int sectors = 0;
  RerunOptions rerun;
};

nlohmann::json nanToNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void runEvalCloud(const EvalCloudOptions& o, Context& ctx) {
  if (std::filesystem::is_regular_file(o.pred))
    throw Error(o.pred, "--pred takes the folder holding <id>.label (the --out of sylva classify cloud), not a file");
  if (!std::filesystem::is_directory(o.pred))
    throw Error(o.pred, "prediction folder not found (--pred takes the --out folder of sylva classify cloud)");
  const io::CloudDataset ds = io::openCloudDataset(o.dataset);
  const io::LabelGrouping g = (o.grouping == "structure" || o.grouping == "munoz" || o.grouping == "vegetation")
                                  ? io::builtinGrouping(ds.kind + "-" + o.grouping)
                                  : io::resolveGrouping(o.grouping);
  std::vector<std::string> names;
  std::vector<cv::Vec3b> colors;
  for (const auto& c : g.classes) {
    names.push_back(c.name);
    colors.push_back(c.colorBgr);
  }
  const std::filesystem::path pred(o.pred);
  // The predictions must be in the same classes: check report.json when classify wrote one.
  if (std::filesystem::is_regular_file(pred / "report.json")) {
    std::ifstream in(pred / "report.json");
    const nlohmann::json rep = nlohmann::json::parse(in, nullptr, false);
    if (rep.is_object() && rep.contains("classes") && rep["classes"].get<std::vector<std::string>>() != names)
      throw Error((pred / "report.json").string(), "predictions are in classes " + rep["classes"].dump() +
                                                      ", grouping " + g.name + " has " + nlohmann::json(names).dump());
  }
  if (o.sectors < 0 || o.sectors > 1024) throw Error("--sectors", "must be in 0..1024");
  if (o.sectors > 0 && ds.layout != io::CloudLayout::Ouster64)
    throw Error("--sectors", "azimuth sectors need an organised (Ouster) dataset such as rellis:DIR");
  const io::CloudSplit split = o.sectors ? resolveSectorSplit(o.split, o.sectors, false) : resolveSplit(o.split, ds, false);
  const std::vector<io::CloudItem> items = splitItems(ds, o.sectors ? io::CloudSplit::All : split);
  // eval.json goes to OUT (a folder, default PRED); the old `--out FILE.json` is deprecated.
  const std::string outArg = o.out.empty() ? o.pred : o.out;
  std::filesystem::path out;
  const bool fileOut = deprecatedFileOut(outArg, "eval cloud", "eval.json");
  if (fileOut) {
    out = outArg;
    if (std::filesystem::exists(out) && !o.rerun.overwrite) throw Error(outArg, "exists; give --overwrite to replace it");
  } else {
    prepareOutputFolder(outArg, o.rerun, "eval cloud", "eval.json", /*exclusive=*/false);
    out = std::filesystem::path(outArg) / "eval.json";
  }
  RunReport report("eval cloud", out.parent_path());
  report.parameters() = {{"dataset", o.dataset}, {"grouping", g.name}, {"pred", o.pred},
                         {"split", io::toString(split)}, {"sectors", o.sectors}};
  report.setPlanned(items.size());
  eval::MulticlassConfusion pooled(names);
  std::map<std::uint32_t, std::vector<std::uint64_t>> bySource;  // id -> counts per predicted class (+unclassified)
  std::uint64_t unclassifiedTruth = 0;
  Progress progress(items.size(), ctx, "clouds");
  for (const auto& it : items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    const std::filesystem::path labelPath = pred / (it.id + ".label");
    try {
      const auto t0 = std::chrono::steady_clock::now();
      if (!it.hasTruth) throw Error(it.cloud.string(), "item has no truth labels");
      const PointCloud cloud = io::loadCloudItem(it);
      const std::vector<std::uint32_t> p = io::readLabelFile(labelPath, static_cast<long long>(cloud.size()));
      std::vector<int> truth = terrain::classesOfLabels(cloud.labels, g, it.cloud.string());
      std::vector<std::uint8_t> scored(cloud.size(), 1);  // 0: outside the split's sectors
      if (o.sectors) {
        const io::RangeImage ri = io::ousterRangeImage(cloud);
        std::fill(scored.begin(), scored.end(), 0);
        for (int r = 0; r < ri.index.rows; ++r)
          for (int c = 0; c < ri.index.cols; ++c) {
            const int idx = ri.index.at<int>(r, c);
            if (idx >= 0 && columnInSplit(c, ri.index.cols, o.sectors, split)) scored[static_cast<std::size_t>(idx)] = 1;
          }
      }
      eval::MulticlassConfusion conf(names);
      std::vector<int> predicted(p.size());
      std::uint64_t itemUnclassified = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (!scored[i]) {  // drawn in the picture, not scored
          truth[i] = -1;
          predicted[i] = p[i] < names.size() ? static_cast<int>(p[i]) : -1;
          continue;
        }
        if (p[i] == terrain::kUnclassifiedLabel) {
          predicted[i] = -1;
          if (truth[i] >= 0) ++itemUnclassified;
        } else if (p[i] >= names.size()) {
          throw Error(labelPath.string(), "class index " + std::to_string(p[i]) + " out of range for " + g.name);
        } else {
          predicted[i] = static_cast<int>(p[i]);
        }
        if (truth[i] >= 0 && predicted[i] >= 0) conf.add(truth[i], predicted[i]);
        auto& row = bySource[cloud.labels[i]];
        if (row.empty()) row.assign(names.size() + 1, 0);
        ++row[predicted[i] >= 0 ? static_cast<std::size_t>(predicted[i]) : names.size()];
      }
      unclassifiedTruth += itemUnclassified;
      pooled += conf;
      nlohmann::json fields = {{"points", cloud.size()},
                               {"unclassified_truth_points", itemUnclassified},
                               {"balanced_accuracy", nanToNull(conf.balancedAccuracy())},
                               {"overall_accuracy", nanToNull(conf.overallAccuracy())}};
      std::vector<std::pair<std::string, std::filesystem::path>> outputs;
      if (ds.layout == io::CloudLayout::Ouster64) {
        // Truth (top) over prediction (bottom) as range-image strips; ignored truth grey.
        const io::RangeImage ri = io::ousterRangeImage(cloud);
        std::vector<int> t2 = truth;
        for (auto& t : t2)
          if (t < 0) t = -2;
        cv::Mat tc = cellClassImage(ri, t2);
        for (int r = 0; r < tc.rows; ++r)
          for (int c = 0; c < tc.cols; ++c)
            if (ri.index.at<int>(r, c) < 0) tc.at<int>(r, c) = -1;
        cv::Mat both;
        cv::vconcat(renderClassStrip(tc, colors, 4), renderClassStrip(cellClassImage(ri, predicted), colors, 4), both);
        const std::filesystem::path picture = out.parent_path() / (it.id + "_truth_vs_pred.png");
        io::writeImageAtomic(picture, withLegend(both, names, colors));
        outputs.emplace_back("truth_vs_pred", picture);
      }
      report.addStage("score", millisecondsSince(t0));
      report.addItem(it.id, std::move(fields), outputs);
    } catch (const std::exception& e) {
      report.addFailedItem(it.id, reportItemError(ctx, {labelPath}, e));
    }
    progress.step(it.id);
  }
  nlohmann::json sources = nlohmann::json::array();
  for (const auto& [id, row] : bySource) {
    nlohmann::json predictedAs = nlohmann::json::object();
    std::uint64_t total = 0;
    for (auto v : row) total += v;
    for (std::size_t k = 0; k < names.size(); ++k) predictedAs[names[k]] = row[k];
    predictedAs["unclassified"] = row[names.size()];
    const auto nameIt = ds.labelNames.find(id);
    const int cls = g.classOf(id);
    sources.push_back({{"id", id},
                       {"name", nameIt != ds.labelNames.end() ? nameIt->second : std::string()},
                       {"class", cls >= 0 ? names[static_cast<std::size_t>(cls)] : std::string("ignore")},
                       {"points", total},
                       {"predicted", predictedAs}});
  }
  report.extra() = {{"metrics", pooled.toJson()},
                    {"grouping", g.name},
                    {"sectors", o.sectors},
                    {"unclassified_truth_points", unclassifiedTruth},
                    {"per_source_label", sources}};
  finishBatch(ctx, report);
  if (report.written() == 0 && !report.interrupted()) {
    // Nothing evaluated: no eval.json, so a failed run never replaces a good report.
    std::printf("sylva eval cloud: none of %zu cloud(s) evaluated, nothing written\n", items.size());
    std::fflush(stdout);
    return;
  }
  if (fileOut)
    io::writeJsonAtomic(out, report.toJson());
  else
    report.write("eval.json");
  if (report.interrupted())
    throw Interrupted(std::to_string(report.written() + report.failed()) + " of " + std::to_string(items.size()) +
                      " cloud(s) evaluated; " + out.string() + " is marked interrupted");
  const std::size_t failed = report.failed();
  std::printf("%-14s %9s %9s %9s\n", "class", "precision", "recall", "iou");
  for (int k = 0; k < pooled.classCount(); ++k)
    std::printf("%-14s %9.4f %9.4f %9.4f\n", names[static_cast<std::size_t>(k)].c_str(), pooled.precision(k),
                pooled.recall(k), pooled.iou(k));
  std::printf("balanced accuracy %.4f, overall accuracy %.4f over %llu points\n", pooled.balancedAccuracy(),
              pooled.overallAccuracy(), static_cast<unsigned long long>(pooled.total()));
  std::printf("sylva eval cloud: %zu of %zu cloud(s) evaluated, written to %s\n", items.size() - failed,
              items.size(), out.string().c_str());
  std::fflush(stdout);
}

}  // namespace

void registerEvalCloudCommand(CLI::App& app, Context& ctx) {
  CLI::App* evalCmd = app.get_subcommand("eval");  // registered by eval_command.cpp (main.cpp order)
  CLI::App* cmd = evalCmd->add_subcommand(
      "cloud", "Per-point confusion, precision, recall, IoU and balanced accuracy of cloud classifications");
  auto o = std::make_shared<EvalCloudOptions>();
  cmd->add_option("--dataset", o->dataset, "Labelled clouds: oakland:DIR or rellis:DIR")->required();
  cmd->add_option("--grouping", o->grouping, "structure | munoz | vegetation (fusion .label files) | a grouping YAML file (must match the model)")
      ->capture_default_str();
  cmd->add_option("-p,--pred", o->pred, "Folder with <id>.label from 'sylva classify cloud'")->required();
  cmd->add_option("-o,--out", o->out,
                  "Folder of eval.json (default PRED); an old-style FILE.json is a deprecated alias");
  addRerunOptions(*cmd, o->rerun, false);
  cmd->add_option("--split", o->split, "auto | train | test | all (auto: oakland -> test = odd files)")
      ->capture_default_str();
  cmd->add_option("--sectors", o->sectors,
                  "Organised scans: score only the split's azimuth sectors of N (test = odd sectors; 0 = off)")
      ->capture_default_str();
  cmd->footer(
      "eval.json: {\"metrics\": {\"confusion\": [[...]] (rows = truth), \"classes\", \"per_class\": [{\"name\",\n"
      "\"precision\", \"recall\", \"iou\", \"support\"}], \"overall_accuracy\", \"balanced_accuracy\"}, \"items\",\n"
      "\"per_source_label\": [{\"id\", \"name\", \"class\", \"points\", \"predicted\": {class: count}}]}. Points whose\n"
      "truth id the grouping ignores are not scored; unclassified predictions are counted apart.\n\n"
      "Examples (after the examples of sylva classify cloud --help):\n"
      "  sylva eval cloud --dataset oakland:../shared/data/oakland --grouping structure --pred OUT-m3\n"
      "  sylva eval cloud --dataset rellis:../shared/data/rellis3d-example --grouping structure --pred OUT-rellis \\\n"
      "      --sectors 8 --out eval-rellis");
  cmd->callback([o, &ctx] { runEvalCloud(*o, ctx); });
}

}  // namespace sylva::cli
