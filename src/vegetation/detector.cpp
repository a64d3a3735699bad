// Method specs -> Detector objects (vegetation/detector.hpp).
#include "sylva/vegetation/detector.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "sylva/core/error.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/core/text.hpp"
#include "sylva/spectral/threshold.hpp"

namespace sylva::vegetation {
namespace {

using nlohmann::json;

const char* modeName(ThresholdMode m) {
  switch (m) {
    case ThresholdMode::Fixed: return "fixed";
    case ThresholdMode::Otsu: return "otsu";
    case ThresholdMode::Seed: return "seed";
  }
  return "fixed";
}

// Shortest decimal text that reads back to the same double ("0.3", not "0.299999...").
std::string numberText(double v) {
  for (int precision = 1; precision <= 17; ++precision) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) return buf;
  }
  return std::to_string(v);
}

[[noreturn]] void badSpec(std::string_view spec, const std::string& problem) {
  throw Error(std::string(spec), problem + " (valid: " + detectorSpecSummary() + ")");
}

// A finite number, the whole of `text`.
std::optional<double> parseNumberText(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// "A/B" -> two numbers.
std::optional<std::pair<double, double>> parsePair(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return std::nullopt;
  const auto a = parseNumberText(text.substr(0, slash)), b = parseNumberText(text.substr(slash + 1));
  if (!a || !b) return std::nullopt;
  return std::make_pair(*a, *b);
}

// The IndexDetector (fixed / Otsu / seed) behind a Detector.
class IndexMethod final : public Detector {
 public:
  IndexMethod(IndexDetectorParams p, std::string name) : detector_(std::move(p)), name_(std::move(name)) {}
  const std::string& name() const noexcept override { return name_; }
  json parameters() const override { return toJson(detector_.params()); }
  VegetationDetection detect(const MultispectralImage& image) const override {
    IndexDetection d = detector_.detect(image);
    VegetationDetection out;
    out.mask = std::move(d.mask);
    out.score = std::move(d.score);
    out.info["threshold"] = d.thresholdUsed;
    out.milliseconds = d.milliseconds;
    return out;
  }

 private:
  IndexDetector detector_;
  std::string name_;
};

// VI_norm with a threshold per branch (§7.2.3): where normalised red > T_expo the map holds MNDVI
// and is compared with `mndviThreshold`, elsewhere NDVI and `ndviThreshold`. One threshold cannot
// serve both: vegetation has MNDVI ~0.96..0.99 but NDVI ~0.3..0.8.
class ViNormMethod final : public Detector {
 public:
  ViNormMethod(spectral::IndexParams ip, double mndviThreshold, double ndviThreshold, std::string name)
      : ip_(ip), mndviT_(mndviThreshold), ndviT_(ndviThreshold), name_(std::move(name)) {
    ip_.validate();
  }
  const std::string& name() const noexcept override { return name_; }
  json parameters() const override {
    return {{"method", "index"},          {"mode", "fixed-per-branch"},
            {"index", "vinorm"},          {"threshold_mndvi_branch", mndviT_},
            {"threshold_ndvi_branch", ndviT_}, {"index_params", toJson(ip_)}};
  }
  VegetationDetection detect(const MultispectralImage& image) const override {
    const auto start = std::chrono::steady_clock::now();
    VegetationDetection out;
    out.score = spectral::computeIndex(spectral::IndexKind::ViNorm, image, ip_);
    // The branch test of spectral::computeIndex, on the same normalised red.
    const float texpo = static_cast<float>(ip_.viNormTexpo);
    const float maxV = static_cast<float>(image.sourceMax());
    const cv::Mat& red = image.band(Band::Red);
    out.mask.create(image.size(), CV_8UC1);
    const float tm = static_cast<float>(mndviT_), tn = static_cast<float>(ndviT_);
    for (int y = 0; y < image.rows(); ++y) {
      const float* s = out.score.ptr<float>(y);
      const float* r = red.ptr<float>(y);
      std::uint8_t* m = out.mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < image.cols(); ++x) {
        const float t = r[x] / maxV > texpo ? tm : tn;
        m[x] = s[x] >= t ? 255 : 0;  // NaN fails the comparison
      }
    }
    out.info["threshold_mndvi_branch"] = mndviT_;
    out.info["threshold_ndvi_branch"] = ndviT_;
    out.milliseconds = millisecondsSince(start);
    return out;
  }

 private:
  spectral::IndexParams ip_;
  double mndviT_, ndviT_;
  std::string name_;
};

// The spreading detector of §6.4; its intermediate masks and texture map become debug images.
class SpreadingMethod final : public Detector {
 public:
  SpreadingMethod(SpreadingParams p, std::string name) : detector_(std::move(p)), name_(std::move(name)) {}
  const std::string& name() const noexcept override { return name_; }
  json parameters() const override { return {{"method", "spreading"}, {"spreading", toJson(detector_.params())}}; }
  VegetationDetection detect(const MultispectralImage& image) const override {
    const auto start = std::chrono::steady_clock::now();
    VegetationDetection out;
    {
      // The result's intermediate products (superpixels, graph) are freed inside the timed span:
      // their release is part of what a detect() call costs its caller.
      SpreadingResult r = detector_.detect(image);
      out.mask = std::move(r.mask);
      out.score = std::move(r.score);
      out.debug = {{"seed", std::move(r.seedMask), 0.0, 0.0},
                   {"vision", std::move(r.visionMask), 0.0, 0.0},
                   {"spectral", std::move(r.spectralMask), 0.0, 0.0},
                   {"texture", std::move(r.textureConfidence), 0.0, 1.0}};
      auto finiteOrNull = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
      out.info = {{"iterations", r.iterations},
                  {"spreading_superpixels", r.superpixels.count},
                  {"spread_scale", r.spreadScaleUsed},
                  {"lighting", r.lighting == Lighting::Good ? "good" : "harsh"},
                  {"rgb_only", r.rgbOnly},
                  {"tau_final", finiteOrNull(r.tauFinal)},
                  {"eta_final", finiteOrNull(r.etaFinal)},
                  {"added_ratio", r.addedRatio},
                  {"stage_ms", r.ms.toMsObject()}};
    }
    out.milliseconds = millisecondsSince(start);
    return out;
  }

 private:
  SpreadingDetector detector_;
  std::string name_;
};

// "spreading", "spreading@KEY=VALUE/KEY=VALUE..." (keys as SpreadingParams::applyOverride takes
// them, case-sensitive, applied over config.spreading) and "spreading@[KEY=VALUE/...]params=FILE":
// FILE is the rest of the spec (it may hold '/'), loaded over config.spreading first; the keys
// before it are applied on top of the file.
std::unique_ptr<Detector> makeSpreadingSpec(std::string_view spec, const DetectorConfig& config) {
  SpreadingParams p = config.spreading;
  std::string name = "spreading";
  if (spec.size() > 9) {
    std::string rest(spec.substr(10));  // after "spreading@"
    if (rest.empty()) badSpec(spec, "expected spreading@KEY=VALUE[/KEY=VALUE...] or spreading@params=FILE");
    std::string file;
    const std::size_t fileKey = rest.rfind("params=", 0) == 0 ? 0 : rest.find("/params=");
    if (fileKey != std::string::npos) {
      file = rest.substr(fileKey == 0 ? 7 : fileKey + 8);
      rest.resize(fileKey);
      if (file.empty()) badSpec(spec, "expected a parameter file after 'params='");
      try {
        p = loadSpreadingParams(file, p);
      } catch (const Error& e) {
        throw Error(std::string(spec), e.what());
      }
    }
    std::string joined;
    for (std::size_t pos = 0; !rest.empty() && pos <= rest.size();) {
      const std::size_t slash = std::min(rest.find('/', pos), rest.size());
      const std::string kv = rest.substr(pos, slash - pos);
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == kv.size())
        badSpec(spec, "expected KEY=VALUE after 'spreading@', got '" + kv + "'");
      try {
        p.applyOverride(kv.substr(0, eq), kv.substr(eq + 1));
      } catch (const Error& e) {
        throw Error(std::string(spec), e.what());
      }
      const std::string key = kv.substr(0, eq).rfind("spreading.", 0) == 0 ? kv.substr(10, eq - 10) : kv.substr(0, eq);
      joined += (joined.empty() ? "" : "/") + key + "=" + kv.substr(eq + 1);
      pos = slash + 1;
    }
    if (!file.empty()) joined += (joined.empty() ? "" : "/") + std::string("params=") + file;
    name += "@" + joined;
  }
  try {
    p.validate();
  } catch (const Error& e) {
    if (name == "spreading") throw;  // a bad base configuration: its field is the subject
    throw Error(std::string(spec), e.what());
  }
  return std::make_unique<SpreadingMethod>(std::move(p), std::move(name));
}

std::string indexList() {
  std::string names;
  for (spectral::IndexKind k : spectral::allIndices())
    names += (names.empty() ? "" : ", ") + std::string(spectral::indexName(k));
  return names;
}

std::unique_ptr<Detector> makeIndexSpec(std::string_view spec, const std::string& body,
                                        const DetectorConfig& config) {
  const auto at = body.find('@');
  const std::string indexText = body.substr(0, at);
  const auto kind = spectral::parseIndex(indexText);
  if (!kind) badSpec(spec, "unknown index '" + indexText + "'");
  const std::string name = "index:" + std::string(spectral::indexName(*kind));

  IndexThreshold t = defaultIndexThreshold(*kind);
  if (at != std::string::npos) {
    const std::string thr = body.substr(at + 1);
    if (thr == "otsu") {
      t = {ThresholdMode::Otsu, 0.0, std::nullopt};
    } else if (const auto v = parseNumberText(thr)) {
      t = {ThresholdMode::Fixed, *v, std::nullopt};
    } else if (const auto pair = parsePair(thr); pair && *kind == spectral::IndexKind::ViNorm) {
      t = {ThresholdMode::Fixed, pair->first, pair->second};
    } else {
      badSpec(spec, "bad threshold '" + thr + "': expected a number or 'otsu'" +
                        (*kind == spectral::IndexKind::ViNorm ? " or M/N" : ""));
    }
  }
  if (t.ndviBranch)
    return std::make_unique<ViNormMethod>(config.indexParams, t.value, *t.ndviBranch,
                                          name + "@" + numberText(t.value) + "/" + numberText(*t.ndviBranch));
  IndexDetectorParams p;
  p.index = *kind;
  p.mode = t.mode;
  p.threshold = t.value;
  p.indexParams = config.indexParams;
  return std::make_unique<IndexMethod>(p, name + "@" + (t.mode == ThresholdMode::Otsu ? "otsu" : numberText(t.value)));
}

std::unique_ptr<Detector> makeSeedSpec(std::string_view spec, const std::string& rest,
                                       const DetectorConfig& config) {
  IndexDetectorParams p;
  p.mode = ThresholdMode::Seed;
  p.indexParams = config.indexParams;
  if (!rest.empty()) {
    const auto pair = rest[0] == '@' ? parsePair(rest.substr(1)) : std::nullopt;
    if (!pair) badSpec(spec, "expected seed or seed@TAU/ETA");
    p.tau = pair->first;
    p.eta = pair->second;
  }
  return makeIndexDetector(p);
}

}  // namespace

IndexThreshold defaultIndexThreshold(spectral::IndexKind kind) {
  using K = spectral::IndexKind;
  switch (kind) {
    // NDVI >= 0.3: the CWFID baseline (mean IoU 0.83); IPVI and RVI at the same decision
    // boundary (IPVI = (NDVI + 1) / 2, RVI = (1 + NDVI) / (1 - NDVI)).
    case K::Ndvi: return {ThresholdMode::Fixed, 0.3, std::nullopt};
    case K::Ipvi: return {ThresholdMode::Fixed, 0.65, std::nullopt};
    case K::Rvi: return {ThresholdMode::Fixed, 13.0 / 7.0, std::nullopt};
    // eta_low of §6.4, the dissertation's MNDVI bound on 8-bit digital numbers.
    case K::Mndvi: return {ThresholdMode::Fixed, 0.956, std::nullopt};
    case K::ViNorm: return {ThresholdMode::Fixed, 0.956, 0.3};
    // Meyer & Neto 2008 use ExGR > 0 without a learned threshold.
    case K::ExGR: return {ThresholdMode::Fixed, 0.0, std::nullopt};
    // No published threshold that transfers between cameras: Otsu per image.
    default: return {ThresholdMode::Otsu, 0.0, std::nullopt};
  }
}

std::string detectorSpecSummary() {
  return "index:NAME, index:NAME@T, index:NAME@otsu (NAME: " + indexList() +
         "), index:vinorm@M/N, seed, seed@TAU/ETA, spreading, spreading@KEY=VALUE[/KEY=VALUE...], spreading@params=FILE";
}

std::unique_ptr<Detector> makeDetector(std::string_view spec, const DetectorConfig& config) {
  const std::string s = toLowerAscii(spec);
  if (s.empty()) badSpec(spec, "empty method spec");
  if (s.rfind("index:", 0) == 0) return makeIndexSpec(spec, s.substr(6), config);
  if (s == "seed" || s.rfind("seed@", 0) == 0) return makeSeedSpec(spec, s.substr(4), config);
  if (s == "spreading" || s.rfind("spreading@", 0) == 0) return makeSpreadingSpec(spec, config);
  if (s == "index") badSpec(spec, "give the index, e.g. index:ndvi");
  badSpec(spec, "unknown method");
}

std::vector<std::unique_ptr<Detector>> makeDetectors(std::string_view specList, const DetectorConfig& config) {
  std::vector<std::unique_ptr<Detector>> out;
  std::size_t pos = 0;
  const std::string list(specList);
  if (list.empty()) throw Error("methods", "no method given (valid: " + detectorSpecSummary() + ")");
  while (pos <= list.size()) {
    const std::size_t comma = std::min(list.find(',', pos), list.size());
    const std::string spec = list.substr(pos, comma - pos);
    if (spec.empty()) throw Error("methods", "empty entry in '" + list + "'");
    auto d = makeDetector(spec, config);
    for (const auto& other : out)
      if (other->name() == d->name())
        throw Error(spec, "given twice (both are " + d->name() + ")");
    out.push_back(std::move(d));
    pos = comma + 1;
  }
  return out;
}

std::unique_ptr<Detector> makeIndexDetector(const IndexDetectorParams& p) {
  p.validate();
  std::string name;
  switch (p.mode) {
    case ThresholdMode::Seed: name = "seed@" + numberText(p.tau) + "/" + numberText(p.eta); break;
    case ThresholdMode::Otsu: name = "index:" + std::string(spectral::indexName(p.index)) + "@otsu"; break;
    case ThresholdMode::Fixed:
      name = "index:" + std::string(spectral::indexName(p.index)) + "@" + numberText(p.threshold);
      break;
  }
  return std::make_unique<IndexMethod>(p, std::move(name));
}

json toJson(const IndexDetectorParams& p) {
  json j = {{"method", "index"}, {"mode", modeName(p.mode)}};
  if (p.mode == ThresholdMode::Seed) {
    j["index"] = "ndvi+mndvi";
    j["tau"] = p.tau;
    j["eta"] = p.eta;
  } else {
    j["index"] = spectral::indexName(p.index);
    if (p.mode == ThresholdMode::Fixed) j["threshold"] = p.threshold;
  }
  j["index_params"] = toJson(p.indexParams);
  return j;
}

json toJson(const spectral::IndexParams& p) {
  return {{"pvi_soil_angle_deg", p.pviSoilAngleDeg},
          {"savi_l", p.saviL},
          {"mndvi_epsilon", p.mndviEpsilon},
          {"mndvi_full_scale", p.mndviFullScale},
          {"vinorm_texpo", p.viNormTexpo}};
}

void requireSensors(const Frame& frame, SensorSet needed) {
  const SensorSet has = frame.sensors();
  if ((has & needed) == needed) return;
  throw Error(frame.id.empty() ? "frame" : frame.id,
              "needs " + toString(needed) + " (frame has " + (has.empty() ? "nothing" : toString(has)) + ")");
}

VegetationDetection Detector::detectFrame(const Frame& frame) const {
  requireSensors(frame, sensors());
  const CameraImage* camera = frame.camera();
  if (camera == nullptr) throw Error(frame.id.empty() ? "frame" : frame.id, "needs camera (frame has none)");
  return detect(camera->image);
}

}  // namespace sylva::vegetation
