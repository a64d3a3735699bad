// Shared pieces of the terrain point-cloud classifiers (structure_classifier.hpp,
// lalonde_classifier.hpp): the result type, the training-sample draw and the model-file header.
//
// Contract
// - CloudClassification::classOfPoint has one entry per input point, in input order: the class
//   index (0..K-1, into classNames) or kUnclassified (-1) for unusable points (no return,
//   non-finite). Label files written by the CLI store kUnclassifiedLabel (65535) for those.
// - Training samples (drawTrainingRows): for each class, at most `maxPerClass` of its points
//   (0 = all) drawn uniformly without replacement with std::mt19937_64(seed); classes with fewer
//   points keep all of them. Points with class < 0 (ignored by the grouping) are never drawn.
//   The draw is a pure function of (classOfPoint, maxPerClass, seed).
// - Model documents are JSON with "format": "sylva-cloud-model", "version": 1 and
//   "method": "structure" | "lalonde" (docs/formats.md "## terrain model files"); methods produce
//   and parse them, io or the CLI reads and writes the files (cloud_classifier.hpp).
//   cloudModelMethod(document, subject) checks format / version and returns the method
//   (throws sylva::Error(subject, ...) otherwise).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/label_grouping.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/ml/classifier.hpp"

namespace sylva::terrain {

inline constexpr int kUnclassified = -1;
inline constexpr std::uint32_t kUnclassifiedLabel = 65535;
inline constexpr const char* kCloudModelFormat = "sylva-cloud-model";

struct CloudClassification {
  std::vector<int> classOfPoint;
  std::vector<std::string> classNames;
  std::vector<cv::Vec3b> classColors;  // BGR, one per class
  // Wall-clock milliseconds per stage ("segmentation", "eigen_multiscale", ..., "classify").
  StageTimings timings;
};

// Progress messages from long training runs (one call per cloud); may be empty.
using ProgressFn = std::function<void(const std::string&)>;

std::vector<int> drawTrainingRows(const std::vector<int>& classOfPoint, int classCount,
                                  std::size_t maxPerClass, std::uint64_t seed);

// Class index per point from dataset ids: grouping.classOf(id), with kUnmapped / kIgnore -> -1.
// Throws sylva::Error(subject, "label id N is not in grouping G") for unmapped ids, so a grouping
// that misses an id of the data is noticed rather than silently dropping points.
std::vector<int> classesOfLabels(const std::vector<std::uint32_t>& labels, const LabelGrouping& grouping,
                                 const std::string& subject);

// Per-class score scales that maximise balanced accuracy (mean recall over the classes present
// in `classOfRow`) of argmax(scale[k] * score_k) over held-out scores (N x K CV_32F; rows with
// class < 0 are ignored). Coordinate ascent over the fixed grid kDecisionScaleGrid, class 0 held
// at 1 (only ratios matter), one class at a time in index order, a change kept only when it
// strictly improves, until a full round changes nothing (at most 8 rounds). Serial and exact
// integer counting: deterministic. Returns the rule (scale only) and, in *balanced, the balanced
// accuracy it reaches (and in *identityBalanced that of scale 1). precisionKeep in [0, 1]: a
// trial is rejected when some class's precision falls below precisionKeep times its precision
// under scale 1 (0 = unconstrained). O(rounds * K * grid * N * K).
inline constexpr double kDecisionScaleGrid[] = {0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.15, 1.3, 1.5, 1.75, 2.0, 2.5, 3.0};
ml::DecisionRule tuneDecisionScales(const cv::Mat& scores, const std::vector<int>& classOfRow,
                                    double* balanced = nullptr, double* identityBalanced = nullptr,
                                    double precisionKeep = 0.0);

std::string cloudModelMethod(const nlohmann::json& document, const std::string& subject);
// Checks format / version / method (empty `method` = any) of a model document; throws
// sylva::Error(subject, ...). The grouping object of a model document is LabelGrouping::toJson;
// readModelGrouping parses it and requires >= 2 classes.
void checkCloudModelDocument(const nlohmann::json& document, const std::string& method, const std::string& subject);
LabelGrouping readModelGrouping(const nlohmann::json& document, const std::string& subject);

}  // namespace sylva::terrain
