// Forward selection of feature groups for the one-vs-all terrain SVMs (contract:
// include/sylva/terrain/terrain_classifier.hpp, "ova").
#include "terrain_selection.hpp"

#include <algorithm>
#include <random>

#include <opencv2/core/utility.hpp>

#include "sylva/ml/grid_search.hpp"
#include "terrain_detail.hpp"

namespace sylva::terrain::detail {
namespace {

// At most `limit` rows, positives first up to half of it, drawn with a fixed seed.
std::vector<int> selectionRows(const std::vector<int>& labels, int limit, std::uint64_t seed) {
  std::vector<int> pos, neg;
  for (std::size_t i = 0; i < labels.size(); ++i) (labels[i] == 1 ? pos : neg).push_back(static_cast<int>(i));
  std::mt19937_64 rng(seed);
  std::shuffle(pos.begin(), pos.end(), rng);
  std::shuffle(neg.begin(), neg.end(), rng);
  const std::size_t half = static_cast<std::size_t>(limit) / 2;
  const auto lim = static_cast<std::size_t>(limit);
  std::size_t np = std::min(pos.size(), half);
  const std::size_t nn = std::min(neg.size(), lim - np);
  np = std::min(pos.size(), lim - nn);
  std::vector<int> rows(pos.begin(), pos.begin() + static_cast<std::ptrdiff_t>(np));
  rows.insert(rows.end(), neg.begin(), neg.begin() + static_cast<std::ptrdiff_t>(nn));
  std::sort(rows.begin(), rows.end());
  return rows;
}

}  // namespace

std::vector<std::string> forwardSelectGroups(const ml::TrainingSet& binary, const std::vector<std::string>& groups,
                                             int hwogfDims, const TerrainParams& p, std::vector<SelectionStep>& steps) {
  const ml::TrainingSet data = binary.subset(selectionRows(binary.labels, p.maxSelectionRegions, p.grid.seed));
  std::vector<std::string> chosen;
  double current = 0;
  ml::SvmParams svm;
  svm.C = 8;
  svm.gamma = 0;  // 1 / D
  const auto counts = data.classCounts();
  const double total = static_cast<double>(data.size());
  for (std::size_t c = 0; c < counts.size(); ++c)
    svm.classWeights.push_back(counts[c] > 0 ? total / (2.0 * static_cast<double>(counts[c])) : 1.0);
  while (chosen.size() < groups.size()) {
    std::vector<std::string> candidates;
    for (const std::string& g : groups)
      if (std::find(chosen.begin(), chosen.end(), g) == chosen.end()) candidates.push_back(g);
    std::vector<double> score(candidates.size(), 0.0);
    cv::parallel_for_(cv::Range(0, static_cast<int>(candidates.size())), [&](const cv::Range& range) {
      for (int i = range.start; i < range.end; ++i) {
        std::vector<std::string> trial = chosen;
        trial.push_back(candidates[static_cast<std::size_t>(i)]);
        ml::TrainingSet t = data;
        const std::vector<int> cols = groupColumns(groups, trial, hwogfDims);
        t.features = selectColumns(data.features, cols);
        t.featureNames.clear();
        for (int col : cols) t.featureNames.push_back(data.featureNames[static_cast<std::size_t>(col)]);
        score[static_cast<std::size_t>(i)] =
            ml::crossValidate(t, svm, p.selectionFolds, p.grid.seed, ml::CvMetric::BalancedAccuracy);
      }
    });
    const auto best = static_cast<std::size_t>(std::max_element(score.begin(), score.end()) - score.begin());
    if (score[best] <= current + 0.002) break;
    current = score[best];
    chosen.push_back(candidates[best]);
    steps.push_back({candidates[best], current});
  }
  if (chosen.empty()) chosen = groups;  // nothing beats chance: keep every feature
  // Column order follows `groups`.
  std::vector<std::string> ordered;
  for (const std::string& g : groups)
    if (std::find(chosen.begin(), chosen.end(), g) != chosen.end()) ordered.push_back(g);
  return ordered;
}

}  // namespace sylva::terrain::detail
