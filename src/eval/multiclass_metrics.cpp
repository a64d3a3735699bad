#include "sylva/eval/multiclass_metrics.hpp"

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "metrics_detail.hpp"

namespace sylva::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

MulticlassConfusion::MulticlassConfusion(std::vector<std::string> classNames)
    : names_(std::move(classNames)) {
  if (names_.empty()) throw Error("classes", "need at least one class");
  counts_.assign(names_.size() * names_.size(), 0);
}

void MulticlassConfusion::add(int truth, int predicted, std::uint64_t count) noexcept {
  const int K = classCount();
  if (truth < 0 || truth >= K || predicted < 0 || predicted >= K) {
    ignored_ += count;
    return;
  }
  counts_[static_cast<std::size_t>(truth) * names_.size() + static_cast<std::size_t>(predicted)] += count;
  total_ += count;
}

void MulticlassConfusion::add(const std::vector<int>& truth, const std::vector<int>& predicted) {
  if (truth.size() != predicted.size())
    throw Error("labels", "truth has " + std::to_string(truth.size()) + " labels, prediction " +
                              std::to_string(predicted.size()));
  for (std::size_t i = 0; i < truth.size(); ++i) add(truth[i], predicted[i]);
}

MulticlassConfusion& MulticlassConfusion::operator+=(const MulticlassConfusion& other) {
  if (other.names_ != names_) throw Error("classes", "cannot add confusions over different classes");
  for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
  total_ += other.total_;
  ignored_ += other.ignored_;
  return *this;
}

std::uint64_t MulticlassConfusion::count(int truth, int predicted) const {
  if (truth < 0 || truth >= classCount() || predicted < 0 || predicted >= classCount())
    throw Error("classes", "class index out of range");
  return counts_[static_cast<std::size_t>(truth) * names_.size() + static_cast<std::size_t>(predicted)];
}

std::uint64_t MulticlassConfusion::truthCount(int k) const {
  std::uint64_t s = 0;
  for (int p = 0; p < classCount(); ++p) s += count(k, p);
  return s;
}

std::uint64_t MulticlassConfusion::predictedCount(int k) const {
  std::uint64_t s = 0;
  for (int t = 0; t < classCount(); ++t) s += count(t, k);
  return s;
}

double MulticlassConfusion::precision(int k) const { return detail::ratioOrNaN(count(k, k), predictedCount(k)); }
double MulticlassConfusion::recall(int k) const { return detail::ratioOrNaN(count(k, k), truthCount(k)); }
double MulticlassConfusion::iou(int k) const {
  return detail::ratioOrNaN(count(k, k), truthCount(k) + predictedCount(k) - count(k, k));
}

double MulticlassConfusion::overallAccuracy() const noexcept {
  std::uint64_t trace = 0;
  for (std::size_t k = 0; k < names_.size(); ++k) trace += counts_[k * names_.size() + k];
  return detail::ratioOrNaN(trace, total_);
}

double MulticlassConfusion::balancedAccuracy() const noexcept {
  double sum = 0;
  int present = 0;
  for (int k = 0; k < classCount(); ++k)
    if (truthCount(k) > 0) {
      sum += recall(k);
      ++present;
    }
  return present == 0 ? kNaN : sum / present;
}

nlohmann::json MulticlassConfusion::toJson() const {
  nlohmann::json rows = nlohmann::json::array(), perClass = nlohmann::json::array();
  for (int t = 0; t < classCount(); ++t) {
    nlohmann::json row = nlohmann::json::array();
    for (int p = 0; p < classCount(); ++p) row.push_back(count(t, p));
    rows.push_back(row);
    perClass.push_back({{"name", names_[static_cast<std::size_t>(t)]},
                        {"precision", detail::finiteOrNull(precision(t))},
                        {"recall", detail::finiteOrNull(recall(t))},
                        {"iou", detail::finiteOrNull(iou(t))},
                        {"support", truthCount(t)}});
  }
  return {{"confusion", rows},
          {"classes", names_},
          {"per_class", perClass},
          {"overall_accuracy", detail::finiteOrNull(overallAccuracy())},
          {"balanced_accuracy", detail::finiteOrNull(balancedAccuracy())},
          {"ignored", ignored_}};
}

}  // namespace sylva::eval
