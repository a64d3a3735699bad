// The classifier interface shared by the SVM and the random forest, and the model-file loader.
//
// Flow: train(TrainingSet) learns a FeatureScaler on the training features (see scaling.hpp), scales
// them and fits the model on the scaled data. predictScores(X) scales X with the stored scaler and
// returns an N x K CV_32F matrix of per-class scores (column k = classNames()[k]); what a score
// means is scoreKind(): probabilities (rows sum to 1), signed decision values (larger = more
// confident), or vote fractions in [0, 1]. predict(X) applies the DecisionRule to those scores
// and returns class indices.
//
// DecisionRule — adjustable after training so small classes (wires) are not drowned and their
// false positives can be held down:
//   adjusted_k = scale[k] * score_k + bias[k]            (empty vectors = scale 1, bias 0)
//   prediction = the class with the highest adjusted score among those with
//                adjusted_k >= minScore[k] (empty = no threshold); if no class passes,
//                `fallback` when >= 0, else the plain argmax of the adjusted scores.
// Ties go to the lowest class index (libsvm's voting rule). Priors for probabilistic scores:
// scale[k] = targetPrior[k] / trainingFrequency[k] is the Bayes prior shift (see withPriorShift).
//
// Model files: toFiles(name) gives the model (libsvm text for the SVM, OpenCV FileStorage YAML for
// the forest) and its JSON sidecar (docs/formats.md "Model files") as bytes; io / the CLI write
// them to `path` and `path + ".json"`. loadClassifier(path) reads the sidecar, dispatches on its "kind" and throws
// sylva::Error(path, ...) on a missing sidecar, a wrong "format", a checksum mismatch, or a
// malformed / truncated model.
//
// Thread safety: const methods (predict, predictScores, toFiles) are safe to call concurrently;
// train and setDecisionRule are not.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/ml/training_set.hpp"
#include "sylva/ml/scaling.hpp"

namespace sylva::ml {

enum class ScoreKind { Probability, DecisionValue, VoteFraction };
const char* toString(ScoreKind kind) noexcept;

struct DecisionRule {
  std::vector<double> scale;     // empty or K entries, each finite and > 0
  std::vector<double> bias;      // empty or K finite entries
  std::vector<double> minScore;  // empty or K entries (may be -inf = no threshold)
  int fallback = -1;             // class used when no class passes its threshold; -1 = argmax

  // Throws sylva::Error("decisionRule.<field>", ...) on wrong lengths or values.
  void validate(int classCount) const;
  bool isIdentity() const noexcept;

  // argmax rule above applied to one row of K scores.
  int decide(const float* scores, int classCount) const noexcept;

  // Bayes prior shift for probability scores: scale[k] = target[k] / trainFrequency[k].
  static DecisionRule withPriorShift(const std::vector<double>& trainFrequency,
                                     const std::vector<double>& targetPrior);

  nlohmann::json toJson() const;
  static DecisionRule fromJson(const nlohmann::json& j, const std::string& subject);
};

class Classifier {
 public:
  virtual ~Classifier();
  Classifier(const Classifier&) = delete;
  Classifier& operator=(const Classifier&) = delete;

  // Validates the dataset (every class needs >= 1 sample, unless acceptsEmptyClasses(): then at
  // least 2 classes need samples and the others are simply never predicted), fits the scaler,
  // then the model. Resets the decision rule to identity.
  void train(const TrainingSet& data);

  // N x K CV_32F scores; X is N x D (CV_32F or CV_64F), D = dims(). `imputed` receives the number
  // of NaN values replaced by training means (NanPolicy::ImputeMean).
  cv::Mat predictScores(const cv::Mat& features, std::size_t* imputed = nullptr) const;
  // Class indices after the decision rule.
  std::vector<int> predict(const cv::Mat& features, std::size_t* imputed = nullptr) const;
  // The decision rule applied to precomputed scores (N x K CV_32F).
  std::vector<int> decide(const cv::Mat& scores) const;

  bool trained() const noexcept { return !classNames_.empty(); }
  int dims() const noexcept { return scaler_.dims(); }
  int classCount() const noexcept { return static_cast<int>(classNames_.size()); }
  const std::vector<std::string>& classNames() const noexcept { return classNames_; }
  const std::vector<std::string>& featureNames() const noexcept { return scaler_.names(); }
  const FeatureScaler& scaler() const noexcept { return scaler_; }
  // Training samples per class divided by the training size (for DecisionRule::withPriorShift).
  const std::vector<double>& trainingFrequency() const noexcept { return trainFrequency_; }

  const DecisionRule& decisionRule() const noexcept { return rule_; }
  void setDecisionRule(DecisionRule rule);  // validates against classCount()

  // True when the learner can be trained with some named classes absent (the forest: its trees
  // then never vote for them); the SVM needs every class.
  virtual bool acceptsEmptyClasses() const noexcept { return false; }

  virtual ScoreKind scoreKind() const = 0;
  virtual const char* kind() const noexcept = 0;  // "svm" | "forest"

  // The model document: the model bytes and the sidecar document, which names the model file
  // `modelFileName` (a file name, no folder). ml writes no files: the caller writes the model, then
  // the sidecar as `<model>.json` (the CLI through io::AtomicFileSet). Throws sylva::Error if
  // untrained.
  struct Files {
    std::string model;
    std::string sidecar;  // JSON text, as loadClassifierFromBytes reads it
  };
  Files toFiles(const std::string& modelFileName) const;

 protected:
  Classifier() = default;
  NanPolicy nanPolicy_ = NanPolicy::ImputeMean;

  // Scaled N x D CV_64F in, labels in [0, K). Every class has at least one sample.
  virtual void fit(const cv::Mat& scaled, const std::vector<int>& labels, int classCount) = 0;
  // Scaled N x D CV_64F in, N x K CV_32F out.
  virtual cv::Mat scores(const cv::Mat& scaled) const = 0;
  // The model file's bytes and the kind-specific "params" object of the sidecar.
  virtual std::string modelBytes() const = 0;
  virtual nlohmann::json paramsJson() const = 0;
  // Inverse of modelBytes()/paramsJson() for loaders; throws sylva::Error(subject, ...).
  virtual void restore(const nlohmann::json& params, const std::string& modelBytes,
                       const std::string& subject) = 0;

  // For loaders: restore the common state read from a sidecar.
  void restoreCommon(std::vector<std::string> classNames, FeatureScaler scaler,
                     std::vector<double> trainFrequency, DecisionRule rule);

  friend std::unique_ptr<Classifier> loadClassifierFromBytes(const std::string& sidecar,
                                                             const std::string& model,
                                                             const std::string& subject);

 private:
  std::vector<std::string> classNames_;
  FeatureScaler scaler_;
  std::vector<double> trainFrequency_;
  DecisionRule rule_;
};

// Reads `path` + `path.json`. Throws sylva::Error(path or sidecar path, ...) on any problem.
std::unique_ptr<Classifier> loadClassifier(const std::filesystem::path& path);

// The same from bytes already in memory (used by loadClassifier and the fuzz target): `sidecar`
// is the JSON text, `model` the model file's bytes, `subject` names them in errors.
std::unique_ptr<Classifier> loadClassifierFromBytes(const std::string& sidecar,
                                                    const std::string& model,
                                                    const std::string& subject);

}  // namespace sylva::ml
