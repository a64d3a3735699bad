#include "sylva/ml/training_set.hpp"

#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva::ml {

namespace {

template <typename T>
void checkFinite(const cv::Mat& m, const std::vector<std::string>& names,
                 const std::string& subject) {
  for (int r = 0; r < m.rows; ++r) {
    const T* row = m.ptr<T>(r);
    for (int c = 0; c < m.cols; ++c)
      if (std::isinf(row[c]))
        throw Error(subject, "feature '" + names[static_cast<std::size_t>(c)] +
                                 "' is infinite in row " + std::to_string(r));
  }
}

}  // namespace

void TrainingSet::validate(const std::string& subject, bool requireAllClasses) const {
  if (classNames.size() < 2)
    throw Error(subject, "need at least 2 class names, found " + std::to_string(classNames.size()));
  if (features.empty()) throw Error(subject, "no samples");
  if (features.channels() != 1 || (features.depth() != CV_32F && features.depth() != CV_64F))
    throw Error(subject, "features must be a one-channel CV_32F or CV_64F matrix");
  if (static_cast<std::size_t>(features.rows) != labels.size())
    throw Error(subject, "feature rows (" + std::to_string(features.rows) +
                             ") and labels (" + std::to_string(labels.size()) + ") differ");
  if (!featureNames.empty() && static_cast<int>(featureNames.size()) != features.cols)
    throw Error(subject, "expected " + std::to_string(features.cols) + " feature names, found " +
                             std::to_string(featureNames.size()));
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] < 0 || labels[i] >= classCount())
      throw Error(subject, "label " + std::to_string(labels[i]) + " of row " + std::to_string(i) +
                               " is outside [0, " + std::to_string(classCount()) + ")");
  const auto names = resolvedFeatureNames();
  if (features.depth() == CV_32F)
    checkFinite<float>(features, names, subject);
  else
    checkFinite<double>(features, names, subject);
  if (requireAllClasses) {
    const auto counts = classCounts();
    for (std::size_t k = 0; k < counts.size(); ++k)
      if (counts[k] == 0) throw Error(subject, "class '" + classNames[k] + "' has no samples");
  }
}

std::vector<std::size_t> TrainingSet::classCounts() const {
  std::vector<std::size_t> counts(classNames.size(), 0);
  for (int l : labels)
    if (l >= 0 && l < classCount()) ++counts[static_cast<std::size_t>(l)];
  return counts;
}

TrainingSet TrainingSet::subset(const std::vector<int>& rows) const {
  TrainingSet out;
  out.classNames = classNames;
  out.featureNames = featureNames;
  out.features.create(static_cast<int>(rows.size()), features.cols, features.type());
  out.labels.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int r = rows[i];
    if (r < 0 || r >= features.rows) throw Error("dataset", "subset row out of range");
    features.row(r).copyTo(out.features.row(static_cast<int>(i)));
    out.labels.push_back(labels[static_cast<std::size_t>(r)]);
  }
  return out;
}

std::vector<std::string> TrainingSet::resolvedFeatureNames() const {
  if (!featureNames.empty()) return featureNames;
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(features.cols));
  for (int c = 0; c < features.cols; ++c) names.push_back("f" + std::to_string(c));
  return names;
}

}  // namespace sylva::ml
