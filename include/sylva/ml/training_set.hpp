// Labelled feature matrices for sylva::ml.
//
// Convention: `features` is CV_32F (or CV_64F), one row per sample, one column per feature; it may
// contain NaN (handled by the FeatureScaler's NanPolicy) but never ±Inf. `labels[i]` is the class
// *index* of row i into `classNames` (0 <= label < classNames.size()); classifiers predict class
// indices in the same numbering. `featureNames` is optional (empty, or one name per column) and
// is used in error messages ("feature 'ndvier' is NaN in every training row") and model files.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace sylva::ml {

struct TrainingSet {
  cv::Mat features;                       // N x D, CV_32F or CV_64F
  std::vector<int> labels;                // N class indices
  std::vector<std::string> classNames;    // K >= 2 names
  std::vector<std::string> featureNames;  // empty or D names

  std::size_t size() const noexcept { return labels.size(); }
  int dims() const noexcept { return features.cols; }
  int classCount() const noexcept { return static_cast<int>(classNames.size()); }

  // Throws sylva::Error(subject, ...) when the shapes disagree, a label is out of range, the
  // matrix type is wrong, fewer than 2 classes are named or a value is ±Inf. `requireAllClasses`
  // additionally demands at least one sample per class (training needs it).
  void validate(const std::string& subject = "dataset", bool requireAllClasses = false) const;

  // Number of samples per class (length K).
  std::vector<std::size_t> classCounts() const;

  // The rows listed in `rows` (in that order), with the same names.
  TrainingSet subset(const std::vector<int>& rows) const;

  // Column names, generated as "f0", "f1", ... when featureNames is empty.
  std::vector<std::string> resolvedFeatureNames() const;
};

}  // namespace sylva::ml
