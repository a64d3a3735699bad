#include "sylva/eval/vegetation_report.hpp"
#include "metrics_detail.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>

namespace sylva::eval {
namespace {

using Metric = double (BinaryConfusion::*)() const noexcept;
struct MetricDef {
  const char* key;
  const char* header;
  Metric get;
  double MeanMetrics::*mean;
};
constexpr MetricDef kMetrics[] = {
    {"iou", "IoU", &BinaryConfusion::iou, &MeanMetrics::iou},
    {"precision", "prec", &BinaryConfusion::precision, &MeanMetrics::precision},
    {"recall", "recall", &BinaryConfusion::recall, &MeanMetrics::recall},
    {"f1", "F1", &BinaryConfusion::f1, &MeanMetrics::f1},
    {"accuracy", "acc", &BinaryConfusion::accuracy, &MeanMetrics::accuracy},
    {"tnr", "TNR", &BinaryConfusion::tnr, &MeanMetrics::tnr},
};


nlohmann::json meanJson(const MeanMetrics& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const MetricDef& d : kMetrics) j[d.key] = detail::finiteOrNull(m.*d.mean);
  return j;
}

std::string cell(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  return buf;
}

}  // namespace

void VegetationReport::add(ItemResult item) { items_.push_back(std::move(item)); }

BinaryConfusion VegetationReport::pooled() const {
  BinaryConfusion sum;
  for (const ItemResult& it : items_) sum += it.confusion;
  return sum;
}

MeanMetrics VegetationReport::mean() const {
  MeanMetrics m{};
  m.count = items_.size();
  for (const MetricDef& d : kMetrics) {
    double sum = 0;
    std::size_t n = 0;
    for (const ItemResult& it : items_) {
      const double v = (it.confusion.*d.get)();
      if (std::isfinite(v)) {
        sum += v;
        ++n;
      }
    }
    m.*d.mean = n ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
  }
  return m;
}

std::vector<std::string> VegetationReport::groups() const {
  std::vector<std::string> names;
  for (const ItemResult& it : items_)
    if (!it.group.empty() && std::find(names.begin(), names.end(), it.group) == names.end())
      names.push_back(it.group);
  return names;
}

VegetationReport VegetationReport::group(const std::string& name) const {
  VegetationReport r;
  for (const ItemResult& it : items_)
    if (it.group == name) r.add(it);
  return r;
}

nlohmann::json VegetationReport::toJson() const {
  nlohmann::json perItem = nlohmann::json::array();
  for (const ItemResult& it : items_) {
    nlohmann::json j = {{"id", it.id}, {"group", it.group}};
    j.update(eval::toJson(it.confusion));
    perItem.push_back(std::move(j));
  }
  nlohmann::json perGroup = nlohmann::json::object();
  for (const std::string& g : groups()) {
    const VegetationReport sub = group(g);
    perGroup[g] = {{"pooled", eval::toJson(sub.pooled())},
                   {"mean", meanJson(sub.mean())},
                   {"count", sub.items().size()}};
  }
  return {{"metrics",
           {{"pooled", eval::toJson(pooled())},
            {"mean", meanJson(mean())},
            {"per_item", std::move(perItem)},
            {"per_group", std::move(perGroup)}}},
          {"count", items_.size()}};
}

std::string VegetationReport::formatTable(bool perItem) const {
  struct Row {
    std::string label;
    std::string group;
    std::vector<double> values;  // one per kMetrics entry
  };
  std::vector<Row> rows;
  auto fromConfusion = [](std::string label, std::string group, const BinaryConfusion& c) {
    std::vector<double> v;
    for (const MetricDef& d : kMetrics) v.push_back((c.*d.get)());
    return Row{std::move(label), std::move(group), std::move(v)};
  };
  auto fromMean = [](std::string label, std::string group, const MeanMetrics& m) {
    std::vector<double> v;
    for (const MetricDef& d : kMetrics) v.push_back(m.*d.mean);
    return Row{std::move(label), std::move(group), std::move(v)};
  };
  if (perItem)
    for (const ItemResult& it : items_) rows.push_back(fromConfusion(it.id, it.group, it.confusion));
  const std::size_t firstSummary = rows.size();
  for (const std::string& g : groups()) {
    const VegetationReport sub = group(g);
    const std::string n = " (n=" + std::to_string(sub.items().size()) + ")";
    rows.push_back(fromMean("mean" + n, g, sub.mean()));
    rows.push_back(fromConfusion("pooled" + n, g, sub.pooled()));
  }
  const std::string n = " (n=" + std::to_string(items_.size()) + ")";
  rows.push_back(fromMean("mean" + n, "all", mean()));
  rows.push_back(fromConfusion("pooled" + n, "all", pooled()));

  std::size_t labelWidth = 4, groupWidth = 5;
  for (const Row& r : rows) {
    labelWidth = std::max(labelWidth, r.label.size());
    groupWidth = std::max(groupWidth, r.group.size());
  }
  auto pad = [](const std::string& s, std::size_t w, bool right) {
    const std::string fill(w > s.size() ? w - s.size() : 0, ' ');
    return right ? fill + s : s + fill;
  };
  std::string out = pad("item", labelWidth, false) + "  " + pad("group", groupWidth, false);
  for (const MetricDef& d : kMetrics) out += "  " + pad(d.header, 6, true);
  out += "\n";
  const std::string rule(out.size() - 1, '-');
  out += rule + "\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i == firstSummary && i != 0) out += rule + "\n";
    const Row& r = rows[i];
    out += pad(r.label, labelWidth, false) + "  " + pad(r.group, groupWidth, false);
    for (double v : r.values) out += "  " + pad(cell(v), 6, true);
    out += "\n";
  }
  return out;
}

}  // namespace sylva::eval
