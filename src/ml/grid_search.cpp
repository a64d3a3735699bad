#include "sylva/ml/grid_search.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "svm_impl.hpp"
#include "sylva/core/error.hpp"

namespace sylva::ml {

namespace {

cv::Mat rowsOf(const cv::Mat& m, const std::vector<int>& rows) {
  cv::Mat out(static_cast<int>(rows.size()), m.cols, m.type());
  for (std::size_t i = 0; i < rows.size(); ++i) m.row(rows[i]).copyTo(out.row(static_cast<int>(i)));
  return out;
}

double score(const std::vector<int>& truth, const std::vector<int>& pred, int K, CvMetric metric) {
  std::vector<double> hit(static_cast<std::size_t>(K), 0), total(static_cast<std::size_t>(K), 0);
  double correct = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto t = static_cast<std::size_t>(truth[i]);
    total[t] += 1;
    if (pred[i] == truth[i]) {
      hit[t] += 1;
      correct += 1;
    }
  }
  if (metric == CvMetric::Accuracy) return correct / static_cast<double>(truth.size());
  double sum = 0;
  int present = 0;
  for (int k = 0; k < K; ++k)
    if (total[static_cast<std::size_t>(k)] > 0) {
      sum += hit[static_cast<std::size_t>(k)] / total[static_cast<std::size_t>(k)];
      ++present;
    }
  return sum / present;
}

// Out-of-fold score on already-scaled data with precomputed folds.
double crossValidateScaled(const cv::Mat& scaled, const std::vector<int>& labels, int K,
                           const std::vector<int>& fold, int folds, const SvmParams& params,
                           CvMetric metric) {
  std::vector<int> pred(labels.size(), -1);
  for (int f = 0; f < folds; ++f) {
    std::vector<int> trainRows, testRows;
    for (std::size_t i = 0; i < labels.size(); ++i)
      (fold[i] == f ? testRows : trainRows).push_back(static_cast<int>(i));
    if (testRows.empty()) continue;
    // Classes absent from this training split are remapped away: libsvm needs each label present.
    std::vector<int> present(static_cast<std::size_t>(K), 0);
    for (int r : trainRows) present[static_cast<std::size_t>(labels[static_cast<std::size_t>(r)])] = 1;
    std::vector<int> toLocal(static_cast<std::size_t>(K), -1), toGlobal;
    for (int k = 0; k < K; ++k)
      if (present[static_cast<std::size_t>(k)]) {
        toLocal[static_cast<std::size_t>(k)] = static_cast<int>(toGlobal.size());
        toGlobal.push_back(k);
      }
    const int localK = static_cast<int>(toGlobal.size());
    if (localK < 2) throw Error("gridSearch.folds", "a training split holds fewer than 2 classes");
    std::vector<int> trainLabels;
    trainLabels.reserve(trainRows.size());
    for (int r : trainRows)
      trainLabels.push_back(toLocal[static_cast<std::size_t>(labels[static_cast<std::size_t>(r)])]);
    SvmParams p = params;
    if (!p.classWeights.empty()) {
      p.classWeights.clear();
      for (int g : toGlobal) p.classWeights.push_back(params.classWeights[static_cast<std::size_t>(g)]);
    }
    const auto impl = detail::SvmModel::train(rowsOf(scaled, trainRows), trainLabels, localK, p);
    const cv::Mat s = impl.scores(rowsOf(scaled, testRows));
    for (std::size_t i = 0; i < testRows.size(); ++i) {
      const float* row = s.ptr<float>(static_cast<int>(i));
      const int best = static_cast<int>(std::max_element(row, row + localK) - row);
      pred[static_cast<std::size_t>(testRows[i])] = toGlobal[static_cast<std::size_t>(best)];
    }
  }
  return score(labels, pred, K, metric);
}

struct Prepared {
  cv::Mat scaled;
  std::vector<int> fold;
};

Prepared prepare(const TrainingSet& data, const SvmParams& params, int folds, std::uint64_t seed) {
  data.validate("dataset", true);
  FeatureScaler scaler;
  scaler.fit(data.features, data.featureNames, params.nanPolicy);
  return {scaler.transform(data.features),
          stratifiedFolds(data.labels, data.classCount(), folds, seed)};
}

}  // namespace

const char* toString(CvMetric m) noexcept {
  return m == CvMetric::Accuracy ? "accuracy" : "balanced_accuracy";
}

std::vector<double> Log2Axis::values() const {
  std::vector<double> v;
  if (!(step > 0) || !std::isfinite(begin) || !std::isfinite(end)) return v;
  for (double e = begin; e <= end + 1e-9 && v.size() < 10000; e += step) v.push_back(std::exp2(e));
  return v;
}

const ParamTable<Log2Axis>& Log2Axis::table() {
  static const ParamTable<Log2Axis> t =
      ParamTable<Log2Axis>()
          .real("begin", &Log2Axis::begin, Bounds::between(-100, 100), "first exponent")
          .real("end", &Log2Axis::end, Bounds::between(-100, 100), "last exponent (>= begin)")
          .real("step", &Log2Axis::step, Bounds::above(0), "exponent step")
          .rule("end", [](const Log2Axis& a) { return a.end >= a.begin; }, "must be >= begin");
  return t;
}

const ParamTable<GridSearchParams>& GridSearchParams::table() {
  using P = GridSearchParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .nested("log2C", &P::log2C, Log2Axis::table())
          .nested("log2Gamma", &P::log2Gamma, Log2Axis::table())
          .integer("folds", &P::folds, Bounds::atLeast(2), "cross-validation folds")
          .integer("seed", &P::seed, Bounds::any(), "fold assignment seed")
          .choice("metric", &P::metric,
                  {{"accuracy", CvMetric::Accuracy}, {"balanced_accuracy", CvMetric::BalancedAccuracy}},
                  "cross-validation score")
          .flag("parallel", &P::parallel, "evaluate grid points in parallel (same result)");
  return t;
}

void GridSearchParams::validate() const { table().validate(*this, "gridSearch"); }

std::vector<int> stratifiedFolds(const std::vector<int>& labels, int classCount, int folds,
                                 std::uint64_t seed) {
  if (folds < 2 || static_cast<std::size_t>(folds) > labels.size())
    throw Error("gridSearch.folds", "must be in [2, N] (N = " + std::to_string(labels.size()) + ")");
  std::mt19937_64 rng(seed);
  std::vector<int> fold(labels.size(), 0);
  int next = 0;  // continue dealing where the previous class stopped, to balance fold sizes
  for (int k = 0; k < classCount; ++k) {
    std::vector<int> rows;
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i] == k) rows.push_back(static_cast<int>(i));
    for (std::size_t i = rows.size(); i > 1; --i) {  // Fisher-Yates, portable (no std::shuffle)
      const auto j = static_cast<std::size_t>(rng() % i);
      std::swap(rows[i - 1], rows[j]);
    }
    for (int r : rows) {
      fold[static_cast<std::size_t>(r)] = next;
      next = (next + 1) % folds;
    }
  }
  return fold;
}

double crossValidate(const TrainingSet& data, const SvmParams& params, int folds, std::uint64_t seed,
                     CvMetric metric) {
  params.validate(data.classCount());
  const Prepared prep = prepare(data, params, folds, seed);
  return crossValidateScaled(prep.scaled, data.labels, data.classCount(), prep.fold, folds, params,
                             metric);
}

GridSearchResult gridSearchSvm(const TrainingSet& data, const SvmParams& base,
                               const GridSearchParams& params) {
  params.validate();
  base.validate(data.classCount());
  const Prepared prep = prepare(data, base, params.folds, params.seed);
  const std::vector<double> cs = params.log2C.values();
  const std::vector<double> gammas =
      base.kernel == SvmKernel::Linear ? std::vector<double>{0.0} : params.log2Gamma.values();
  GridSearchResult result;
  result.grid.resize(cs.size() * gammas.size());
  for (std::size_t i = 0; i < cs.size(); ++i)
    for (std::size_t j = 0; j < gammas.size(); ++j)
      result.grid[i * gammas.size() + j] = GridPoint{cs[i], gammas[j], 0.0};
  auto evaluate = [&](std::size_t idx) {
    SvmParams p = base;
    p.C = result.grid[idx].C;
    if (base.kernel == SvmKernel::Rbf) p.gamma = result.grid[idx].gamma;
    p.probability = false;  // the search scores labels; calibration is not part of it
    result.grid[idx].score = crossValidateScaled(prep.scaled, data.labels, data.classCount(),
                                                 prep.fold, params.folds, p, params.metric);
  };
  if (params.parallel)
    tbb::parallel_for(std::size_t{0}, result.grid.size(), evaluate);
  else
    for (std::size_t idx = 0; idx < result.grid.size(); ++idx) evaluate(idx);
  // C-major order with ascending C and gamma: the first strict maximum is the smallest C, then
  // the smallest gamma among ties.
  std::size_t best = 0;
  for (std::size_t idx = 1; idx < result.grid.size(); ++idx)
    if (result.grid[idx].score > result.grid[best].score) best = idx;
  result.bestC = result.grid[best].C;
  result.bestGamma = result.grid[best].gamma;
  result.bestScore = result.grid[best].score;
  return result;
}

nlohmann::json GridSearchResult::toJson() const {
  nlohmann::json g = nlohmann::json::array();
  for (const auto& p : grid) g.push_back({{"C", p.C}, {"gamma", p.gamma}, {"score", p.score}});
  return {{"best", {{"C", bestC}, {"gamma", bestGamma}, {"score", bestScore}}}, {"grid", g}};
}

}  // namespace sylva::ml
