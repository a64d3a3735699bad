// Support vector machine classifier on Debian's libsvm (C-SVC), behind sylva::ml::Classifier.
//
// Kernels: linear K(x,y) = x.y and RBF K(x,y) = exp(-gamma |x - y|^2). The dissertation writes the
// RBF as exp(-|x - y|^2 / (2 delta^2)) (eq. 8.6), i.e. gamma = 1 / (2 delta^2). Features are
// min-max scaled to [-1, 1] first (scaling.hpp).
//
// Strategies (K = number of classes):
//   K = 2: one binary SVM whatever the strategy; scores are [f(x), -f(x)] (DecisionValue), with
//          f > 0 meaning class 0.
//   OneVsOne: libsvm's built-in multi-class: K(K-1)/2 pairwise SVMs and voting; scores are vote
//          fractions votes_k / (K - 1) (VoteFraction); argmax with ties to the lowest index is
//          libsvm's own svm_predict rule, so labels equal libsvm's.
//   OneVsAll: K binary SVMs "class k vs rest"; scores are the K decision values f_k(x)
//          (DecisionValue), prediction = argmax.
//   probability = true: libsvm's Platt scaling (5-fold internal CV at training); scores are class
//          probabilities (Probability) — pairwise coupling for OneVsOne, the K "k vs rest"
//          probabilities normalised to sum 1 for OneVsAll.
// Class weights multiply C per class (libsvm's weight_label / weight; OneVsAll weights the
// positive class k by classWeights[k] and the rest by 1).
//
// Determinism: libsvm draws from the C library's global rand() only for the probability CV (and
// svm_cross_validation, which sylva does not use). train() calls srand(seed) immediately before
// each svm_train under a process-wide mutex, so a model is identical for a seed whatever else the
// process does with threads. Without probability nothing random happens. libsvm's console output
// is silenced once per process (svm_set_print_string_function).
//
// Memory: libsvm's trained model points into the training problem's nodes; sylva deep-copies the
// support vectors into the classifier right after svm_train and frees libsvm's model and the
// problem, so the classifier owns everything it uses. Prediction evaluates the same decision
// functions densely with libsvm's own arithmetic (RBF: sum of squared differences in index order,
// exp, coefficients summed in libsvm's order), so votes equal libsvm's svm_predict; rows run in
// parallel with identical results for any thread count. Probabilities go through libsvm's
// svm_predict_probability on a view of the owned arrays.
// Complexity per sample: O(nSV * D) for RBF, O(P * D) for linear (weights folded, P = pairs).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sylva/ml/classifier.hpp"

namespace sylva::ml {

enum class SvmKernel { Linear, Rbf };
enum class MultiClassStrategy { OneVsOne, OneVsAll };

struct SvmParams {
  SvmKernel kernel = SvmKernel::Rbf;                           // §8.2.3: RBF
  MultiClassStrategy strategy = MultiClassStrategy::OneVsOne;  // libsvm's built-in multi-class
  double C = 75.0;       // §8.2.3: "a cross validation process returns C = 75"
  double gamma = 0.0;    // RBF width; <= 0 means 1 / D (libsvm's default)
  double eps = 0.01;     // §8.2.3: stopping tolerance epsilon = 0.01 (libsvm default 0.001)
  double cacheSizeMb = 100.0;
  bool shrinking = true;
  bool probability = false;
  std::vector<double> classWeights;  // empty or K entries > 0, multiply C per class
  std::uint32_t seed = 1;            // srand() seed for libsvm's probability CV
  NanPolicy nanPolicy = NanPolicy::ImputeMean;

  // Throws sylva::Error("svm.<field>", ...). classCount < 0 skips the classWeights length check.
  void validate(int classCount = -1) const;
};

const char* toString(SvmKernel k) noexcept;
const char* toString(MultiClassStrategy s) noexcept;

namespace detail {
struct SvmModel;  // the trained machines (src/ml/svm_impl.hpp)
}  // namespace detail

class SvmClassifier final : public Classifier {
 public:
  explicit SvmClassifier(SvmParams params = {});
  ~SvmClassifier() override;

  const SvmParams& params() const noexcept { return params_; }
  // gamma actually used (1/D resolved after training or loading).
  double effectiveGamma() const noexcept;
  // Number of support vectors over all binary machines (OneVsAll: summed over the K machines).
  int supportVectorCount() const noexcept;

  ScoreKind scoreKind() const override;
  const char* kind() const noexcept override { return "svm"; }

 protected:
  void fit(const cv::Mat& scaled, const std::vector<int>& labels, int classCount) override;
  cv::Mat scores(const cv::Mat& scaled) const override;
  std::string modelBytes() const override;
  nlohmann::json paramsJson() const override;
  void restore(const nlohmann::json& params, const std::string& modelBytes,
               const std::string& subject) override;

 private:
  SvmParams params_;
  std::unique_ptr<detail::SvmModel> impl_;
};

}  // namespace sylva::ml
