// DecisionRule: the argmax / bias / scale / threshold / fallback semantics, and that thresholds
// buy back precision for a small class on an imbalanced problem.
#include <gtest/gtest.h>

#include <limits>

#include "synthetic.hpp"
#include "sylva/core/error.hpp"
#include "sylva/ml/forest.hpp"
#include "sylva/ml/svm.hpp"

using namespace sylva;
using namespace sylva::ml;

namespace {

double precisionOf(const std::vector<int>& truth, const std::vector<int>& pred, int k) {
  int tp = 0, p = 0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (pred[i] == k) {
      ++p;
      tp += truth[i] == k;
    }
  return p == 0 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(tp) / p;
}

double recallOf(const std::vector<int>& truth, const std::vector<int>& pred, int k) {
  int tp = 0, n = 0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (truth[i] == k) {
      ++n;
      tp += pred[i] == k;
    }
  return static_cast<double>(tp) / n;
}

// A big class 0 and a small, overlapping class 1 ("wires").
TrainingSet imbalanced(unsigned seed) {
  return test::blobs({{0.f, 0.f}, {1.2f, 0.f}}, {2000, 60}, 0.5f, 2, seed);
}

}  // namespace

TEST(DecisionRule, HandComputedDecisions) {
  const float s[3] = {0.5f, 0.3f, 0.2f};
  DecisionRule r;
  EXPECT_TRUE(r.isIdentity());
  EXPECT_EQ(r.decide(s, 3), 0);
  r.bias = {0.0, 0.25, 0.0};  // 0.55 beats 0.5
  EXPECT_EQ(r.decide(s, 3), 1);
  r.bias.clear();
  r.scale = {1.0, 1.0, 3.0};  // 0.6 beats 0.5
  EXPECT_EQ(r.decide(s, 3), 2);
  r.scale.clear();
  r.minScore = {0.6, -std::numeric_limits<double>::infinity(), 0.0};  // class 0 fails, 1 is next
  EXPECT_EQ(r.decide(s, 3), 1);
  r.minScore = {0.6, 0.6, 0.6};  // nobody passes: argmax
  EXPECT_EQ(r.decide(s, 3), 0);
  r.fallback = 2;  // ... or the fallback class
  EXPECT_EQ(r.decide(s, 3), 2);
  const float tie[3] = {0.4f, 0.4f, 0.2f};
  EXPECT_EQ(DecisionRule{}.decide(tie, 3), 0) << "ties go to the lowest index";

  const DecisionRule shift = DecisionRule::withPriorShift({0.9, 0.1}, {0.5, 0.5});
  ASSERT_EQ(shift.scale.size(), 2u);
  EXPECT_NEAR(shift.scale[0], 0.5 / 0.9, 1e-12);
  EXPECT_NEAR(shift.scale[1], 5.0, 1e-12);
}

TEST(DecisionRule, ValidationNamesTheField) {
  DecisionRule r;
  r.scale = {1.0};
  try {
    r.validate(2);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "decisionRule.scale");
  }
  r.scale = {1.0, 0.0};
  EXPECT_THROW(r.validate(2), Error);
  r.scale.clear();
  r.fallback = 2;
  EXPECT_THROW(r.validate(2), Error);
  r.fallback = -1;
  r.minScore = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  EXPECT_THROW(r.validate(2), Error);
}

TEST(DecisionRule, ThresholdRaisesSmallClassPrecisionForTheSvm) {
  // Up-weighting the small class buys recall at the cost of many false positives; a minimum
  // decision value (margin) for it after training buys the precision back.
  const TrainingSet train = imbalanced(41), probe = imbalanced(42);
  SvmParams p;
  p.C = 1;
  p.gamma = 1;
  p.classWeights = {1.0, 30.0};
  SvmClassifier svm(p);
  svm.train(train);
  const cv::Mat scores = svm.predictScores(probe.features);
  const auto before = svm.decide(scores);
  DecisionRule rule;
  rule.minScore = {-std::numeric_limits<double>::infinity(), 0.8};  // score_1 = -f >= 0.8
  svm.setDecisionRule(rule);
  const auto after = svm.decide(scores);
  const double p0 = precisionOf(probe.labels, before, 1), p1 = precisionOf(probe.labels, after, 1);
  EXPECT_GT(p1, p0 + 0.05) << "precision before " << p0 << " after " << p1;
  EXPECT_GT(recallOf(probe.labels, after, 1), 0.0);
}

TEST(DecisionRule, ThresholdAndBiasRaiseSmallClassPrecisionForTheForest) {
  const TrainingSet train = imbalanced(43), probe = imbalanced(44);
  ForestParams p;
  p.trees = 60;
  p.maxDepth = 6;
  p.classPriors = {1.0, 30.0};
  ForestClassifier forest(p);
  forest.train(train);
  const cv::Mat scores = forest.predictScores(probe.features);
  const auto before = forest.decide(scores);
  DecisionRule rule;
  rule.bias = {0.3, 0.0};  // the small class must win by more than 0.3 of the votes
  forest.setDecisionRule(rule);
  const auto after = forest.decide(scores);
  const double p0 = precisionOf(probe.labels, before, 1), p1 = precisionOf(probe.labels, after, 1);
  EXPECT_GT(p1, p0 + 0.05) << "precision before " << p0 << " after " << p1;
  EXPECT_GT(recallOf(probe.labels, after, 1), 0.0);
  DecisionRule wrongLength;
  wrongLength.scale = {1.0};
  EXPECT_THROW(forest.setDecisionRule(wrongLength), Error);
}
