// `detect vegetation --method multicam` and `eval vegetation` on sim: MultiCam frames
// (multicam_support.hpp).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "cli_util.hpp"
#include "interrupt.hpp"
#include "multicam_support.hpp"
#include "product_writer.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Product plyProduct(fs::path path, const vegetation::MultiCamResult& r) {
  PointCloud cloud;
  std::vector<cv::Vec3b> colours;
  for (int j = 0; j < r.points.rows; ++j)
    for (int i = 0; i < r.points.cols; ++i) {
      const cv::Vec3f p = r.points.at<cv::Vec3f>(j, i);
      if (!std::isfinite(p[0])) continue;
      cloud.push(p[0], p[1], p[2]);
      cloud.labels.push_back(r.pointClasses.at<std::uint8_t>(j, i));
      colours.push_back(r.pointColours.at<cv::Vec3b>(j, i));
    }
  const std::string bytes = io::encodeColoredPly(cloud, colours, path.string());
  return {std::move(path), [bytes](const fs::path& p) { io::writeFileAtomic(p, bytes); }};
}

}  // namespace

void runMultiCamDetection(const MultiCamDetectRun& run, Context& ctx) {
  const vegetation::MultiCamClassifier model = readMultiCamModel(run.model);
  const io::FrameDataset ds = io::openFrameDataset(run.dataset);
  const std::vector<io::FrameItem> items = multiCamItems(ds);
  const vegetation::MultiCamParams& p = model.params();
  const bool reference = p.method == vegetation::MultiCamMethod::Regions &&
                         p.extraction.geometry == vegetation::MultiCamGeometry::FlatGround;
  const fs::path out(run.out);
  prepareOutputFolder(out, run.rerun, "detect vegetation");
  RunReport report("detect vegetation", out);
  report.parameters() = {{"method", "multicam"},
                         {"model", run.model},
                         {"multicam", vegetation::MultiCamParams::table().toJson(p)},
                         {"ground_reference", run.groundReference}};
  report.extra()["inputs"] = {{"dataset", ds.spec}, {"kind", ds.kind}, {"root", ds.root.string()}};
  report.setPlanned(items.size());
  Progress progress(items.size(), ctx);
  eval::VegetationReport metrics;
  for (const io::FrameItem& item : items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    try {
      const vegetation::MultiCamView view = loadMultiCamView(ds, item, run.groundReference, reference);
      const vegetation::MultiCamResult r = model.classify(view);
      std::vector<Product> products;
      std::vector<std::pair<std::string, fs::path>> outputs;
      const auto add = [&](const std::string& name, Product prod) {
        outputs.emplace_back(name, prod.path);
        products.push_back(std::move(prod));
      };
      const std::string stem = item.id;
      add("mask", imageProduct(out / (stem + "_mask.png"), r.mask));
      if (run.products.score) add("score", imageProduct(out / (stem + "_score.tiff"), r.score));
      if (run.products.overlay)
        add("overlay", imageProduct(out / (stem + "_overlay.png"), vegetationOverlay(view.colour, r.mask)));
      if (!r.points.empty()) add("points", plyProduct(out / (stem + "_points.ply"), r));
      fs::create_directories((out / stem).parent_path());
      writeAllOrNothing(products);
      json j = {{"group", item.group}, {"regions", r.regions}, {"timings", timingsJson(r.timings.totalMs(), r.timings)}};
      if (!view.vegetationTruth.empty()) {
        const eval::BinaryConfusion c = eval::comparePixels(r.mask, view.vegetationTruth);
        metrics.add({item.id, item.group, c});
        j["metrics"] = eval::toJson(c);
      }
      report.addStages(r.timings);
      report.addItem(item.id, std::move(j), outputs);
    } catch (const std::exception& e) {
      const fs::path* a1 = item.file("pmd.a1");
      report.addFailedItem(item.id, reportItemError(ctx, {a1 ? *a1 : fs::path(item.id)}, e), {{"group", item.group}});
    }
    progress.step(item.id);
  }
  if (!metrics.items().empty()) report.extra().update(metrics.toJson());
  report.write();
  if (report.interrupted()) throw Interrupted(std::to_string(report.written()) + " item(s) written before the interrupt");
  std::printf("sylva detect: multicam (%s) : %zu of %zu item(s) written to %s", vegetation::multiCamMethodName(p.method),
              report.written(), items.size(), run.out.c_str());
  if (report.failed()) std::printf(" (%zu failed)", report.failed());
  std::printf("\n");
  if (!metrics.items().empty()) std::printf("%s", metrics.formatTable(false).c_str());
  std::fflush(stdout);
  finishBatch(ctx, report);
}

EvalOutcome evaluateMultiCamPredictions(const io::FrameDataset& ds, const fs::path& predDir, Context& ctx,
                                        const fs::path& outDir) {
  const std::vector<io::FrameItem> items = multiCamItems(ds);
  EvalOutcome out;
  RunReport report("eval vegetation", outDir.empty() ? predDir : outDir);
  report.parameters() = {{"dataset", ds.spec}, {"pred", predDir.string()}, {"protocol", "pixel"},
                         {"image", "multicam colour"}};
  report.extra() = report.parameters();
  report.setPlanned(items.size());
  Progress progress(items.size(), ctx);
  std::map<int, std::pair<double, double>> perClass;  // class id -> (pixels, predicted vegetation)
  std::shared_ptr<const Ontology> ontology;
  for (const io::FrameItem& item : items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    const fs::path pred = predDir / (item.id + "_mask.png");
    try {
      const auto t0 = std::chrono::steady_clock::now();
      if (!fs::exists(pred)) throw Error(pred.string(), "prediction missing (sylva detect writes <id>_mask.png)");
      const cv::Mat mask = io::readImageFile(pred);
      if (mask.type() != CV_8UC1) throw Error(pred.string(), "expected an 8-bit single-channel mask");
      const MultiCamTruth truth = multiCamTruth(ds, item);
      if (truth.vegetation.size() != mask.size())
        throw Error(pred.string(), "mask size differs from the MultiCam colour image's");
      const eval::BinaryConfusion c = eval::comparePixels(mask, truth.vegetation);
      if (!truth.classes.empty() && truth.classes.size() == mask.size()) {
        ontology = truth.ontology;
        cv::Mat ids;
        truth.classes.convertTo(ids, CV_32S);
        for (int y = 0; y < ids.rows; ++y)
          for (int x = 0; x < ids.cols; ++x) {
            auto& [pixels, veg] = perClass[ids.at<int>(y, x)];
            pixels += 1;
            veg += mask.at<std::uint8_t>(y, x) != 0 ? 1 : 0;
          }
      }
      out.report.add({item.id, item.group, c});
      report.addStage("score", millisecondsSince(t0));
      report.addItem(item.id, {{"group", item.group}, {"prediction", pred.string()}, {"metrics", eval::toJson(c)}});
    } catch (const std::exception& e) {
      ++out.failed;
      report.addFailedItem(item.id, reportItemError(ctx, {pred}, e), {{"group", item.group}});
    }
    progress.step(item.id);
  }
  report.extra().update(out.report.toJson());
  json classes = json::object();
  for (const auto& [id, counts] : perClass) {
    const OntologyClass* c = ontology ? ontology->find(id) : nullptr;
    classes[c ? c->name : std::to_string(id)] = {{"pixels", counts.first}, {"predicted_vegetation", counts.second},
                                                 {"vegetation_fraction", counts.second / counts.first}};
  }
  report.extra()["per_class"] = classes;
  out.json = report.toJson();
  return out;
}

}  // namespace sylva::cli
