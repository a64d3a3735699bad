#include "vegetation_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <optional>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "cli_util.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/version.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<std::string> pathStrings(const std::vector<fs::path>& paths) {
  std::vector<std::string> out;
  for (const fs::path& p : paths) out.push_back(p.string());
  return out;
}

cv::Mat to8Bit(const MultispectralImage& image, Band band) {
  cv::Mat out;
  image.band(band).convertTo(out, CV_8U, 255.0 / image.sourceMax());
  return out;
}

}  // namespace

json reportHead(const std::string& command) {
  const std::time_t now = std::time(nullptr);
  char stamp[32] = {};
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return {{"sylva_version", kVersion}, {"command", command}, {"created_utc", stamp}};
}

void addSpreadingOptions(CLI::App& cmd, SpreadingOptions& o) {
  const char* group = "Spreading parameters";
  o.paramsOpt = cmd.add_option("--params", o.paramsFile,
                               "Spreading parameter file (JSON; e.g. written by sylva train spreading)")
                    ->group(group);
  o.setOpt = cmd.add_option("--set", o.sets,
                            "Override one spreading parameter, KEY=VALUE (repeatable), e.g. "
                            "spreading.spreadScale=1.8, spreading.segmentation.k=200")
                 ->group(group);
}

vegetation::SpreadingParams spreadingParams(const SpreadingOptions& o) {
  vegetation::SpreadingParams p;
  if (!o.paramsFile.empty()) p = vegetation::loadSpreadingParams(o.paramsFile);  // names the file
  for (const std::string& kv : o.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("--set", "expected KEY=VALUE, got '" + kv + "'");
    try {
      p.applyOverride(kv.substr(0, eq), kv.substr(eq + 1));
    } catch (const Error& e) {
      throw Error("--set", e.what());
    }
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

cv::Mat displayImage(const MultispectralImage& image) {
  std::vector<cv::Mat> bgr;
  if (image.has(Band::Red) && image.has(Band::Green) && image.has(Band::Blue)) {
    bgr = {to8Bit(image, Band::Blue), to8Bit(image, Band::Green), to8Bit(image, Band::Red)};
  } else if (image.has(Band::Nir) && image.has(Band::Red)) {
    // Colour-infrared convention: vegetation (high NIR) shows red.
    const cv::Mat red = to8Bit(image, Band::Red);
    bgr = {image.has(Band::Green) ? to8Bit(image, Band::Green) : red, red, to8Bit(image, Band::Nir)};
  } else {
    const std::vector<Band> bands = image.bands();
    if (bands.empty()) throw Error("image", "has no bands to display");
    const cv::Mat grey = to8Bit(image, bands.front());
    bgr = {grey, grey, grey};
  }
  cv::Mat out;
  cv::merge(bgr, out);
  return out;
}

cv::Mat vegetationOverlay(const MultispectralImage& image, const cv::Mat& mask) {
  cv::Mat out = displayImage(image);
  CV_Assert(mask.type() == CV_8UC1 && mask.size() == out.size());
  for (int y = 0; y < out.rows; ++y) {
    cv::Vec3b* px = out.ptr<cv::Vec3b>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (!m[x]) continue;
      // 40 % image, 60 % pure green: texture stays visible under the tint.
      px[x][0] = static_cast<std::uint8_t>(px[x][0] * 2 / 5);
      px[x][1] = static_cast<std::uint8_t>(px[x][1] * 2 / 5 + 153);
      px[x][2] = static_cast<std::uint8_t>(px[x][2] * 2 / 5);
    }
  }
  return out;
}

cv::Mat colourMap(const cv::Mat& score, double lo, double hi) {
  CV_Assert(score.type() == CV_32FC1);
  if (!(hi > lo)) hi = lo + 1.0;
  const double scale = 255.0 / (hi - lo);
  cv::Mat grey(score.size(), CV_8UC1), nan(score.size(), CV_8UC1);
  for (int y = 0; y < score.rows; ++y) {
    const float* s = score.ptr<float>(y);
    std::uint8_t* g = grey.ptr<std::uint8_t>(y);
    std::uint8_t* n = nan.ptr<std::uint8_t>(y);
    for (int x = 0; x < score.cols; ++x) {
      const bool finite = std::isfinite(s[x]);
      n[x] = finite ? 0 : 255;
      g[x] = finite ? cv::saturate_cast<std::uint8_t>((s[x] - lo) * scale) : 0;
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_VIRIDIS);
  colour.setTo(cv::Scalar::all(0), nan);
  return colour;
}

std::pair<double, double> displayRange(const cv::Mat& score) {
  std::vector<float> values;
  values.reserve(score.total());
  for (int y = 0; y < score.rows; ++y) {
    const float* s = score.ptr<float>(y);
    for (int x = 0; x < score.cols; ++x)
      if (std::isfinite(s[x])) values.push_back(s[x]);
  }
  if (values.empty()) return {0.0, 1.0};
  const auto at = [&](double q) {
    auto it = values.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1));
    std::nth_element(values.begin(), it, values.end());
    return static_cast<double>(*it);
  };
  return {at(0.01), at(0.99)};
}

void writeAllOrNothing(const std::vector<std::pair<fs::path, cv::Mat>>& files) {
  std::size_t done = 0;
  try {
    for (; done < files.size(); ++done) io::writeImageAtomic(files[done].first, files[done].second);
  } catch (...) {
    for (std::size_t i = 0; i < done; ++i) {
      std::error_code ec;
      fs::remove(files[i].first, ec);
    }
    throw;
  }
}

namespace {

// The files of one item: mask, score, overlay, and with debug images every intermediate product.
std::vector<std::pair<fs::path, cv::Mat>> itemFiles(const DetectRun& run, const std::string& id,
                                                   const MultispectralImage& image,
                                                   const vegetation::VegetationDetection& det, json& outputs) {
  std::vector<std::pair<fs::path, cv::Mat>> files;
  auto add = [&](const std::string& key, const std::string& suffix, cv::Mat m) {
    const fs::path p = run.outDir / (id + "_" + suffix);
    outputs[key] = p.string();
    files.emplace_back(p, std::move(m));
  };
  add("mask", "mask.png", det.mask);
  if (!det.score.empty()) add("score", "score.tiff", det.score);
  add("overlay", "overlay.png", vegetationOverlay(image, det.mask));
  if (!run.debugImages) return files;
  if (!det.score.empty()) {
    const auto [lo, hi] = displayRange(det.score);
    add("score_view", "score.png", colourMap(det.score, lo, hi));
  }
  for (const vegetation::DebugImage& d : det.debug) {
    if (d.image.type() == CV_32FC1) {
      auto [lo, hi] = std::make_pair(d.lo, d.hi);
      if (!(hi > lo)) std::tie(lo, hi) = displayRange(d.image);
      add(d.name, d.name + ".tiff", d.image);
      add(d.name + "_view", d.name + ".png", colourMap(d.image, lo, hi));
    } else {
      add(d.name, d.name + ".png", d.image);
    }
  }
  return files;
}

}  // namespace

DetectOutcome runDetection(const DetectRun& run, Context& ctx) {
  const auto start = std::chrono::steady_clock::now();
  DetectOutcome out;
  std::unique_ptr<vegetation::Detector> owned;
  const vegetation::Detector* detector = run.detector;
  if (!detector) {
    owned = vegetation::makeIndexDetector(run.params);
    detector = owned.get();
  }
  Progress progress(run.items.size(), ctx.quiet);
  json items = json::array(), errors = json::array();
  double detectMs = 0;

  for (const io::DatasetItem& item : run.items) {
    try {
      const auto itemStart = std::chrono::steady_clock::now();
      const MultispectralImage image = io::loadItemImage(item);
      // Truth is read before anything is written: a bad truth file makes the whole item fail.
      const cv::Mat truth = item.truth.empty() ? cv::Mat() : io::loadItemTruth(item, image.size());
      const vegetation::VegetationDetection det = detector->detect(image);
      json outputs = json::object();
      writeAllOrNothing(itemFiles(run, item.id, image, det, outputs));

      json j = {{"id", item.id}, {"group", item.group}, {"layout", item.layout}, {"files", pathStrings(item.files)}};
      j.update(det.info);
      j["vegetation_fraction"] =
          static_cast<double>(cv::countNonZero(det.mask)) / static_cast<double>(det.mask.total());
      j["detect_ms"] = det.milliseconds;
      j["total_ms"] = millisecondsSince(itemStart);
      j["outputs"] = std::move(outputs);
      if (!truth.empty()) {
        const eval::BinaryConfusion c = eval::comparePixels(det.mask, truth);
        out.report.add({item.id, item.group, c});
        j["truth"] = item.truth.string();
        j["metrics"] = eval::toJson(c);
        ++out.truthItems;
      }
      detectMs += det.milliseconds;
      ++out.written;
      items.push_back(std::move(j));
    } catch (const std::exception& e) {
      ++out.failed;
      errors.push_back({{"id", item.id}, {"message", reportItemError(ctx, item.files, e)}});
    }
    progress.step(item.id);
  }

  const double seconds = millisecondsSince(start) / 1000.0;
  out.json = reportHead("detect vegetation");
  out.json["inputs"] = run.inputs;
  out.json["method"] = detector->name();
  out.json["parameters"] = detector->parameters();
  out.json["items"] = std::move(items);
  out.json["errors"] = std::move(errors);
  out.json["summary"] = {{"items", run.items.size()}, {"written", out.written}, {"failed", out.failed}};
  out.json["timings"] = {{"total_seconds", seconds},
                         {"items_per_second", seconds > 0 ? static_cast<double>(run.items.size()) / seconds : 0.0},
                         {"mean_detect_ms", out.written ? detectMs / static_cast<double>(out.written) : 0.0}};
  if (out.truthItems > 0) out.json.update(out.report.toJson());
  io::writeJsonAtomic(run.outDir / "report.json", out.json);
  return out;
}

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

}  // namespace

EvalOutcome evaluatePredictions(const io::Dataset& dataset, const fs::path& predDir, Context& ctx,
                                eval::Protocol protocol, const eval::SuperpixelProtocolParams& superpixels) {
  if (protocol == eval::Protocol::Superpixel) superpixels.validate();
  EvalOutcome out;
  Progress progress(dataset.items.size(), ctx.quiet);
  json errors = json::array(), spItems = json::array();
  for (const io::DatasetItem& item : dataset.items) {
    const fs::path pred = predDir / (item.id + "_mask.png");
    try {
      if (item.truth.empty()) throw Error("item '" + item.id + "' has no ground truth");
      if (!fs::exists(pred))
        throw Error(pred.string(), "prediction missing (sylva detect writes <id>_mask.png)");
      const cv::Mat mask = io::readImageFile(pred);
      if (mask.type() != CV_8UC1)
        throw Error(pred.string(), "expected an 8-bit single-channel mask, found " +
                                       std::to_string(mask.channels()) + " channel(s) of depth " +
                                       std::to_string(mask.depth()));
      const cv::Mat truth = io::loadItemTruth(item, mask.size());
      if (protocol == eval::Protocol::Pixel) {
        out.report.add({item.id, item.group, eval::comparePixels(mask, truth)});
      } else {
        const MultispectralImage image = io::loadItemImage(item);
        if (image.size() != mask.size())
          throw Error(pred.string(), "mask size differs from the image's");
        const Segmentation seg = eval::evaluationSuperpixels(image, superpixels);
        const eval::SuperpixelTruth sp(seg.labels, seg.count, truth, image.validMask());
        int ties = 0;
        out.report.add({item.id, item.group, scoreMask(mask, truth, &sp, &ties)});
        json j = superpixelJson(sp, seg.count);
        j["id"] = item.id;
        j["prediction_ties"] = ties;
        spItems.push_back(std::move(j));
      }
    } catch (const std::exception& e) {
      ++out.failed;
      errors.push_back({{"id", item.id}, {"message", reportItemError(ctx, {pred}, e)}});
    }
    progress.step(item.id);
  }
  out.json = reportHead("eval vegetation");
  out.json["dataset"] = dataset.spec;
  out.json["pred"] = predDir.string();
  out.json["protocol"] = eval::protocolName(protocol);
  if (protocol == eval::Protocol::Superpixel) {
    out.json["superpixel_params"] = eval::toJson(superpixels);
    out.json["superpixel_items"] = std::move(spItems);
  }
  out.json["errors"] = std::move(errors);
  out.json["failed"] = out.failed;
  out.json.update(out.report.toJson());
  return out;
}

MethodsOutcome evaluateMethods(const MethodsRun& run, Context& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const bool bySuperpixel = run.protocol == eval::Protocol::Superpixel;
  if (bySuperpixel) run.superpixels.validate();
  const io::Dataset& dataset = *run.dataset;
  MethodsOutcome out;
  const std::size_t nm = run.detectors.size();
  for (const vegetation::Detector* d : run.detectors) out.methods.push_back({d->name(), {}});
  std::vector<json> methodErrors(nm, json::array()), methodItems(nm, json::array());
  std::vector<double> detectMs(nm, 0.0);
  json errors = json::array(), items = json::array();
  double superpixelMs = 0;
  std::size_t loaded = 0;

  Progress progress(dataset.items.size(), ctx.quiet);
  for (const io::DatasetItem& item : dataset.items) {
    MultispectralImage image;
    cv::Mat truth;
    std::optional<eval::SuperpixelTruth> sp;
    json itemJson = {{"id", item.id}, {"group", item.group}};
    try {
      if (item.truth.empty()) throw Error("item '" + item.id + "' has no ground truth");
      image = io::loadItemImage(item);
      truth = io::loadItemTruth(item, image.size());
      if (bySuperpixel) {
        const auto t0 = std::chrono::steady_clock::now();
        const Segmentation seg = eval::evaluationSuperpixels(image, run.superpixels);
        sp.emplace(seg.labels, seg.count, truth, image.validMask());
        superpixelMs += millisecondsSince(t0);
        itemJson.update(superpixelJson(*sp, seg.count));
      }
      ++loaded;
    } catch (const std::exception& e) {
      ++out.failed;
      errors.push_back({{"id", item.id}, {"message", reportItemError(ctx, item.files, e)}});
      progress.step(item.id);
      continue;
    }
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
      } catch (const std::exception& e) {
        ++out.failed;
        methodErrors[m].push_back(
            {{"id", item.id}, {"message", reportItemError(ctx, item.files, e)}});
      }
    }
    items.push_back(std::move(itemJson));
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
  out.json = reportHead("eval vegetation");
  out.json["dataset"] = dataset.spec;
  out.json["protocol"] = eval::protocolName(run.protocol);
  out.json["unit"] = unit;
  if (bySuperpixel) out.json["superpixel_params"] = eval::toJson(run.superpixels);
  out.json["items"] = std::move(items);
  out.json["methods"] = std::move(methods);
  out.json["table"] = eval::lightingTableJson(out.methods);
  out.json["errors"] = std::move(errors);
  out.json["failed"] = out.failed;
  out.json["summary"] = {{"items", dataset.items.size()}, {"loaded", loaded}, {"methods", nm}};
  const double seconds = millisecondsSince(start) / 1000.0;
  out.json["timings"] = {{"total_seconds", seconds},
                         {"mean_superpixel_ms", bySuperpixel && loaded ? superpixelMs / static_cast<double>(loaded) : 0.0}};
  return out;
}

}  // namespace sylva::cli
