#include "vegetation_run.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <sstream>
#include <tuple>

#include "cli_util.hpp"
#include "interrupt.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<std::string> pathStrings(const std::vector<fs::path>& paths) {
  std::vector<std::string> out;
  for (const fs::path& p : paths) out.push_back(p.string());
  return out;
}

}  // namespace

Products parseProducts(const std::string& list) {
  Products p{false, false};
  std::stringstream ss(list);
  for (std::string name; std::getline(ss, name, ',');) {
    if (name == "score") p.score = true;
    else if (name == "overlay") p.overlay = true;
    else if (name != "mask")
      throw Error("--products", "unknown product '" + name + "' (known: mask, score, overlay; the mask is always written)");
  }
  return p;
}

void addSpreadingOptions(CLI::App& cmd, SpreadingOptions& o) {
  const char* group = "Spreading parameters";
  o.paramsOpt = cmd.add_option("--params", o.paramsFile,
                               "Spreading parameter file (JSON; e.g. written by sylva train spreading) or a "
                               "built-in name: " + builtinParamsNames())
                    ->group(group);
  o.setOpt = cmd.add_option("--set", o.sets,
                            "Override one spreading parameter, KEY=VALUE (repeatable), e.g. "
                            "spreading.spreadScale=1.8, spreading.segmentation.k=200")
                 ->group(group);
}

vegetation::SpreadingParams spreadingParams(const SpreadingOptions& o) {
  vegetation::SpreadingParams p;
  if (!o.paramsFile.empty()) p = vegetation::loadSpreadingParams(resolveParamsFile(o.paramsFile));  // names the file
  try {
    applySetEntries(p, vegetation::SpreadingParams::table(), "spreading", o.sets);
  } catch (const Error& e) {
    if (e.subject() == "--set") throw;
    throw Error("--set", e.what());
  }
  try {
    p.validate();
  } catch (const Error& e) {
    throw Error(o.sets.empty() ? "--params" : "--set", e.what());
  }
  return p;
}

json paramsJson(const vegetation::IndexDetectorParams& p) { return vegetation::toJson(p); }

json indexParamsJson(const spectral::IndexParams& p) { return vegetation::toJson(p); }

namespace {

// The files of one item: mask, score, overlay, and with debug images every intermediate product.
std::vector<std::pair<std::string, fs::path>> itemFiles(const DetectRun& run, const std::string& id,
                                                       const MultispectralImage& image,
                                                       const vegetation::VegetationDetection& det,
                                                       std::vector<std::pair<fs::path, cv::Mat>>& files) {
  std::vector<std::pair<std::string, fs::path>> outputs;
  auto add = [&](const std::string& key, const std::string& suffix, cv::Mat m) {
    const fs::path p = run.outDir / (id + "_" + suffix);
    outputs.emplace_back(key, p);
    files.emplace_back(p, std::move(m));
  };
  add("mask", "mask.png", det.mask);
  if (!det.score.empty() && run.products.score) add("score", "score.tiff", det.score);
  if (run.products.overlay) add("overlay", "overlay.png", vegetationOverlay(image, det.mask));
  if (!run.debugImages) return outputs;
  if (!det.score.empty()) {
    const auto [lo, hi] = displayRange(det.score);
    add("score_view", "score.png", withColourBar(colourMap(det.score, lo, hi), lo, hi, "score"));
  }
  for (const vegetation::DebugImage& d : det.debug) {
    if (d.image.type() == CV_32FC1) {
      auto [lo, hi] = std::make_pair(d.lo, d.hi);
      if (!(hi > lo)) std::tie(lo, hi) = displayRange(d.image);
      if (run.products.score) add(d.name, d.name + ".tiff", d.image);
      add(d.name + "_view", d.name + ".png", withColourBar(colourMap(d.image, lo, hi), lo, hi, d.name));
    } else {
      add(d.name, d.name + ".png", d.image);
    }
  }
  return outputs;
}

}  // namespace

DetectOutcome runDetection(const DetectRun& run, Context& ctx) {
  DetectOutcome out;
  std::unique_ptr<vegetation::Detector> owned;
  const vegetation::Detector* detector = run.detector;
  if (!detector) {
    owned = vegetation::makeIndexDetector(run.params);
    detector = owned.get();
  }
  RunReport report("detect vegetation", run.outDir);
  // The detector's own parameters, plus how the run was given.
  report.parameters() = detector->parameters();
  report.parameters().update({{"inputs", run.inputs},
                              {"method", detector->name()},
                              {"products", {{"mask", true}, {"score", run.products.score}, {"overlay", run.products.overlay}}},
                              {"debug_images", run.debugImages}});
  report.extra()["method"] = detector->name();  // the canonical spec, as tables show it
  report.setPlanned(run.items.size());
  for (const char* stage : {"read", "detect", "write", "score"}) report.addStage(stage, std::nullopt);
  Progress progress(run.items.size(), ctx);

  for (const io::DatasetItem& item : run.items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    if (const auto done = run.finished.find(item.id); done != run.finished.end()) {
      // Finished by the earlier run (--resume): kept, and scored again from its mask.
      try {
        if (!item.truth.empty()) {
          const cv::Mat mask = io::readImageFile(run.outDir / done->second["outputs"]["mask"].get<std::string>());
          const eval::BinaryConfusion c = eval::comparePixels(mask, io::loadItemTruth(item, mask.size()));
          out.report.add({item.id, item.group, c});
          ++out.truthItems;
        }
        report.addResumedItem(done->second);
        ++out.written;
      } catch (const std::exception& e) {
        ++out.failed;
        report.addFailedItem(item.id, reportItemError(ctx, item.files, e), {{"files", pathStrings(item.files)}});
      }
      progress.step(item.id + " (kept)");
      continue;
    }
    try {
      auto t = std::chrono::steady_clock::now();
      const auto lap = [&t]() {
        const double ms = millisecondsSince(t);
        t = std::chrono::steady_clock::now();
        return ms;
      };
      const MultispectralImage image = io::loadItemImage(item);
      // Truth is read before anything is written: a bad truth file makes the whole item fail.
      const cv::Mat truth = item.truth.empty() ? cv::Mat() : io::loadItemTruth(item, image.size());
      const double readMs = lap();
      const vegetation::VegetationDetection det = detector->detect(image);
      const double detectMs = lap();
      std::vector<std::pair<fs::path, cv::Mat>> files;
      const auto outputs = itemFiles(run, item.id, image, det, files);
      writeAllOrNothing(files);
      const double writeMs = lap();

      json j = {{"group", item.group}, {"layout", item.layout}, {"files", pathStrings(item.files)}};
      j.update(det.info);
      j["vegetation_fraction"] =
          static_cast<double>(cv::countNonZero(det.mask)) / static_cast<double>(det.mask.total());
      double scoreMs = 0;
      if (!truth.empty()) {
        const eval::BinaryConfusion c = eval::comparePixels(det.mask, truth);
        scoreMs = lap();
        out.report.add({item.id, item.group, c});
        j["truth"] = item.truth.string();
        j["metrics"] = eval::toJson(c);
        ++out.truthItems;
      }
      StageTimings itemStages;
      itemStages.record("read", readMs);
      itemStages.record("detect", det.milliseconds);
      itemStages.record("write", writeMs);
      if (truth.empty())
        itemStages.declare("score");
      else
        itemStages.record("score", scoreMs);
      j["timings"] = timingsJson(readMs + detectMs + writeMs + scoreMs, itemStages);
      report.addStage("read", readMs);
      report.addStage("detect", detectMs);
      report.addStage("write", writeMs);
      if (!truth.empty()) report.addStage("score", scoreMs);
      report.addItem(item.id, std::move(j), outputs);
      ++out.written;
    } catch (const std::exception& e) {
      ++out.failed;
      report.addFailedItem(item.id, reportItemError(ctx, item.files, e), {{"files", pathStrings(item.files)}});
    }
    progress.step(item.id);
  }

  if (out.truthItems > 0) report.extra().update(out.report.toJson());
  report.write();
  out.json = report.toJson();
  finishBatch(ctx, report);
  if (report.interrupted())
    throw Interrupted(std::to_string(report.written() + report.failed()) + " of " + std::to_string(run.items.size()) +
                      " item(s) done; " + (run.outDir / "report.json").string() +
                      " lists them (rerun with --resume to finish)");
  return out;
}

}  // namespace sylva::cli
