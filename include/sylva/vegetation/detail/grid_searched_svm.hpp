// The RBF SVM both camera + lidar vegetation classifiers train (fusion_classifier.hpp,
// remission_classifier.hpp): C and gamma by cross-validated grid search, then one SVM on all of
// `data` with the best pair. `grid` receives the search result. `base` gives every other SVM
// setting (kernel, class weights, ...); the terrain classifier (terrain_classifier.hpp) passes
// class weights.
#pragma once

#include <memory>

#include "sylva/ml/grid_search.hpp"
#include "sylva/ml/svm.hpp"

namespace sylva::vegetation::detail {

inline std::unique_ptr<ml::SvmClassifier> trainGridSearchedSvm(const ml::TrainingSet& data,
                                                               const ml::GridSearchParams& params,
                                                               ml::GridSearchResult& grid,
                                                               ml::SvmParams base = {}) {
  grid = ml::gridSearchSvm(data, base, params);
  base.C = grid.bestC;
  base.gamma = grid.bestGamma;
  auto svm = std::make_unique<ml::SvmClassifier>(base);
  svm->train(data);
  return svm;
}

}  // namespace sylva::vegetation::detail
