#include "sylva/ml/classifier.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/ml/forest.hpp"
#include "sylva/ml/svm.hpp"

namespace sylva::ml {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "sylva-ml-1";

std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::vector<double> numberArray(const json& j, const char* key, const std::string& subject,
                                bool allowInf = false) {
  std::vector<double> v;
  if (!j.contains(key)) return v;
  if (!j[key].is_array()) throw Error(subject, std::string(key) + " must be an array");
  for (const auto& e : j[key]) {
    if (allowInf && e.is_null()) {  // -inf thresholds are stored as null
      v.push_back(-std::numeric_limits<double>::infinity());
      continue;
    }
    if (!e.is_number()) throw Error(subject, std::string(key) + " holds a non-number");
    v.push_back(e.get<double>());
  }
  return v;
}

std::string readAll(const fs::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), "cannot open " + what);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path.string(), "cannot read " + what);
  return bytes;
}

}  // namespace

const char* toString(ScoreKind kind) noexcept {
  switch (kind) {
    case ScoreKind::Probability: return "probability";
    case ScoreKind::DecisionValue: return "decision_value";
    case ScoreKind::VoteFraction: return "vote_fraction";
  }
  return "?";
}

// ---- DecisionRule --------------------------------------------------------------------------

void DecisionRule::validate(int classCount) const {
  const auto k = static_cast<std::size_t>(classCount);
  if (!scale.empty() && scale.size() != k)
    throw Error("decisionRule.scale", "expected " + std::to_string(k) + " entries");
  if (!bias.empty() && bias.size() != k)
    throw Error("decisionRule.bias", "expected " + std::to_string(k) + " entries");
  if (!minScore.empty() && minScore.size() != k)
    throw Error("decisionRule.minScore", "expected " + std::to_string(k) + " entries");
  for (double s : scale)
    if (!std::isfinite(s) || s <= 0) throw Error("decisionRule.scale", "entries must be finite and > 0");
  for (double b : bias)
    if (!std::isfinite(b)) throw Error("decisionRule.bias", "entries must be finite");
  for (double m : minScore)
    if (std::isnan(m) || m == std::numeric_limits<double>::infinity())
      throw Error("decisionRule.minScore", "entries must be finite or -inf");
  if (fallback < -1 || fallback >= classCount)
    throw Error("decisionRule.fallback", "must be -1 or a class index below " + std::to_string(k));
}

bool DecisionRule::isIdentity() const noexcept {
  return scale.empty() && bias.empty() && minScore.empty();
}

int DecisionRule::decide(const float* scores, int classCount) const noexcept {
  int best = -1, bestAny = 0;
  double bestValue = 0, bestAnyValue = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < classCount; ++k) {
    const auto j = static_cast<std::size_t>(k);
    double v = scores[k];
    if (!scale.empty()) v *= scale[j];
    if (!bias.empty()) v += bias[j];
    if (v > bestAnyValue) {
      bestAnyValue = v;
      bestAny = k;
    }
    if (!minScore.empty() && v < minScore[j]) continue;
    if (best < 0 || v > bestValue) {
      best = k;
      bestValue = v;
    }
  }
  if (best >= 0) return best;
  return fallback >= 0 ? fallback : bestAny;
}

DecisionRule DecisionRule::withPriorShift(const std::vector<double>& trainFrequency,
                                          const std::vector<double>& targetPrior) {
  if (trainFrequency.size() != targetPrior.size())
    throw Error("decisionRule.priors", "training frequencies and target priors differ in length");
  DecisionRule r;
  for (std::size_t k = 0; k < targetPrior.size(); ++k) {
    if (!(trainFrequency[k] > 0) || !(targetPrior[k] > 0) || !std::isfinite(targetPrior[k]))
      throw Error("decisionRule.priors", "frequencies and priors must be > 0");
    r.scale.push_back(targetPrior[k] / trainFrequency[k]);
  }
  return r;
}

json DecisionRule::toJson() const {
  json thresholds = json::array();
  for (double m : minScore) thresholds.push_back(std::isfinite(m) ? json(m) : json(nullptr));
  return {{"scale", scale}, {"bias", bias}, {"min_score", thresholds}, {"fallback", fallback}};
}

DecisionRule DecisionRule::fromJson(const json& j, const std::string& subject) {
  if (!j.is_object()) throw Error(subject, "decision_rule must be an object");
  DecisionRule r;
  r.scale = numberArray(j, "scale", subject);
  r.bias = numberArray(j, "bias", subject);
  r.minScore = numberArray(j, "min_score", subject, true);
  if (j.contains("fallback")) {
    if (!j["fallback"].is_number_integer()) throw Error(subject, "decision_rule.fallback must be an integer");
    const auto f = j["fallback"].get<std::int64_t>();
    if (f < -1 || f > 1'000'000) throw Error(subject, "decision_rule.fallback is out of range");
    r.fallback = static_cast<int>(f);
  }
  return r;
}

// ---- Classifier ----------------------------------------------------------------------------

Classifier::~Classifier() = default;

void Classifier::train(const TrainingSet& data) {
  data.validate("dataset", !acceptsEmptyClasses());
  if (acceptsEmptyClasses()) {
    const auto present = data.classCounts();
    if (std::count_if(present.begin(), present.end(), [](std::size_t c) { return c > 0; }) < 2)
      throw Error("dataset", "need samples of at least 2 classes");
  }
  FeatureScaler scaler;
  scaler.fit(data.features, data.featureNames, nanPolicy_);
  const cv::Mat scaled = scaler.transform(data.features);
  fit(scaled, data.labels, data.classCount());
  scaler_ = std::move(scaler);
  classNames_ = data.classNames;
  const auto counts = data.classCounts();
  trainFrequency_.assign(counts.size(), 0.0);
  for (std::size_t k = 0; k < counts.size(); ++k)
    trainFrequency_[k] = static_cast<double>(counts[k]) / static_cast<double>(data.size());
  rule_ = DecisionRule{};
}

cv::Mat Classifier::predictScores(const cv::Mat& features, std::size_t* imputed) const {
  if (!trained()) throw Error("classifier", "not trained");
  if (features.rows == 0) return cv::Mat(0, classCount(), CV_32F);
  return scores(scaler_.transform(features, imputed));
}

std::vector<int> Classifier::decide(const cv::Mat& scores) const {
  if (scores.type() != CV_32F || scores.cols != classCount())
    throw Error("scores", "expected a CV_32F matrix with " + std::to_string(classCount()) + " columns");
  std::vector<int> out(static_cast<std::size_t>(scores.rows));
  for (int r = 0; r < scores.rows; ++r)
    out[static_cast<std::size_t>(r)] = rule_.decide(scores.ptr<float>(r), scores.cols);
  return out;
}

std::vector<int> Classifier::predict(const cv::Mat& features, std::size_t* imputed) const {
  return decide(predictScores(features, imputed));
}

void Classifier::setDecisionRule(DecisionRule rule) {
  rule.validate(classCount());
  rule_ = std::move(rule);
}

void Classifier::restoreCommon(std::vector<std::string> classNames, FeatureScaler scaler,
                               std::vector<double> trainFrequency, DecisionRule rule) {
  classNames_ = std::move(classNames);
  scaler_ = std::move(scaler);
  trainFrequency_ = std::move(trainFrequency);
  rule_ = std::move(rule);
}

Classifier::Files Classifier::toFiles(const std::string& modelFileName) const {
  if (!trained()) throw Error(modelFileName, "cannot save an untrained classifier");
  Files f;
  f.model = modelBytes();
  const json side = {{"format", kFormat},
               {"kind", kind()},
               {"classes", classNames_},
               {"training_frequency", trainFrequency_},
               {"scaling", scaler_.toJson()},
               {"params", paramsJson()},
               {"decision_rule", rule_.toJson()},
               {"score_kind", toString(scoreKind())},
               {"model_file", modelFileName},
               {"model_bytes", f.model.size()},
               {"model_fnv1a64", fnv1a64(f.model)}};
  f.sidecar = side.dump(2) + "\n";
  return f;
}

std::unique_ptr<Classifier> loadClassifierFromBytes(const std::string& sidecar,
                                                    const std::string& model,
                                                    const std::string& subject) {
  try {
    const json side = json::parse(sidecar);
    if (!side.is_object()) throw Error(subject, "sidecar is not a JSON object");
    if (!side.contains("format") || side["format"] != kFormat)
      throw Error(subject, std::string("sidecar \"format\" is not \"") + kFormat + "\"");
    if (!side.contains("kind") || !side["kind"].is_string())
      throw Error(subject, "sidecar has no \"kind\"");
    const std::string kind = side["kind"].get<std::string>();
    if (side.contains("model_bytes")) {
      if (!side["model_bytes"].is_number_unsigned() ||
          side["model_bytes"].get<std::uint64_t>() != model.size())
        throw Error(subject, "model file size differs from the sidecar (truncated or replaced)");
    }
    if (side.contains("model_fnv1a64")) {
      if (!side["model_fnv1a64"].is_string() || side["model_fnv1a64"].get<std::string>() != fnv1a64(model))
        throw Error(subject, "model file checksum differs from the sidecar (corrupt or replaced)");
    }
    if (!side.contains("classes") || !side["classes"].is_array() || side["classes"].size() < 2 ||
        side["classes"].size() > 65536)
      throw Error(subject, "sidecar \"classes\" must list at least 2 class names");
    std::vector<std::string> classes;
    for (const auto& c : side["classes"]) {
      if (!c.is_string()) throw Error(subject, "sidecar \"classes\" holds a non-string");
      classes.push_back(c.get<std::string>());
    }
    const int k = static_cast<int>(classes.size());
    if (!side.contains("scaling")) throw Error(subject, "sidecar has no \"scaling\"");
    FeatureScaler scaler = FeatureScaler::fromJson(side["scaling"], subject);
    std::vector<double> freq = numberArray(side, "training_frequency", subject);
    if (freq.size() != classes.size())
      throw Error(subject, "sidecar \"training_frequency\" must have one entry per class");
    DecisionRule rule;
    if (side.contains("decision_rule")) rule = DecisionRule::fromJson(side["decision_rule"], subject);
    try {
      rule.validate(k);
    } catch (const Error& e) {
      throw Error(subject, "sidecar " + std::string(e.what()));
    }
    if (!side.contains("params") || !side["params"].is_object())
      throw Error(subject, "sidecar has no \"params\" object");

    std::unique_ptr<Classifier> c;
    if (kind == "svm")
      c = std::make_unique<SvmClassifier>();
    else if (kind == "forest")
      c = std::make_unique<ForestClassifier>();
    else
      throw Error(subject, "unknown model kind \"" + kind + "\"");
    c->restoreCommon(std::move(classes), std::move(scaler), std::move(freq), std::move(rule));
    c->restore(side["params"], model, subject);
    return c;
  } catch (const json::exception& e) {
    throw Error(subject, std::string("malformed sidecar: ") + e.what());
  }
}

std::unique_ptr<Classifier> loadClassifier(const fs::path& path) {
  const fs::path sidecarPath(path.string() + ".json");
  std::error_code ec;
  if (!fs::is_regular_file(sidecarPath, ec))
    throw Error(path.string(), "missing model sidecar " + sidecarPath.filename().string());
  if (!fs::is_regular_file(path, ec)) throw Error(path.string(), "model file not found");
  // Sidecars are small; anything this large is not one of ours (and must not be slurped).
  if (fs::file_size(sidecarPath, ec) > (64u << 20))
    throw Error(sidecarPath.string(), "sidecar is implausibly large");
  const std::string side = readAll(sidecarPath, "model sidecar");
  const std::string model = readAll(path, "model file");
  return loadClassifierFromBytes(side, model, path.string());
}

}  // namespace sylva::ml
