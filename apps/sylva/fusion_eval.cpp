// `sylva eval vegetation` on camera + lidar frame datasets (fusion_support.hpp): predicted masks
// scored inside their image of interest only.
#include <chrono>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "fusion_support.hpp"
#include "interrupt.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/eval/vegetation_report.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;

bool isCameraLidarSpec(const std::string& spec) {
  for (const char* kind : {"sim:", "rellis:", "semantickitti:", "kitti:"})
    if (spec.rfind(kind, 0) == 0) return true;
  return false;
}

namespace {

// Mean of the true positive and true negative rates; NaN when either class is absent.
double balancedAccuracyOf(const eval::BinaryConfusion& c) {
  const double pos = static_cast<double>(c.tp + c.fn), neg = static_cast<double>(c.tn + c.fp);
  if (pos == 0 || neg == 0) return std::nan("");
  return 0.5 * (static_cast<double>(c.tp) / pos + static_cast<double>(c.tn) / neg);
}

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

cv::Mat readPredictionPlane(const fs::path& path, cv::Size size) {
  if (!fs::is_regular_file(path)) throw Error(path.string(), "prediction not found");
  cv::Mat m = io::readImageFile(path);
  if (m.type() != CV_8UC1) throw Error(path.string(), "expected an 8-bit single-channel mask");
  if (m.size() != size)
    throw Error(path.string(), "mask is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + ", the image " +
                                   std::to_string(size.width) + "x" + std::to_string(size.height));
  return m;
}

}  // namespace

void evaluateFramePredictions(const std::string& datasetSpec, const fs::path& predDir, const fs::path& evalPath,
                              Context& ctx) {
  const io::FrameDataset ds = io::openFrameDataset(datasetSpec);
  RunReport report("eval vegetation", evalPath.parent_path());
  report.parameters() = {{"dataset", ds.spec}, {"pred", predDir.string()}, {"protocol", "pixel"},
                         {"scored_pixels", "inside <id>_known.png where present"}};
  report.setPlanned(ds.items.size());
  eval::VegetationReport veg;
  nlohmann::json balancedPerItem = nlohmann::json::object();
  Progress progress(ds.items.size(), ctx);
  for (const io::FrameItem& item : ds.items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    const fs::path maskPath = predDir / (item.id + "_mask.png"), knownPath = predDir / (item.id + "_known.png");
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const Frame frame = io::loadFrame(ds, item, Sensor::Camera | Sensor::Truth);
      if (frame.camera() == nullptr) throw Error(item.id, "item has no camera image");
      const VegetationTruth truth = vegetationTruth(ds, frame);
      if (truth.vegetation.empty()) throw Error(item.id, "item has no per-pixel vegetation truth");
      const cv::Size size = frame.camera()->image.size();
      const cv::Mat mask = readPredictionPlane(maskPath, size);
      cv::Mat counted = truth.valid.clone();
      const bool hasKnown = fs::exists(knownPath);
      if (hasKnown) counted &= readPredictionPlane(knownPath, size);
      const eval::BinaryConfusion c = eval::comparePixels(mask, truth.vegetation, counted);
      const double balanced = balancedAccuracyOf(c);
      veg.add({item.id, item.group, c});
      balancedPerItem[item.id] = finiteOrNull(balanced);
      nlohmann::json fields = {{"metrics", eval::toJson(c)},
                               {"balanced_accuracy", finiteOrNull(balanced)},
                               {"known_fraction", static_cast<double>(cv::countNonZero(counted)) /
                                                      static_cast<double>(counted.total())},
                               {"known_mask", hasKnown}};
      report.addStage("score", millisecondsSince(t0));
      report.addItem(item.id, std::move(fields));
    } catch (const std::exception& e) {
      report.addFailedItem(item.id, reportItemError(ctx, {maskPath}, e));
    }
    progress.step(item.id);
  }
  finishBatch(ctx, report);
  if (veg.items().empty() && !report.interrupted()) {
    std::printf("sylva eval: none of %zu item(s) evaluated, nothing written\n", ds.items.size());
    std::fflush(stdout);
    return;
  }
  report.extra().update(veg.toJson());
  const double pooledBalanced = balancedAccuracyOf(veg.pooled());
  report.extra()["metrics"]["pooled"]["balanced_accuracy"] = finiteOrNull(pooledBalanced);
  report.extra()["balanced_accuracy"] = finiteOrNull(pooledBalanced);
  report.write(evalPath.filename().string());
  if (report.interrupted())
    throw Interrupted(std::to_string(veg.items().size()) + " item(s) evaluated before the interrupt; " +
                      evalPath.string() + " is marked interrupted");
  std::printf("%s", veg.formatTable(true).c_str());
  std::printf("balanced accuracy (pooled, inside the image of interest) %.4f\n", pooledBalanced);
  std::printf("sylva eval: %zu of %zu item(s) evaluated, written to %s\n", veg.items().size(), ds.items.size(),
              evalPath.string().c_str());
  std::fflush(stdout);
}

}  // namespace sylva::cli
