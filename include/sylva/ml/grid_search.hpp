// Cross-validated grid search over the SVM's C and gamma, and stratified k-fold splits.
//
// Grid: log2-spaced axes, default C = 2^-5, 2^-3, ..., 2^15 and gamma = 2^-15, 2^-13, ..., 2^3
// (libsvm's "A Practical Guide to Support Vector Classification", grid.py). The linear kernel
// ignores the gamma axis (one point per C; gamma reported as 0).
//
// Protocol: the FeatureScaler is fitted once on the whole dataset (as the libsvm guide does), the
// samples are split into `folds` stratified folds (each class shuffled with std::mt19937_64(seed)
// and dealt round-robin, so every fold holds floor or ceil of N_k / folds samples of class k),
// each fold is predicted by a model trained on the other folds, and the pooled out-of-fold
// predictions are scored with `metric` (balanced accuracy = mean per-class recall by default, or
// accuracy). Grid points run in parallel (TBB); every point's score is computed independently and
// stored in its own slot, so the result is identical for any thread count and for a seed.
// Best point: the highest score; ties go to the smaller C, then the smaller gamma (the smoother
// model). Cost: grid points * folds SVM trainings.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/param_table.hpp"
#include "sylva/ml/training_set.hpp"
#include "sylva/ml/svm.hpp"

namespace sylva::ml {

enum class CvMetric { BalancedAccuracy, Accuracy };

struct Log2Axis {
  double begin = 0, end = 0, step = 1;  // exponents: begin, begin + step, ... <= end
  std::vector<double> values() const;   // 2^e for each exponent
  static const ParamTable<Log2Axis>& table();  // |exponents| <= 100, begin <= end, step > 0
};

struct GridSearchParams {
  Log2Axis log2C{-5, 15, 2};
  Log2Axis log2Gamma{-15, 3, 2};
  int folds = 5;
  std::uint64_t seed = 1;
  CvMetric metric = CvMetric::BalancedAccuracy;
  bool parallel = true;
  void validate() const;  // throws sylva::Error("gridSearch.<field>", ...), e.g. "gridSearch.log2C.step"
  static const ParamTable<GridSearchParams>& table();  // core/param_table.hpp
};

struct GridPoint {
  double C = 0, gamma = 0, score = 0;
};

struct GridSearchResult {
  double bestC = 0, bestGamma = 0, bestScore = 0;
  std::vector<GridPoint> grid;  // C-major: for each C, every gamma
  // {"best":{"C","gamma","score"},"grid":[{"C","gamma","score"}, ...]}
  nlohmann::json toJson() const;
};

// Fold index (0..folds-1) per sample, stratified by label. A class with fewer samples than folds
// is dealt to the first folds only (those folds then train without it). Throws sylva::Error unless
// 2 <= folds <= N.
std::vector<int> stratifiedFolds(const std::vector<int>& labels, int classCount, int folds,
                                 std::uint64_t seed);

// Out-of-fold score of one parameter set (the building block of the grid).
double crossValidate(const TrainingSet& data, const SvmParams& params, int folds, std::uint64_t seed,
                     CvMetric metric = CvMetric::BalancedAccuracy);

// Searches C x gamma around `base` (kernel, strategy, weights, eps ... are kept from it).
GridSearchResult gridSearchSvm(const TrainingSet& data, const SvmParams& base,
                               const GridSearchParams& params = {});

const char* toString(CvMetric m) noexcept;

}  // namespace sylva::ml
