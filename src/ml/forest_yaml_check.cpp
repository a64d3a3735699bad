#include "forest_yaml_check.hpp"

#include <vector>

#include "sylva/core/error.hpp"

namespace sylva::ml::detail {
namespace {

class ForestYamlChecker {
 public:
  explicit ForestYamlChecker(std::string subject) : subject_(std::move(subject)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw Error(subject_, "malformed forest model: " + field + ": " + problem);
  }
  int integer(const cv::FileNode& map, const std::string& key, int lo, int hi) const {
    const cv::FileNode n = map[key];
    if (!n.isInt()) fail(key, "expected an integer");
    const int v = static_cast<int>(n);
    if (v < lo || v > hi) fail(key, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  void real(const cv::FileNode& map, const std::string& key) const {
    const cv::FileNode n = map[key];
    if (!n.isReal() && !n.isInt()) fail(key, "expected a number");
  }
  cv::FileNode sequence(const cv::FileNode& map, const std::string& key, std::size_t size) const {
    const cv::FileNode n = map[key];
    if (!n.isSeq()) fail(key, "expected a sequence");
    if (size > 0 && n.size() != size)
      fail(key, "has " + std::to_string(n.size()) + " entries, expected " + std::to_string(size));
    return n;
  }
  void integers(const cv::FileNode& seq, const std::string& key, int lo, int hi) const {
    for (const cv::FileNode& v : seq) {
      if (!v.isInt() || static_cast<int>(v) < lo || static_cast<int>(v) > hi)
        fail(key, "entries must be integers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
  }

  void tree(const cv::FileNode& t, int index, int dims, int presentClasses) const {
    const std::string where = "trees[" + std::to_string(index) + "]";
    if (!t.isMap()) fail(where, "expected a mapping");
    const cv::FileNode nodes = t["nodes"];
    if (!nodes.isSeq() || nodes.empty()) fail(where + ".nodes", "expected a non-empty sequence");
    // Pre-order of a full binary tree: the depth each next node must have, last = next.
    std::vector<int> pending = {0};
    int k = 0;
    for (const cv::FileNode& node : nodes) {
      const std::string at = where + ".nodes[" + std::to_string(k++) + "]";
      if (!node.isMap()) fail(at, "expected a mapping");
      if (pending.empty()) fail(at, "follows a complete tree");
      const int depth = integer(node, "depth", 0, 1 << 16);
      if (depth != pending.back())
        fail(at + ".depth", std::to_string(depth) + " where the tree needs " + std::to_string(pending.back()));
      pending.pop_back();
      real(node, "value");
      integer(node, "norm_class_idx", 0, presentClasses - 1);
      const cv::FileNode splits = node["splits"];
      if (splits.empty()) continue;  // a leaf
      if (!splits.isSeq() || splits.size() != 1) fail(at + ".splits", "expected one split");
      const cv::FileNode split = splits[0];
      if (!split.isMap()) fail(at + ".splits", "expected a mapping");
      integer(split, "var", 0, dims - 1);
      real(split, "quality");
      real(split, "le");  // sylva's forests have ordered variables only
      pending.push_back(depth + 1);
      pending.push_back(depth + 1);
    }
    if (!pending.empty()) fail(where + ".nodes", "ends before the tree is complete");
  }

 private:
  std::string subject_;
};

}  // namespace

void checkForestYaml(const cv::FileNode& forest, int dims, int classCount, const std::string& subject) {
  const ForestYamlChecker c(subject);
  if (!forest.isMap()) c.fail("forest", "expected a mapping");
  c.integer(forest, "format", 3, 3);
  c.integer(forest, "is_classifier", 1, 1);
  c.integer(forest, "var_all", dims + 1, dims + 1);
  c.integer(forest, "var_count", dims, dims);
  c.integer(forest, "ord_var_count", dims, dims);
  c.integer(forest, "cat_var_count", 1, 1);
  if (!forest["training_params"].isMap()) c.fail("training_params", "expected a mapping");
  c.integer(forest, "global_var_idx", 0, 1);
  const cv::FileNode varIdx = forest["var_idx"];
  if (!varIdx.empty()) c.integers(c.sequence(forest, "var_idx", static_cast<std::size_t>(dims)), "var_idx", 0, dims - 1);
  const cv::FileNode varType = c.sequence(forest, "var_type", static_cast<std::size_t>(dims + 1));
  for (int i = 0; i < dims + 1; ++i)
    if (!varType[i].isInt() || static_cast<int>(varType[i]) != (i < dims ? 0 : 1))
      c.fail("var_type", "expected ordered variables and a categorical response");
  c.integers(c.sequence(forest, "cat_ofs", 0), "cat_ofs", 0, 0);
  // The classes the training data held (a class absent from training is not listed), ascending;
  // norm_class_idx indexes this list.
  const cv::FileNode labels = c.sequence(forest, "class_labels", 0);
  if (labels.empty() || labels.size() > static_cast<std::size_t>(classCount))
    c.fail("class_labels", "has " + std::to_string(labels.size()) + " entries for " + std::to_string(classCount) + " classes");
  c.integers(labels, "class_labels", 0, classCount - 1);
  for (std::size_t i = 1; i < labels.size(); ++i)
    if (static_cast<int>(labels[static_cast<int>(i)]) <= static_cast<int>(labels[static_cast<int>(i - 1)]))
      c.fail("class_labels", "must be ascending");
  const int presentClasses = static_cast<int>(labels.size());
  const int ntrees = c.integer(forest, "ntrees", 1, 1 << 20);
  const cv::FileNode trees = c.sequence(forest, "trees", static_cast<std::size_t>(ntrees));
  int index = 0;
  for (const cv::FileNode& t : trees) c.tree(t, index++, dims, presentClasses);
}

}  // namespace sylva::ml::detail
