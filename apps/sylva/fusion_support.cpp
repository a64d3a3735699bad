#include "fusion_support.hpp"

#include <chrono>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "interrupt.hpp"
#include "product_writer.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/calibration/rig.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva/io/split.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;

SensorSet fusionSensors(bool truth) {
  SensorSet s = Sensor::Camera | Sensor::Lidar;
  s |= Sensor::Calibration;
  if (truth) s |= Sensor::Truth;
  return s;
}

namespace {

// The file of a calibration problem: the item's calibration file that the error names, else the
// first calibration file the item has, else its id.
// Empty when the message already starts with one of the item's files.
std::string calibrationSubject(const io::FrameItem& item, const Error& e) {
  const std::string what = e.what();
  std::string first;
  for (const auto& [role, path] : item.files) {
    if (what.rfind(path.string() + ":", 0) == 0) return {};
    if (first.empty() && role.rfind("calib", 0) == 0) first = path.string();
  }
  return first.empty() ? item.id : first;
}

}  // namespace

VegetationTruth vegetationTruth(const io::FrameDataset& ds, const Frame& frame) {
  VegetationTruth out;
  const CameraImage* cam = frame.camera();
  if (cam == nullptr || !cam->truth) return out;
  const PixelTruth& t = *cam->truth;
  if (!t.vegetation.empty()) {
    out.vegetation = t.vegetation;
    out.valid = cv::Mat(t.vegetation.size(), CV_8UC1, cv::Scalar(255));
    return out;
  }
  if (t.classes.empty()) return out;
  const io::GroupedPixels grouped = io::groupPixels(t.classes, io::builtinGrouping(ds.kind + "-vegetation"), 0);
  out.vegetation = grouped.mask;
  out.valid = grouped.counted;
  return out;
}

Frame loadFusionFrame(const io::FrameDataset& ds, const io::FrameItem& item, bool truth) {
  Frame f = io::loadFrame(ds, item, fusionSensors(truth));
  if (f.camera() == nullptr) throw Error(item.id, "item has no camera image (fusion needs camera + lidar)");
  if (f.scan() == nullptr) throw Error(item.id, "item has no lidar scan (fusion needs camera + lidar)");
  try {
    calibration::attachRig(f);
  } catch (const Error& e) {
    // The rig's complaint (missing key, NaN, singular rotation, image size) names a table or a
    // file; the user needs the file.
    const std::string file = calibrationSubject(item, e);
    if (file.empty()) throw;
    throw Error(file, e.what());
  }
  // Training needs the vegetation plane; datasets with class images get it from their grouping.
  if (truth && f.camera()->truth && f.camera()->truth->vegetation.empty()) {
    const VegetationTruth vt = vegetationTruth(ds, f);
    if (!vt.vegetation.empty()) f.cameras.front().truth->vegetation = vt.vegetation;
  }
  return f;
}

std::vector<io::FrameItem> fusionItems(const io::FrameDataset& ds, const std::string& splitText, io::SplitSpec& spec) {
  try {
    spec = io::parseSplitSpec(splitText);
  } catch (const Error& e) {
    throw Error("--split", e.problem());
  }
  if (!spec.itemLevel()) throw Error("--split", "fusion takes whole items (all, train, test, @item, @group)");
  std::vector<io::FrameItem> items = io::splitItems(ds, spec);
  if (items.empty()) throw Error(ds.spec, "the split holds no items");
  return items;
}

const io::FrameItem& benchFrameItem(const io::FrameDataset& ds, const std::string& id) {
  if (ds.items.empty()) throw Error(ds.spec, "the dataset holds no items");
  if (id.empty()) return ds.items.front();
  for (const io::FrameItem& it : ds.items)
    if (it.id == id) return it;
  throw Error("--item", "no item '" + id + "' in " + ds.spec);
}

vegetation::FusionClassifier readFusionModel(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw Error(path.string(), "model file not found");
  return vegetation::FusionClassifier::fromDocument(io::readJsonFile(path), path.string());
}

namespace {

std::vector<std::uint32_t> pointLabelWords(const std::vector<std::uint8_t>& labels) {
  // FusionResult: 2 vegetation, 1 other, 0 unknown -> grouping indices 0 / 1, 65535 unknown.
  std::vector<std::uint32_t> out(labels.size(), 65535u);
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == 2) out[i] = 0;
    else if (labels[i] == 1) out[i] = 1;
  return out;
}

// The camera image with vegetation tinted green and the part outside the image of interest
// (unknown) darkened to a third.
cv::Mat fusionOverlay(const MultispectralImage& image, const vegetation::FusionResult& r) {
  cv::Mat out = vegetationOverlay(image, r.mask);
  cv::Mat dark;
  out.convertTo(dark, -1, 1.0 / 3.0);
  dark.copyTo(out, r.known == 0);
  return out;
}

}  // namespace

void runFusionDetection(const FusionDetectRun& run, Context& ctx) {
  const vegetation::FusionClassifier model = readFusionModel(run.model);
  const io::FrameDataset ds = io::openFrameDataset(run.dataset);
  io::SplitSpec split;
  const std::vector<io::FrameItem> items = fusionItems(ds, run.split, split);
  prepareOutputFolder(run.outDir, run.rerun, "detect vegetation");
  RunReport report("detect vegetation", run.outDir);
  report.parameters() = {{"inputs", {{"dataset", ds.spec}, {"kind", ds.kind}, {"split", io::toString(split)}}},
                         {"method", "fusion"},
                         {"model", run.model},
                         {"fusion", vegetation::FusionParams::table().toJson(model.params())}};
  report.extra()["method"] = "fusion";
  report.extra()["point_classes"] = {"vegetation", "other"};
  report.setPlanned(items.size());
  Progress progress(items.size(), ctx);
  for (const io::FrameItem& item : items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    std::vector<fs::path> files;
    for (const auto& [role, p] : item.files) files.push_back(p);
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const Frame frame = loadFusionFrame(ds, item, false);
      const double readMs = millisecondsSince(t0);
      const vegetation::FusionResult r = model.classify(frame);
      const std::size_t seen = static_cast<std::size_t>(cv::countNonZero(r.known));
      if (seen == 0) throw Error(frame.scan()->source.empty() ? item.id : frame.scan()->source, "no scan point falls in the camera image");
      const auto t1 = std::chrono::steady_clock::now();
      const fs::path base = run.outDir / item.id;
      const fs::path mask = base.string() + "_mask.png", known = base.string() + "_known.png",
                     score = base.string() + "_score.tiff", label = base.string() + ".label";
      const fs::path overlay = base.string() + "_overlay.png";
      const std::vector<std::uint32_t> words = pointLabelWords(r.pointLabels);
      writeAllOrNothing({imageProduct(mask, r.mask), imageProduct(known, r.known), imageProduct(score, r.score),
                         imageProduct(overlay, fusionOverlay(frame.camera()->image, r)),
                         Product{label, [words](const fs::path& p) { io::writeLabelFile(p, words); }}});
      const double writeMs = millisecondsSince(t1);
      std::size_t vegPoints = 0, seenPoints = 0;
      for (std::uint8_t l : r.pointLabels) {
        seenPoints += l != 0;
        vegPoints += l == 2;
      }
      report.addStages(r.timings);
      report.addStage("read", readMs);
      report.addStage("write", writeMs);
      report.addItem(item.id,
                     {{"regions", r.regions},
                      {"known_fraction", static_cast<double>(seen) / static_cast<double>(r.known.total())},
                      {"vegetation_fraction_of_known",
                       static_cast<double>(cv::countNonZero(r.mask)) / static_cast<double>(seen)},
                      {"points_in_view", seenPoints},
                      {"vegetation_points", vegPoints}},
                     {{"mask", mask}, {"known", known}, {"score", score}, {"label", label}, {"overlay", overlay}});
    } catch (const std::exception& e) {
      report.addFailedItem(item.id, reportItemError(ctx, files, e));
    }
    progress.step(item.id);
  }
  report.write();
  finishBatch(ctx, report);
  if (report.interrupted())
    throw Interrupted(std::to_string(report.written() + report.failed()) + " of " + std::to_string(items.size()) +
                      " item(s) done; " + (run.outDir / "report.json").string() + " lists them");
  std::printf("sylva detect: fusion: %zu of %zu item(s) written to %s", report.written(), items.size(),
              run.outDir.string().c_str());
  if (report.failed()) std::printf(" (%zu failed)", report.failed());
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace sylva::cli
