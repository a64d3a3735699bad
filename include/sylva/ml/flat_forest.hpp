// A trained OpenCV random forest (cv::ml::RTrees) converted once into compact node arrays and
// evaluated without OpenCV: the same votes as cv::ml::RTrees::getVotes, several times faster.
//
// Contract
// - fromRTrees(trees, classCount, dims, subject) validates every node of a trained classifier
//   forest once (class values integral in [0, classCount), split features in [0, dims), finite
//   thresholds, roots increasing, every child inside its own tree and after its parent — so a
//   damaged model file cannot make the walk leave the arrays or loop) and throws
//   sylva::Error(subject, ...) otherwise. Surrogate splits are not supported (sylva trains without
//   them) and every variable is ordered (sylva trains no categorical features).
// - Walk rule (OpenCV's DTreesImpl::predictTrees for ordered variables without surrogates): at a
//   split node go left when (x[var] <= c) != inversed, stop at a leaf or when the chosen child is
//   missing; the tree votes for the class value of the node where it stopped. NaN compares false
//   (as in OpenCV; sylva's scaler imputes NaN before prediction anyway).
// - Layout: 16-byte nodes {threshold, var, child[2]}; `inversed` is folded into the child order;
//   leaves point to themselves, so every walk of a tree runs a fixed number of steps (the tree's
//   depth) with no data-dependent branch, and 16 samples walk a tree in lockstep (independent
//   loads in flight). Trees are evaluated tree-major over blocks of 256 samples so one tree's
//   nodes stay in cache while the block walks it.
// - votes(samples): samples is N x dims CV_32F (any row stride); returns N x classCount CV_32S
//   vote counts (row sums = treeCount()). Work is split over blocks of rows with
//   cv::parallel_for_; each row's votes are computed by one fixed sequence of operations, so the
//   result is identical for any thread count.
// - Complexity: O(N * sum over trees of depth). Memory: 16 bytes + 4 bytes per node.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace cv::ml {
class RTrees;
}

namespace sylva::ml {

class FlatForest {
 public:
  FlatForest() = default;
  static FlatForest fromRTrees(const cv::ml::RTrees& trees, int classCount, int dims, const std::string& subject);

  int treeCount() const noexcept { return static_cast<int>(roots_.size()); }
  int classCount() const noexcept { return classCount_; }
  int dims() const noexcept { return dims_; }
  std::size_t nodeCount() const noexcept { return nodes_.size(); }
  int maxDepth() const noexcept;

  // N x classCount CV_32S vote counts (contract above). Throws sylva::Error on a wrong type/width.
  cv::Mat votes(const cv::Mat& samples) const;

 private:
  struct Node {
    float threshold;
    std::uint32_t var;
    std::uint32_t child[2];  // [0]: x[var] <= threshold, [1]: otherwise (NaN included)
  };
  static_assert(sizeof(Node) == 16, "FlatForest nodes are 16 bytes");

  void votesOfBlock(const float* x, std::size_t stride, int n, std::int32_t* votes) const;

  std::vector<Node> nodes_;
  std::vector<std::int32_t> cls_;      // per node: the class voted for when the walk stops here
  std::vector<std::uint32_t> roots_;   // per tree
  std::vector<std::int32_t> steps_;    // per tree: its depth (walk length)
  int classCount_ = 0, dims_ = 0;
};

}  // namespace sylva::ml
