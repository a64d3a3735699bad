// Shared terrain classifier pieces. Contract: include/sylva/terrain/cloud_model.hpp.
#include "sylva/terrain/cloud_model.hpp"

#include <algorithm>
#include <random>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"

namespace sylva::terrain {

std::vector<int> drawTrainingRows(const std::vector<int>& classOfPoint, int classCount,
                                  std::size_t maxPerClass, std::uint64_t seed) {
  std::vector<std::vector<int>> byClass(static_cast<std::size_t>(std::max(0, classCount)));
  for (std::size_t i = 0; i < classOfPoint.size(); ++i) {
    const int c = classOfPoint[i];
    if (c >= 0 && c < classCount) byClass[static_cast<std::size_t>(c)].push_back(static_cast<int>(i));
  }
  std::mt19937_64 rng(seed);
  std::vector<int> rows;
  for (auto& members : byClass) {
    if (maxPerClass > 0 && members.size() > maxPerClass) {
      // Partial Fisher-Yates: the first maxPerClass entries become a uniform sample.
      for (std::size_t a = 0; a < maxPerClass; ++a) {
        std::uniform_int_distribution<std::size_t> pick(a, members.size() - 1);
        std::swap(members[a], members[pick(rng)]);
      }
      members.resize(maxPerClass);
      std::sort(members.begin(), members.end());
    }
    rows.insert(rows.end(), members.begin(), members.end());
  }
  return rows;
}

std::vector<int> classesOfLabels(const std::vector<std::uint32_t>& labels, const LabelGrouping& grouping,
                                 const std::string& subject) {
  std::vector<int> out(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int c = grouping.classOf(labels[i]);
    if (c == LabelGrouping::kUnmapped)
      throw Error(subject, "label id " + std::to_string(labels[i]) + " is not in grouping " + grouping.name);
    out[i] = c < 0 ? -1 : c;
  }
  return out;
}

LabelGrouping readModelGrouping(const nlohmann::json& document, const std::string& subject) {
  if (!document.contains("grouping")) throw Error(subject, "model has no \"grouping\"");
  LabelGrouping g = LabelGrouping::fromJson(document.at("grouping"), subject);
  if (g.classes.size() < 2) throw Error(subject, "grouping needs at least 2 classes");
  return g;
}

void checkCloudModelDocument(const nlohmann::json& j, const std::string& method, const std::string& subject) {
  if (!j.is_object() || j.value("format", std::string()) != kCloudModelFormat)
    throw Error(subject, std::string("not a sylva cloud model (\"format\" must be \"") + kCloudModelFormat + "\")");
  if (!j.contains("version") || !j["version"].is_number_integer())
    throw Error(subject, "model has no integer \"version\"");
  if (const int v = j["version"].get<int>(); v != 1)
    throw Error(subject, "model format version " + std::to_string(v) + ", but this sylva reads version 1" +
                             (v > 1 ? " (written by a newer sylva: upgrade, or retrain with this one)" : ""));
  const std::string m = j.value("method", std::string());
  if (!method.empty() && m != method)
    throw Error(subject, "model method is '" + m + "', expected '" + method + "'");
}

std::string cloudModelMethod(const nlohmann::json& document, const std::string& subject) {
  checkCloudModelDocument(document, "", subject);
  return document.value("method", std::string());
}

namespace {
// Objective of argmax(scale * score) over the rows with a class: balanced accuracy (mean recall
// over present classes), or -1 when a present class's precision falls below its floor.
double scaledObjective(const cv::Mat& scores, const std::vector<int>& cls, const std::vector<double>& scale,
                       const std::vector<double>& precisionFloor, std::vector<double>* precisionOut = nullptr) {
  const int k = scores.cols;
  std::vector<std::size_t> hit(static_cast<std::size_t>(k), 0), total(static_cast<std::size_t>(k), 0),
      predicted(static_cast<std::size_t>(k), 0);
  for (int r = 0; r < scores.rows; ++r) {
    const int c = cls[static_cast<std::size_t>(r)];
    if (c < 0) continue;
    const float* s = scores.ptr<float>(r);
    int best = 0;
    double bestV = scale[0] * s[0];
    for (int j = 1; j < k; ++j) {
      const double v = scale[static_cast<std::size_t>(j)] * s[j];
      if (v > bestV) {
        bestV = v;
        best = j;
      }
    }
    ++total[static_cast<std::size_t>(c)];
    ++predicted[static_cast<std::size_t>(best)];
    if (best == c) ++hit[static_cast<std::size_t>(c)];
  }
  double sum = 0;
  int present = 0;
  bool ok = true;
  if (precisionOut) precisionOut->assign(static_cast<std::size_t>(k), 0.0);
  for (std::size_t j = 0; j < static_cast<std::size_t>(k); ++j) {
    if (total[j] == 0) continue;
    sum += static_cast<double>(hit[j]) / static_cast<double>(total[j]);
    ++present;
    const double p = predicted[j] > 0 ? static_cast<double>(hit[j]) / static_cast<double>(predicted[j]) : 0.0;
    if (precisionOut) (*precisionOut)[j] = p;
    if (!precisionFloor.empty() && p < precisionFloor[j]) ok = false;
  }
  if (!ok) return -1.0;
  return present > 0 ? sum / present : 0.0;
}
}  // namespace

ml::DecisionRule tuneDecisionScales(const cv::Mat& scores, const std::vector<int>& classOfRow, double* balanced,
                                    double* identityBalanced, double precisionKeep) {
  if (scores.type() != CV_32F || scores.cols < 1 || static_cast<std::size_t>(scores.rows) != classOfRow.size())
    throw Error("tuneDecisionScales", "need N x K CV_32F scores and N classes");
  const int k = scores.cols;
  std::vector<double> scale(static_cast<std::size_t>(k), 1.0);
  std::vector<double> floor;
  double best = scaledObjective(scores, classOfRow, scale, floor, &floor);
  for (double& f : floor) f *= precisionKeep;
  if (identityBalanced) *identityBalanced = best;
  for (int round = 0; round < 8; ++round) {
    bool changed = false;
    for (int j = 1; j < k; ++j) {
      for (double g : kDecisionScaleGrid) {
        if (g == scale[static_cast<std::size_t>(j)]) continue;
        std::vector<double> trial = scale;
        trial[static_cast<std::size_t>(j)] = g;
        const double b = scaledObjective(scores, classOfRow, trial, floor);
        if (b > best + 1e-12) {
          best = b;
          scale = trial;
          changed = true;
        }
      }
    }
    if (!changed) break;
  }
  if (balanced) *balanced = best;
  ml::DecisionRule rule;
  rule.scale = scale;
  return rule;
}

}  // namespace sylva::terrain
