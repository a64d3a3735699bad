// Flattened forest evaluator. Contract: include/sylva/ml/flat_forest.hpp.
#include "sylva/ml/flat_forest.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/ml.hpp>

#include "sylva/core/error.hpp"

namespace sylva::ml {

FlatForest FlatForest::fromRTrees(const cv::ml::RTrees& trees, int classCount, int dims,
                                  const std::string& subject) {
  const auto& cvNodes = trees.getNodes();
  const auto& cvSplits = trees.getSplits();
  const auto& cvRoots = trees.getRoots();
  if (cvRoots.empty()) throw Error(subject, "forest model has no trees");
  if (classCount < 1 || dims < 1) throw Error(subject, "forest needs >= 1 class and >= 1 feature");
  const int n = static_cast<int>(cvNodes.size());
  FlatForest f;
  f.classCount_ = classCount;
  f.dims_ = dims;
  f.nodes_.resize(cvNodes.size());
  f.cls_.resize(cvNodes.size());
  for (std::size_t t = 0; t < cvRoots.size(); ++t) {
    const int r = cvRoots[t];
    if (r < 0 || r >= n || (t > 0 && r <= cvRoots[t - 1]))
      throw Error(subject, "forest model has a root index out of range");
  }
  for (std::size_t t = 0; t < cvRoots.size(); ++t) {
    // Tree t owns the nodes [root_t, root_{t+1}): OpenCV appends each tree's nodes in order.
    const int begin = cvRoots[t];
    const int end = t + 1 < cvRoots.size() ? cvRoots[t + 1] : n;
    std::vector<int> depth(static_cast<std::size_t>(end - begin), -1);
    depth[0] = 0;
    int maxDepth = 0;
    for (int i = begin; i < end; ++i) {
      const auto& src = cvNodes[static_cast<std::size_t>(i)];
      Node& dst = f.nodes_[static_cast<std::size_t>(i)];
      const double v = src.value;
      if (!(v >= 0 && v < classCount) || v != std::floor(v))
        throw Error(subject, "forest model predicts a class outside the sidecar's classes");
      f.cls_[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(v);
      const auto self = static_cast<std::uint32_t>(i);
      dst = Node{0.0f, 0, {self, self}};
      const int d = depth[static_cast<std::size_t>(i - begin)];
      if (src.split < 0 || d < 0) continue;  // a leaf, or a node no walk reaches
      if (src.split >= static_cast<int>(cvSplits.size()))
        throw Error(subject, "forest model has a split index out of range");
      const auto& sp = cvSplits[static_cast<std::size_t>(src.split)];
      if (sp.varIdx < 0 || sp.varIdx >= dims || !std::isfinite(sp.c))
        throw Error(subject, "forest model has a split on an unknown feature");
      // Children inside the tree and after their parent: no cycles, no escape from the arrays.
      for (int c : {src.left, src.right})
        if (c >= end || (c >= 0 && c <= i)) throw Error(subject, "forest model has a child index out of range");
      // A missing child means "stop here" (OpenCV ends the walk at this node): point it to self;
      // the same decision is then taken again at every remaining step.
      const std::uint32_t left = src.left >= 0 ? static_cast<std::uint32_t>(src.left) : self;
      const std::uint32_t right = src.right >= 0 ? static_cast<std::uint32_t>(src.right) : self;
      dst.threshold = sp.c;
      dst.var = static_cast<std::uint32_t>(sp.varIdx);
      // Left when (x <= c) != inversed: with inversed the "x <= c" branch is the right child.
      dst.child[0] = sp.inversed ? right : left;
      dst.child[1] = sp.inversed ? left : right;
      for (int c : {src.left, src.right})
        if (c >= 0) {
          int& dc = depth[static_cast<std::size_t>(c - begin)];
          dc = std::max(dc, d + 1);
          maxDepth = std::max(maxDepth, d + 1);
        }
    }
    f.roots_.push_back(static_cast<std::uint32_t>(begin));
    f.steps_.push_back(maxDepth);
  }
  return f;
}

int FlatForest::maxDepth() const noexcept {
  return steps_.empty() ? 0 : *std::max_element(steps_.begin(), steps_.end());
}

void FlatForest::votesOfBlock(const float* x, std::size_t stride, int n, std::int32_t* votes) const {
  constexpr int kLanes = 16;
  const Node* nodes = nodes_.data();
  const std::int32_t* cls = cls_.data();
  const auto K = static_cast<std::size_t>(classCount_);
  std::fill(votes, votes + static_cast<std::size_t>(n) * K, 0);
  for (std::size_t t = 0; t < roots_.size(); ++t) {
    const std::uint32_t root = roots_[t];
    const int steps = steps_[t];
    int i = 0;
    for (; i + kLanes <= n; i += kLanes) {
      std::uint32_t cur[kLanes];
      const float* row[kLanes];
      for (int j = 0; j < kLanes; ++j) {
        cur[j] = root;
        row[j] = x + static_cast<std::size_t>(i + j) * stride;
      }
      for (int s = 0; s < steps; ++s)
        for (int j = 0; j < kLanes; ++j) {
          const Node& nd = nodes[cur[j]];
          cur[j] = nd.child[!(row[j][nd.var] <= nd.threshold)];
        }
      for (int j = 0; j < kLanes; ++j) ++votes[static_cast<std::size_t>(i + j) * K + static_cast<std::size_t>(cls[cur[j]])];
    }
    for (; i < n; ++i) {
      const float* r = x + static_cast<std::size_t>(i) * stride;
      std::uint32_t cur = root;
      for (int s = 0; s < steps; ++s) {
        const Node& nd = nodes[cur];
        cur = nd.child[!(r[nd.var] <= nd.threshold)];
      }
      ++votes[static_cast<std::size_t>(i) * K + static_cast<std::size_t>(cls[cur])];
    }
  }
}

cv::Mat FlatForest::votes(const cv::Mat& samples) const {
  if (roots_.empty()) throw Error("forest", "not trained");
  if (samples.type() != CV_32F || samples.cols != dims_)
    throw Error("forest", "expected CV_32F samples with " + std::to_string(dims_) + " columns");
  cv::Mat out(samples.rows, classCount_, CV_32S);
  if (samples.rows == 0) return out;
  constexpr int kBlock = 256;
  const std::size_t stride = samples.step1();
  cv::parallel_for_(cv::Range(0, (samples.rows + kBlock - 1) / kBlock), [&](const cv::Range& range) {
    for (int b = range.start; b < range.end; ++b) {
      const int r0 = b * kBlock, n = std::min(kBlock, samples.rows - r0);
      // Rows of `out` are contiguous (freshly allocated), so the block's votes are one run.
      votesOfBlock(samples.ptr<float>(r0), stride, n, out.ptr<std::int32_t>(r0));
    }
  });
  return out;
}

}  // namespace sylva::ml
