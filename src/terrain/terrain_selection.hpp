// Forward selection of feature groups for one one-vs-all terrain SVM (terrain_selection.cpp).
#pragma once

#include <string>
#include <vector>

#include "sylva/ml/training_set.hpp"
#include "sylva/terrain/terrain_classifier.hpp"

namespace sylva::terrain::detail {

// binary: labels 1 = the class, 0 = the rest, columns = every feature of `groups`. Returns the
// chosen groups in `groups` order; `steps` receives each addition and its CV score.
std::vector<std::string> forwardSelectGroups(const ml::TrainingSet& binary, const std::vector<std::string>& groups,
                                             int hwogfDims, const TerrainParams& params,
                                             std::vector<SelectionStep>& steps);

}  // namespace sylva::terrain::detail
