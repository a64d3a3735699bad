// sylva classify cloud: per-point structure classes of point clouds with a model from
// `sylva train structure`; writes <id>.label, <id>.ply (coloured), <id>_classes.png (organised
// scans) and report.json.
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "cloud_support.hpp"
#include "command.hpp"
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
};

nlohmann::json classifyOne(const terrain::CloudClassifier& model, const std::string& id, const PointCloud& cloud,
                           io::CloudLayout layout, const std::filesystem::path& out, bool writePly) {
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
  // The products of one cloud are one unit: a failure leaves none of them (io/file_set.hpp).
  io::AtomicFileSet products;
  products.add(out / (id + ".label"), io::encodeLabelFile(labels));
  if (writePly) {
    PointCloud plain = cloud;
    plain.labels = labels;
    const std::filesystem::path ply = out / (id + ".ply");
    products.add(ply, io::encodeColoredPly(plain, colors, ply.string()));
  }
  if (!cells.empty()) products.addImage(out / (id + "_classes.png"), renderClassStrip(cells, res.classColors, 4));
  products.commit();
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& stage : res.timings.stages()) stages[stage.name] = stage.ms.value_or(0.0);
  nlohmann::json perClass = nlohmann::json::object();
  for (std::size_t k = 0; k < counts.size(); ++k) perClass[res.classNames[k]] = counts[k];
  return {{"id", id},          {"points", cloud.size()}, {"unclassified", unclassified},
          {"class_counts", perClass}, {"stage_ms", stages},     {"total_ms", wallMs}};
}

void runClassify(const ClassifyCloudOptions& o, Context& ctx) {
  reuseFreedMemory();  // clouds one after another reuse their buffers (cloud_support.hpp)
  if (o.inputs.empty() == o.dataset.empty()) throw Error("--input", "give either --input CLOUD... or --dataset SPEC");
  const std::unique_ptr<terrain::CloudClassifier> model = loadCloudModel(o.model, o.method);
  std::filesystem::create_directories(o.out);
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
  nlohmann::json perItem = nlohmann::json::array();
  Progress progress(items.size(), ctx.quiet, "clouds");
  std::size_t failed = 0;
  for (const auto& it : items) {
    try {
      const PointCloud cloud = it.fromDataset ? io::loadCloudItem(it.dsItem) : io::readPointCloud(it.path);
      perItem.push_back(classifyOne(*model, it.id, cloud, layout, o.out, !o.noPly));
    } catch (const std::exception& e) {
      ++failed;
      perItem.push_back({{"id", it.id}, {"error", reportItemError(ctx, {it.path}, e)}});
    }
    progress.step(it.id);
  }
  const LabelGrouping& g = model->grouping();
  nlohmann::json classes = nlohmann::json::array();
  for (const auto& c : g.classes) classes.push_back(c.name);
  const nlohmann::json report = {{"method", o.method},
                                 {"model", o.model},
                                 {"grouping", g.name},
                                 {"classes", classes},
                                 {"dataset", o.dataset},
                                 {"split", splitName},
                                 {"organise", layout == io::CloudLayout::Ouster64 ? "ouster" : "none"},
                                 {"unclassified_label", terrain::kUnclassifiedLabel},
                                 {"items", perItem},
                                 {"count", items.size() - failed},
                                 {"failed", failed}};
  io::writeJsonAtomic(std::filesystem::path(o.out) / "report.json", report);
  std::printf("sylva classify cloud: %zu of %zu cloud(s) classified (%s), written to %s\n", items.size() - failed,
              items.size(), o.method.c_str(), o.out.c_str());
  std::fflush(stdout);
}

}  // namespace

void registerClassifyCommand(CLI::App& app, Context& ctx) {
  CLI::App* group = app.add_subcommand("classify", "Classify point clouds");
  group->require_subcommand(1);
  CLI::App* cmd = group->add_subcommand("cloud", "Per-point structure classes (scatter / linear / surface or the "
                                                 "5 Munoz classes) of lidar point clouds");
  auto o = std::make_shared<ClassifyCloudOptions>();
  cmd->add_option("--method", o->method, "structure | lalonde (must match the model)")->required();
  cmd->add_option("--model", o->model, "Model file from 'sylva train structure'")->required();
  cmd->add_option("--input", o->inputs, "Point cloud file(s): .bin (KITTI), .ply, .pcd, .xyz_label_conf");
  cmd->add_option("--dataset", o->dataset, "Dataset spec: oakland:DIR or rellis:DIR (instead of --input)");
  cmd->add_option("--split", o->split, "auto | train | test | all (auto: oakland -> test = odd files)")
      ->capture_default_str();
  cmd->add_option("--organise", o->organise,
                  "--input only: none, or ouster (RELLIS Ouster OS1-64 .bin, organised into 64 x 2048)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_flag("--no-ply", o->noPly, "Skip the coloured PLY files");
  cmd->footer(
      "Writes OUT/<id>.label (uint32 class index per point, input order; 65535 = unclassified, e.g. no\n"
      "return), OUT/<id>.ply (points coloured by class), OUT/<id>_classes.png (organised scans: range-image\n"
      "strip, 4 pixels per ring) and OUT/report.json (class counts and per-stage milliseconds).\n\n"
      "Examples:\n"
      "  sylva classify cloud --method structure --model m3.json --dataset oakland:../shared/data/oakland --out OUT\n"
      "  sylva classify cloud --method structure --model m3.json --input ../shared/data/rellis3d-example/000104.bin "
      "--organise ouster --out OUT");
  cmd->callback([o, &ctx] { runClassify(*o, ctx); });
}

}  // namespace sylva::cli
