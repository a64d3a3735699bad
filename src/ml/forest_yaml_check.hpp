// The structural check of a forest model's OpenCV YAML before cv::ml::RTrees::read sees it.
//
// RTrees::read trusts its input: a missing field, a split on a variable that does not exist or a
// node list that is not a tree makes it read out of bounds or through a null pointer (found by
// fuzz/model_fuzz.cpp: "%YAML:1.\nforest:var_all:" segfaults inside OpenCV). The model's checksum
// in the sidecar catches damage, not a crafted file, so the structure is checked here against
// what sylva's own forests contain (ForestClassifier::toFiles writes them through RTrees::write):
// format 3, a classifier over `dims` ordered variables plus the categorical response
// (var_all = dims + 1, cat_var_count 1), the class labels present in training (ascending, each
// < classCount), and per tree a node list in pre-order that forms a full binary tree (depth 0
// first; a node with a split is followed by its two children one level deeper), every split an
// ordered "le" split on a variable < dims, every node's norm_class_idx an index into the labels. Anything else: sylva::Error(subject, "malformed forest
// model: <field>: <problem>").
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace sylva::ml::detail {

void checkForestYaml(const cv::FileNode& forest, int dims, int classCount, const std::string& subject);

}  // namespace sylva::ml::detail
