// terrain::StructureClassifier — terrain classification from lidar structure (dissertation ch. 8):
// graph segmentation of the scan (§8.2.1), NDVIER (§8.2.2.1, organised scans), conditional
// same-segment local point statistics (§8.2.2.2), multi-scale eigen-features, segment shape and
// height above the local ground (structure_features.hpp), classified per point by an RBF SVM
// (§8.2.3, C = 75) or a random forest (sylva::ml).
//
// Contract
// - train(clouds, grouping): every cloud's labels are dataset ids; grouping maps them to classes
//   (ignored ids are left out). Features are computed per cloud, then at most maxSamplesPerClass
//   points per class are drawn over all clouds together (cloud_model.hpp; the forest default
//   draws 10000, the SVM 4000 — libsvm training is superlinear), and the ml classifier is fitted.
//   Every class of the grouping needs at least one training point (else sylva::Error naming it).
// - classify(cloud): per-point class (cloud_model.hpp), stage timings. Rows are scored once per
//   StructureFeatures::representative (the points of one voxel share a row). With segmentFusion
//   f > 0 the per-point scores are blended with the mean score over the point's graph segment
//   (points without a segment keep their own) before the decision rule. The cloud must be of
//   the same kind the feature parameters were trained for (an NDVIER model needs an organised
//   scan).
// - toModelFiles(name): the JSON model document (parameters, grouping, classes, feature names)
//   and, as companions, the ml classifier "<name>.classifier" and its ".json" sidecar
//   (ml/classifier.hpp); fromModelFiles reads them back and checks the feature names and classes
//   agree. Errors: sylva::Error(subject, ...). A CloudClassifier (cloud_classifier.hpp).
// - Deterministic for a seed; results identical for any thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sylva/core/point_cloud.hpp"
#include "sylva/core/label_grouping.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/ml/classifier.hpp"
#include "sylva/ml/forest.hpp"
#include "sylva/ml/svm.hpp"
#include "sylva/terrain/cloud_classifier.hpp"
#include "sylva/terrain/cloud_model.hpp"
#include "sylva/terrain/structure_features.hpp"

namespace sylva::terrain {

enum class StructureLearner { Svm, Forest };
const char* toString(StructureLearner learner) noexcept;
StructureLearner parseStructureLearner(const std::string& text);  // "svm" | "forest"

struct StructureClassifierParams {
  StructureFeatureParams features;
  StructureLearner learner = StructureLearner::Forest;
  ml::SvmParams svm;        // defaults: RBF, C = 75, eps = 0.01 (§8.2.3)
  ml::ForestParams forest;  // defaults: 100 trees, depth 20
  std::size_t maxSamplesPerClass = 0;  // 0 = the learner's default (forest 10000, SVM 4000)
  // Segment vote fusion at classification: scores' = (1 - f) * own + f * (mean score of the
  // point's segment), then the decision rule. 0 = off (per-point decisions). 0.3 chosen by
  // cross-validation by file on the Oakland train half (docs/benchmarks.md "## terrain").
  double segmentFusion = 0.3;
  // Decision tuning (train only): leave-one-cloud-out over the training clouds (each fold trains
  // the same learner on the other clouds and scores the held-out one, with fusion), then per-class
  // score scales maximising the balanced accuracy of those out-of-fold scores, subject to no
  // class's out-of-fold precision falling below tunePrecisionKeep x its precision with scale 1
  // (cloud_model.hpp tuneDecisionScales). The scales become the classifier's DecisionRule.
  // Costs one extra training per cloud; needs >= 2 clouds.
  bool tuneDecision = false;
  double tunePrecisionKeep = 0.8;
  std::uint64_t seed = 1;
  // Throws sylva::Error("structure.<field>", ...): "structure.features.segmentation.knn",
  // "structure.svm.C", "structure.forest.trees", ...
  void validate() const;
  // learner, segmentFusion, tuneDecision, tunePrecisionKeep, maxSamplesPerClass, seed and the
  // nested features table (core/param_table.hpp); svm / forest keep their own validate().
  static const ParamTable<StructureClassifierParams>& table();
  std::size_t samplesPerClass() const;
};

// What decision tuning found (all zero / empty when it did not run).
struct DecisionTuning {
  bool tuned = false;
  double balancedBefore = 0;  // out-of-fold balanced accuracy with scale 1
  double balancedAfter = 0;   // ... with the tuned scales
  std::vector<double> scale;
};

class StructureClassifier final : public CloudClassifier {
 public:
  explicit StructureClassifier(StructureClassifierParams params = {});
  ~StructureClassifier() override;
  StructureClassifier(StructureClassifier&&) noexcept;
  StructureClassifier& operator=(StructureClassifier&&) noexcept;

  void train(const std::vector<PointCloud>& clouds, const LabelGrouping& grouping,
             const ProgressFn& progress = {});
  const char* method() const noexcept override { return "structure"; }
  CloudClassification classify(const PointCloud& cloud) const override;

  // The same two steps on features computed beforehand with params().features (so one feature
  // pass can serve several groupings): labels[c] are the dataset ids of features[c]'s points.
  void trainFeatures(const std::vector<const StructureFeatures*>& features,
                     const std::vector<const std::vector<std::uint32_t>*>& labels,
                     const LabelGrouping& grouping, const ProgressFn& progress = {});
  CloudClassification classifyFeatures(const StructureFeatures& features) const;

  bool trained() const noexcept { return static_cast<bool>(model_); }
  const StructureClassifierParams& params() const noexcept { return params_; }
  const LabelGrouping& grouping() const noexcept override { return grouping_; }
  const ml::Classifier& model() const;  // throws when untrained
  std::size_t trainingSamples() const noexcept { return trainingSamples_; }
  const DecisionTuning& decisionTuning() const noexcept { return tuning_; }

  // The model document plus the learner's two companion files ("<documentName>.classifier" and
  // its ".json" sidecar, ml::Classifier::toFiles); throws when untrained.
  ModelFiles toModelFiles(const std::string& documentName) const override;
  static StructureClassifier fromModelFiles(const nlohmann::json& document, const CompanionReader& readCompanion,
                                            const std::string& subject);

 private:
  StructureClassifierParams params_;
  LabelGrouping grouping_;
  std::unique_ptr<ml::Classifier> model_;
  std::size_t trainingSamples_ = 0;
  DecisionTuning tuning_;

  // Scores of m for every usable point of f (rows = their input indices, in order), scored once
  // per representative, segment-fused: the step before the decision rule.
  cv::Mat fusedScores(const ml::Classifier& m, const StructureFeatures& f, std::vector<int>& rows) const;
};

}  // namespace sylva::terrain
