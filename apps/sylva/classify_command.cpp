// sylva classify cloud: per-point structure classes of point clouds with a model from
// `sylva train structure`; writes <id>.label, <id>.ply (coloured), <id>_classes.png (organised
// scans) and report.json.
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "cloud_support.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::cli {
namespace {

struct ClassifyCloudOptions {
  std::string method;
  std::string model;
  std::vector<std::string> inputs;
  std::string dataset;
  std::string split = "auto";
  std::string organise = "none";
  std::string out;
  bool noPly = false;
  RerunOptions rerun;
};

// Classifies one cloud and writes its .label, .ply and (organised) _classes.png all or nothing.
nlohmann::json classifyOne(const terrain::CloudClassifier& model, const std::string& id, const PointCloud& cloud,
                           io::CloudLayout layout, const std::filesystem::path& out, bool writePly,
                           std::vector<std::pair<std::string, std::filesystem::path>>& outputs) {
  cv::Mat cells;
  const auto t0 = std::chrono::steady_clock::now();
  const terrain::CloudClassification res =
      classifyCloud(model, cloud, layout, layout == io::CloudLayout::Ouster64 ? &cells : nullptr);
  const double wallMs = millisecondsSince(t0);
  std::vector<std::uint32_t> labels(cloud.size());
  std::vector<std::uint64_t> counts(res.classNames.size(), 0);
  std::uint64_t unclassified = 0;
  std::vector<cv::Vec3b> colors(cloud.size(), cv::Vec3b(0, 0, 0));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int k = res.classOfPoint[i];
    if (k < 0) {
      labels[i] = terrain::kUnclassifiedLabel;
      ++unclassified;
    } else {
      labels[i] = static_cast<std::uint32_t>(k);
      ++counts[static_cast<std::size_t>(k)];
      colors[i] = res.classColors[static_cast<std::size_t>(k)];
    }
  }
  std::vector<Product> products;
  products.push_back({out / (id + ".label"), [&labels](const std::filesystem::path& p) { io::writeLabelFile(p, labels); }});
  outputs.emplace_back("labels", products.back().path);
  if (writePly) {
    products.push_back({out / (id + ".ply"), [&](const std::filesystem::path& p) {
                          PointCloud plain = cloud;
                          plain.labels = labels;
                          io::writeColoredPly(p, plain, colors);
                        }});
    outputs.emplace_back("ply", products.back().path);
  }
  if (!cells.empty()) {
    products.push_back(imageProduct(out / (id + "_classes.png"),
                                    withLegend(renderClassStrip(cells, res.classColors, 4), res.classNames, res.classColors)));
    outputs.emplace_back("classes", products.back().path);
  }
  throwIfInterrupted("the current cloud was not written");
  writeAllOrNothing(products);
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& stage : res.timings.stages()) stages[stage.name] = stage.ms.value_or(0.0);
  nlohmann::json perClass = nlohmann::json::object();
  for (std::size_t k = 0; k < counts.size(); ++k) perClass[res.classNames[k]] = counts[k];
  return {{"points", cloud.size()}, {"unclassified", unclassified}, {"class_counts", perClass},
          {"stage_ms", stages},     {"total_ms", wallMs},           {"timings", timingsJson(wallMs, res.timings)}};
}

void runClassify(const ClassifyCloudOptions& o, Context& ctx) {
  reuseFreedMemory();  // clouds one after another reuse their buffers (cloud_support.hpp)
  if (o.inputs.empty() == o.dataset.empty()) throw Error("--input", "give either --input CLOUD... or --dataset SPEC");
  // A folder written by `sylva train structure --out DIR` holds DIR/model.json; a bare name is a
  // shipped model (data/models/<name>/).
  const std::filesystem::path modelFile = cli::modelFile(o.model);
  const std::unique_ptr<terrain::CloudClassifier> model = loadCloudModel(modelFile, o.method);
  struct Item {
    std::string id;
    std::filesystem::path path;
    io::CloudItem dsItem;
    bool fromDataset;
  };
  std::vector<Item> items;
  io::CloudLayout layout = io::CloudLayout::Unorganised;
  std::string splitName = "none";
  if (!o.dataset.empty()) {
    const io::CloudDataset ds = io::openCloudDataset(o.dataset);
    layout = ds.layout;
    const io::CloudSplit split = resolveSplit(o.split, ds, false);
    splitName = io::toString(split);
    for (const auto& it : splitItems(ds, split)) items.push_back({it.id, it.cloud, it, true});
  } else {
    if (o.organise == "ouster") layout = io::CloudLayout::Ouster64;
    else if (o.organise != "none") throw Error("--organise", "expected none or ouster, got '" + o.organise + "'");
    for (const auto& in : o.inputs) {
      const std::filesystem::path p(in);
      for (const auto& it : items)
        if (it.id == p.stem().string()) throw Error("--input", "two inputs share the id '" + it.id + "'");
      items.push_back({p.stem().string(), p, {}, false});
    }
  }
  const std::map<std::string, nlohmann::json> finished =
      prepareOutputFolder(o.out, o.rerun, "classify cloud").finishedItems(o.out);
  const LabelGrouping& g = model->grouping();
  nlohmann::json classes = nlohmann::json::array();
  for (const auto& c : g.classes) classes.push_back(c.name);
  RunReport report("classify cloud", o.out);
  report.parameters() = {{"method", o.method}, {"model", modelFile.string()}, {"dataset", o.dataset},
                         {"split", splitName}, {"organise", layout == io::CloudLayout::Ouster64 ? "ouster" : "none"},
                         {"ply", !o.noPly}};
  report.setPlanned(items.size());
  Progress progress(items.size(), ctx, "clouds");
  for (const auto& it : items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    if (const auto done = finished.find(it.id); done != finished.end()) {
      report.addResumedItem(done->second);
      progress.step(it.id + " (kept)");
      continue;
    }
    try {
      const PointCloud cloud = it.fromDataset ? io::loadCloudItem(it.dsItem) : io::readPointCloud(it.path);
      if (cloud.size() == 0) throw Error(it.path.string(), "empty point cloud (0 points): nothing to classify");
      std::vector<std::pair<std::string, std::filesystem::path>> outputs;
      nlohmann::json j = classifyOne(*model, it.id, cloud, layout, o.out, !o.noPly, outputs);
      for (const auto& stage : j["timings"]["stages"]) report.addStage(stage["name"].get<std::string>(), stage["ms"].is_null() ? std::nullopt : std::optional<double>(stage["ms"].get<double>()));
      report.addItem(it.id, std::move(j), outputs);
    } catch (const Interrupted&) {
      report.markInterrupted();
      break;
    } catch (const Error& e) {
      // A grid (organised-scan) model given a plain --input cloud: say how to organise it.
      const bool needsGrid = e.subject() == "features.neighbourhood" || e.subject() == "features.ndvier";
      report.addFailedItem(
          it.id, needsGrid && !it.fromDataset
                     ? reportItemError(ctx, {it.path},
                                       Error(it.path.string(), "the model uses organised-scan (grid) features and this "
                                                               "cloud is unorganised; give --organise ouster for a "
                                                               "RELLIS-3D / Ouster OS1-64 .bin"))
                     : reportItemError(ctx, {it.path}, e));
    } catch (const std::exception& e) {
      report.addFailedItem(it.id, reportItemError(ctx, {it.path}, e));
    }
    progress.step(it.id);
  }
  report.extra()["grouping"] = g.name;
  report.extra()["classes"] = classes;
  report.extra()["unclassified_label"] = terrain::kUnclassifiedLabel;
  report.write();
  finishBatch(ctx, report);
  if (report.interrupted())
    throw Interrupted(std::to_string(report.written() + report.failed()) + " of " + std::to_string(items.size()) +
                      " cloud(s) done; " + (std::filesystem::path(o.out) / "report.json").string() +
                      " lists them (rerun with --resume to finish)");
  const std::size_t failed = report.failed();
  std::printf("sylva classify cloud: %zu of %zu cloud(s) classified (%s), written to %s\n", items.size() - failed,
              items.size(), o.method.c_str(), o.out.c_str());
  std::fflush(stdout);
}

}  // namespace

void registerClassifyCommand(CLI::App& app, Context& ctx) {
  CLI::App* group = app.add_subcommand("classify", "Classify point clouds");
  group->require_subcommand(1);
  group->footer(
      "Example:\n"
      "  sylva classify cloud --method structure --model m3 --dataset oakland:../shared/data/oakland --out OUT-m3\n"
      "Run 'sylva classify cloud --help' for its options.");
  CLI::App* cmd = group->add_subcommand("cloud", "Per-point structure classes (scatter / linear / surface or the "
                                                 "5 Munoz classes) of lidar point clouds");
  auto o = std::make_shared<ClassifyCloudOptions>();
  cmd->add_option("--method", o->method, "structure | lalonde (must match the model)")->required();
  cmd->add_option("--model", o->model,
                  "Model folder (or file) from 'sylva train structure', or a shipped model: oakland-structure, "
                  "oakland-munoz, rellis-ouster-structure (data/models/)")
      ->required();
  cmd->add_option("-i,--input", o->inputs, "Point cloud file(s): .bin (KITTI), .ply, .pcd, .xyz_label_conf");
  cmd->add_option("--dataset", o->dataset, "Dataset spec: oakland:DIR or rellis:DIR (instead of --input)");
  cmd->add_option("--split", o->split, "auto | train | test | all (auto: oakland -> test = odd files)")
      ->capture_default_str();
  cmd->add_option("--organise", o->organise,
                  "--input only: none, or ouster (RELLIS Ouster OS1-64 .bin, organised into 64 x 2048)")
      ->capture_default_str();
  cmd->add_option("-o,--out", o->out, "Output folder (new or empty; see --overwrite, --resume)")->required();
  cmd->add_flag("--no-ply", o->noPly, "Skip the coloured PLY files");
  addRerunOptions(*cmd, o->rerun, true);
  cmd->footer(
      "Writes OUT/<id>.label (uint32 class index per point, input order; 65535 = unclassified, e.g. no\n"
      "return), OUT/<id>.ply (points coloured by class), OUT/<id>_classes.png (organised scans: range-image\n"
      "strip, 4 pixels per ring, class legend below) and OUT/report.json (class counts and per-stage\n"
      "milliseconds). A cloud's files are written all or nothing; an empty cloud is an error.\n\n"
      "Examples (after the examples of sylva train structure --help):\n"
      "  sylva classify cloud --method structure --model m3 --dataset oakland:../shared/data/oakland --out OUT-m3\n"
      "  sylva classify cloud --method structure --model rellis_grid --input ../shared/data/rellis3d-example/000104.bin "
      "--organise ouster --out OUT-rellis");
  cmd->callback([o, &ctx] { runClassify(*o, ctx); });
}

}  // namespace sylva::cli
