// Evaluation half of the vegetation pipeline (vegetation_run.hpp): saved masks against truth, and
// several methods side by side.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "cli_util.hpp"
#include "interrupt.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/band_layout.hpp"
#include "vegetation_run.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Scores a predicted mask against an item's truth under the protocol; `sp` is the item's
// superpixel truth (Superpixel protocol) or null (Pixel).
eval::BinaryConfusion scoreMask(const cv::Mat& mask, const cv::Mat& truth, const eval::SuperpixelTruth* sp,
                                int* predictionTies) {
  if (!sp) return eval::comparePixels(mask, truth);
  const eval::SuperpixelTruth::Score s = sp->score(mask);
  if (predictionTies) *predictionTies = s.predictionTies;
  return s.confusion;
}

json superpixelJson(const eval::SuperpixelTruth& sp, int segments) {
  return {{"superpixels", segments},
          {"positives", sp.positives()},
          {"negatives", sp.negatives()},
          {"truth_ties", sp.truthTies()}};
}

// Mask files in the folder (for the hint when no item found its prediction).
std::vector<std::string> maskFilesIn(const fs::path& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.size() > 9 && n.compare(n.size() - 9, 9, "_mask.png") == 0) names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

EvalOutcome evaluatePredictions(const io::Dataset& dataset, const fs::path& predDir, Context& ctx,
                                eval::Protocol protocol, const eval::SuperpixelProtocolParams& superpixels,
                                const fs::path& outDir) {
  if (protocol == eval::Protocol::Superpixel) superpixels.validate();
  EvalOutcome out;
  RunReport report("eval vegetation", outDir.empty() ? predDir : outDir);
  report.parameters() = {{"dataset", dataset.spec}, {"pred", predDir.string()},
                         {"protocol", eval::protocolName(protocol)}};
  if (protocol == eval::Protocol::Superpixel) report.parameters()["superpixel_params"] = eval::toJson(superpixels);
  report.extra() = report.parameters();  // dataset, pred, protocol at the top as well (eval.json readers)
  report.setPlanned(dataset.items.size());
  Progress progress(dataset.items.size(), ctx);
  std::size_t missing = 0;
  for (const io::DatasetItem& item : dataset.items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    const fs::path pred = predDir / (item.id + "_mask.png");
    try {
      const auto t0 = std::chrono::steady_clock::now();
      if (item.truth.empty()) throw Error("item '" + item.id + "' has no ground truth");
      if (!fs::exists(pred)) {
        ++missing;
        throw Error(pred.string(), "prediction missing (sylva detect writes <id>_mask.png)");
      }
      const cv::Mat mask = io::readImageFile(pred);
      if (mask.type() != CV_8UC1)
        throw Error(pred.string(), "expected an 8-bit single-channel mask, found " +
                                       std::to_string(mask.channels()) + " channel(s) of depth " +
                                       std::to_string(mask.depth()));
      const cv::Mat truth = io::loadItemTruth(item, mask.size());
      json j = {{"group", item.group}, {"prediction", pred.string()}};
      eval::BinaryConfusion c;
      if (protocol == eval::Protocol::Pixel) {
        c = eval::comparePixels(mask, truth);
      } else {
        const MultispectralImage image = io::loadItemImage(item);
        if (image.size() != mask.size())
          throw Error(pred.string(), "mask size differs from the image's");
        const Segmentation seg = eval::evaluationSuperpixels(image, superpixels);
        const eval::SuperpixelTruth sp(seg.labels, seg.count, truth, image.validMask());
        int ties = 0;
        c = scoreMask(mask, truth, &sp, &ties);
        j.update(superpixelJson(sp, seg.count));
        j["prediction_ties"] = ties;
      }
      out.report.add({item.id, item.group, c});
      j["metrics"] = eval::toJson(c);
      report.addStage("score", millisecondsSince(t0));
      report.addItem(item.id, std::move(j));
    } catch (const std::exception& e) {
      ++out.failed;
      report.addFailedItem(item.id, reportItemError(ctx, {pred}, e), {{"group", item.group}});
    }
    progress.step(item.id);
  }
  if (missing > 0 && missing == dataset.items.size()) {
    const std::vector<std::string> masks = maskFilesIn(predDir);
    if (!masks.empty())
      std::fprintf(stderr,
                   "sylva: error: %s: no prediction for any of the %zu item(s), but the folder holds %zu mask(s) "
                   "such as %s: they were written under other ids (detect names an --input image by its file "
                   "name without the _image/_rgb/... suffix, as datasets do)\n",
                   predDir.string().c_str(), dataset.items.size(), masks.size(), masks.front().c_str());
  }
  report.extra().update(out.report.toJson());
  out.json = report.toJson();
  finishBatch(ctx, report);
  return out;
}

MethodsOutcome evaluateMethods(const MethodsRun& run, Context& ctx) {
  const bool bySuperpixel = run.protocol == eval::Protocol::Superpixel;
  if (bySuperpixel) run.superpixels.validate();
  const io::Dataset& dataset = *run.dataset;
  MethodsOutcome out;
  const std::size_t nm = run.detectors.size();
  for (const vegetation::Detector* d : run.detectors) out.methods.push_back({d->name(), {}});
  std::vector<json> methodErrors(nm, json::array()), methodItems(nm, json::array());
  std::vector<double> detectMs(nm, 0.0);
  RunReport report("eval vegetation", run.outDir);
  report.parameters() = {{"dataset", dataset.spec}, {"methods", run.specs},
                         {"protocol", eval::protocolName(run.protocol)}};
  if (bySuperpixel) report.parameters()["superpixel_params"] = eval::toJson(run.superpixels);
  report.extra() = report.parameters();  // dataset, protocol at the top as well (eval.json readers)
  report.extra().erase("methods");       // "methods" is the per-method results below
  report.setPlanned(dataset.items.size());
  report.addStage("superpixels", std::nullopt);
  report.addStage("detect", std::nullopt);

  Progress progress(dataset.items.size(), ctx);
  for (const io::DatasetItem& item : dataset.items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    MultispectralImage image;
    cv::Mat truth;
    std::optional<eval::SuperpixelTruth> sp;
    json itemJson = {{"group", item.group}};
    try {
      if (item.truth.empty()) throw Error("item '" + item.id + "' has no ground truth");
      image = io::loadItemImage(item);
      truth = io::loadItemTruth(item, image.size());
      if (bySuperpixel) {
        const auto t0 = std::chrono::steady_clock::now();
        const Segmentation seg = eval::evaluationSuperpixels(image, run.superpixels);
        sp.emplace(seg.labels, seg.count, truth, image.validMask());
        report.addStage("superpixels", millisecondsSince(t0));
        itemJson.update(superpixelJson(*sp, seg.count));
      }
    } catch (const std::exception& e) {
      ++out.failed;
      report.addFailedItem(item.id, reportItemError(ctx, item.files, e), itemJson);
      progress.step(item.id);
      continue;
    }
    json methodErrorsOfItem = json::array();
    for (std::size_t m = 0; m < nm; ++m) {
      try {
        const vegetation::VegetationDetection det = run.detectors[m]->detect(image);
        int ties = 0;
        const eval::BinaryConfusion c = scoreMask(det.mask, truth, sp ? &*sp : nullptr, &ties);
        out.methods[m].report.add({item.id, item.group, c});
        json j = {{"id", item.id}, {"group", item.group}, {"detect_ms", det.milliseconds}};
        if (sp) j["prediction_ties"] = ties;
        j.update(det.info);
        methodItems[m].push_back(std::move(j));
        detectMs[m] += det.milliseconds;
        report.addStage("detect", det.milliseconds);
      } catch (const std::exception& e) {
        ++out.failed;
        const std::string message = reportItemError(ctx, item.files, e);
        methodErrors[m].push_back({{"id", item.id}, {"message", message}});
        methodErrorsOfItem.push_back({{"method", run.detectors[m]->name()}, {"error", message}});
      }
    }
    itemJson["method_errors"] = std::move(methodErrorsOfItem);
    report.addItem(item.id, std::move(itemJson));
    progress.step(item.id);
  }

  const std::string unit = bySuperpixel ? "superpixels" : "pixels";
  out.table = eval::formatLightingTable(out.methods, unit);
  json methods = json::array();
  for (std::size_t m = 0; m < nm; ++m) {
    const eval::VegetationReport& r = out.methods[m].report;
    json j = {{"spec", run.specs.size() == nm ? run.specs[m] : run.detectors[m]->name()},
              {"name", run.detectors[m]->name()},
              {"parameters", run.detectors[m]->parameters()},
              {"errors", std::move(methodErrors[m])},
              {"items", std::move(methodItems[m])},
              {"mean_detect_ms", r.items().empty() ? 0.0 : detectMs[m] / static_cast<double>(r.items().size())}};
    j.update(r.toJson());  // "metrics" (pooled, mean, per_item, per_group), "count"
    methods.push_back(std::move(j));
  }
  report.extra()["unit"] = unit;
  report.extra()["methods"] = std::move(methods);
  report.extra()["table"] = eval::lightingTableJson(out.methods);
  out.json = report.toJson();
  // Every item failing, or every (item, method) pair, is a failed run.
  std::size_t scored = 0;
  for (const eval::MethodReport& m : out.methods) scored += m.report.items().size();
  if (scored == 0 && !dataset.items.empty()) ctx.exitCode = kExitFailure;
  else finishBatch(ctx, report);
  return out;
}

}  // namespace sylva::cli
