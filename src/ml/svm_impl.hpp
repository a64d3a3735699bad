// Internal: the trained state of an SvmClassifier, shared with the grid search (which trains and
// evaluates on already-scaled folds without going through the Classifier front end).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "svm_machine.hpp"
#include "sylva/ml/svm.hpp"

namespace sylva::ml {

struct detail::SvmModel {
  MultiClassStrategy strategy = MultiClassStrategy::OneVsOne;  // as trained (K = 2: OneVsOne)
  int classCount = 0;
  double gamma = 0;
  bool probability = false;
  std::vector<detail::SvmMachine> machines;  // 1 (OneVsOne / binary) or K (OneVsAll)

  // Trains on scaled N x D CV_64F data; every class in [0, K) has samples.
  static SvmModel train(const cv::Mat& scaled, const std::vector<int>& labels, int classCount,
                    const SvmParams& params);
  // N x K CV_32F scores (see svm.hpp for their meaning).
  cv::Mat scores(const cv::Mat& scaled) const;
  ScoreKind scoreKind() const noexcept;
};

}  // namespace sylva::ml
