// Random forest classifier on OpenCV's cv::ml::RTrees, behind sylva::ml::Classifier.
//
// Scores are vote fractions (ScoreKind::VoteFraction): the share of trees voting for each class,
// the same votes as cv::ml::RTrees::getVotes, but from ml::FlatForest (flat_forest.hpp), a
// compact copy of the trained trees built once at train / load time (every node validated, then
// walked branch-free, 16 samples in lockstep, in parallel). Model files stay OpenCV's YAML.
// Features go through the same FeatureScaler as the SVM (trees are invariant to it; it is kept
// so the NaN policy and the model files are uniform). Classes without training samples are
// allowed (acceptsEmptyClasses): the trees never vote for them.
//
// Class priors (ForestParams::classPriors) are OpenCV's DTrees priors: they re-weight the classes
// in the split criterion at training time (a class with prior 2 counts twice). For adjustments
// after training use the Classifier's DecisionRule.
//
// Determinism: train() sets cv::theRNG().state = seed and hands RTrees a row order permuted by a
// seed-driven generator, under a process-wide mutex (theRNG() is per-thread, but OpenCV's RTrees
// keeps its own generator seeded to a constant, so the permutation is what makes the seed
// matter). The same seed gives the same forest; prediction is deterministic.
// Complexity: training O(trees * N log N * activeVars), prediction O(trees * depth) per sample.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sylva/ml/classifier.hpp"

namespace sylva::ml {

struct ForestParams {
  int trees = 100;
  int maxDepth = 20;
  int minSampleCount = 2;   // a node with fewer samples is not split
  int activeVarCount = 0;   // features tried per split; 0 = sqrt(D) (OpenCV's default)
  std::vector<double> classPriors;  // empty or K entries > 0
  std::uint64_t seed = 1;
  NanPolicy nanPolicy = NanPolicy::ImputeMean;

  // Throws sylva::Error("forest.<field>", ...). classCount < 0 skips the priors length check.
  void validate(int classCount = -1) const;
};

namespace detail {
struct ForestModel;  // the trained trees (src/ml/forest.cpp)
}  // namespace detail

class ForestClassifier final : public Classifier {
 public:
  explicit ForestClassifier(ForestParams params = {});
  ~ForestClassifier() override;

  const ForestParams& params() const noexcept { return params_; }

  ScoreKind scoreKind() const override { return ScoreKind::VoteFraction; }
  const char* kind() const noexcept override { return "forest"; }
  bool acceptsEmptyClasses() const noexcept override { return true; }

 protected:
  void fit(const cv::Mat& scaled, const std::vector<int>& labels, int classCount) override;
  cv::Mat scores(const cv::Mat& scaled) const override;
  std::string modelBytes() const override;
  nlohmann::json paramsJson() const override;
  void restore(const nlohmann::json& params, const std::string& modelBytes,
               const std::string& subject) override;

 private:
  ForestParams params_;
  std::unique_ptr<detail::ForestModel> impl_;
};

}  // namespace sylva::ml
