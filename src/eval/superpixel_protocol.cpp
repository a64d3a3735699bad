// Per-superpixel scoring and the Table 6.1 layout (eval/superpixel_protocol.hpp).
#include "sylva/eval/superpixel_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sylva/core/error.hpp"
#include "metrics_detail.hpp"

namespace sylva::eval {
namespace {

using nlohmann::json;

// The five groups of Table 6.1, in its column order.
constexpr const char* kTableGroups[] = {"good", "under-exposure", "over-exposure", "shining", "shadow"};

void checkMask(const cv::Mat& m, const cv::Mat& labels, const char* what) {
  if (m.type() != CV_8UC1) throw Error(what, "expected an 8-bit single-channel mask");
  if (m.size() != labels.size())
    throw Error(what, "size " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                          " differs from the superpixels' " + std::to_string(labels.cols) + "x" +
                          std::to_string(labels.rows));
}

struct Rates {
  std::uint64_t positives, negatives;
  double tpr, fnr, fpr, tnr;
};
Rates rates(const BinaryConfusion& c) {
  const std::uint64_t p = c.tp + c.fn, n = c.fp + c.tn;
  return {p, n, detail::ratioOrNaN(c.tp, p), detail::ratioOrNaN(c.fn, p), detail::ratioOrNaN(c.fp, n), detail::ratioOrNaN(c.tn, n)};
}

BinaryConfusion pooledFor(const VegetationReport& r, const std::string& group) {
  return group == "all" ? r.pooled() : r.group(group).pooled();
}

}  // namespace

std::string_view protocolName(Protocol p) noexcept { return p == Protocol::Pixel ? "pixel" : "superpixel"; }

std::optional<Protocol> parseProtocol(std::string_view name) noexcept {
  if (name == "pixel") return Protocol::Pixel;
  if (name == "superpixel") return Protocol::Superpixel;
  return std::nullopt;
}

void SuperpixelProtocolParams::validate() const {
  try {
    segmentation.validate();
  } catch (const Error& e) {
    // "segmentation.k" -> "superpixel.k": these are the protocol's superpixels.
    const std::string& s = e.subject();
    const auto dot = s.find('.');
    throw Error("superpixel." + (dot == std::string::npos ? s : s.substr(dot + 1)), e.problem());
  }
}

json toJson(const SuperpixelProtocolParams& p) {
  return {{"algorithm", "felzenszwalb-huttenlocher"},
          {"sigma", p.segmentation.sigma},
          {"k", p.segmentation.k},
          {"min_size", p.segmentation.minSize},
          {"connectivity", p.segmentation.connectivity},
          {"values", "8-bit digital numbers (value * 255 / sourceMax)"},
          {"bands", "red, green, blue when present, else every band"},
          {"majority", "truth: > half vegetation = positive, < half = negative, exactly half = excluded; "
                       "prediction: > half = positive, else negative"}};
}

Segmentation evaluationSuperpixels(const MultispectralImage& image, const SuperpixelProtocolParams& p) {
  p.validate();
  std::vector<Band> bands;
  if (image.hasRgb())
    bands = {Band::Red, Band::Green, Band::Blue};
  else
    bands = image.bands();
  if (bands.empty()) throw Error("image", "has no bands to segment");
  std::vector<cv::Mat> planes;
  for (Band b : bands) {
    cv::Mat dn;
    image.band(b).convertTo(dn, CV_32F, 255.0 / image.sourceMax());
    planes.push_back(dn);
  }
  cv::Mat stacked;
  cv::merge(planes, stacked);
  return segmentation::segmentImage(stacked, p.segmentation, image.validMask());
}

SuperpixelTruth::SuperpixelTruth(const cv::Mat& labels, int regionCount, const cv::Mat& truth,
                                 const cv::Mat& valid)
    : labels_(labels), valid_(valid) {
  if (labels.type() != CV_32SC1) throw Error("superpixels", "expected CV_32SC1 labels");
  checkMask(truth, labels, "truth");
  if (!valid.empty()) checkMask(valid, labels, "valid");
  if (regionCount <= 0) {
    double maxLabel = -1;
    if (!labels.empty()) cv::minMaxLoc(labels, nullptr, &maxLabel);
    regionCount = static_cast<int>(maxLabel) + 1;
  }
  const auto n = static_cast<std::size_t>(std::max(regionCount, 0));
  counted_.assign(n, 0);
  std::vector<int> veg(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(y);
    const std::uint8_t* v = valid.empty() ? nullptr : valid.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] < 0 || (v && !v[x])) continue;
      if (l[x] >= regionCount)
        throw Error("superpixels", "label " + std::to_string(l[x]) + " outside [0, " + std::to_string(regionCount) + ")");
      ++counted_[static_cast<std::size_t>(l[x])];
      veg[static_cast<std::size_t>(l[x])] += t[x] != 0;
    }
  }
  truth_.assign(n, -1);
  for (std::size_t s = 0; s < n; ++s) {
    if (counted_[s] == 0) {
      ++empty_;
    } else if (2 * veg[s] > counted_[s]) {
      truth_[s] = 1;
      ++positives_;
    } else if (2 * veg[s] < counted_[s]) {
      truth_[s] = 0;
      ++negatives_;
    } else {
      ++ties_;
    }
  }
}

SuperpixelTruth::Score SuperpixelTruth::score(const cv::Mat& predicted) const {
  checkMask(predicted, labels_, "mask");
  std::vector<int> veg(truth_.size(), 0);
  for (int y = 0; y < labels_.rows; ++y) {
    const int* l = labels_.ptr<int>(y);
    const std::uint8_t* m = predicted.ptr<std::uint8_t>(y);
    const std::uint8_t* v = valid_.empty() ? nullptr : valid_.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels_.cols; ++x)
      if (l[x] >= 0 && (!v || v[x])) veg[static_cast<std::size_t>(l[x])] += m[x] != 0;
  }
  Score out;
  for (std::size_t s = 0; s < truth_.size(); ++s) {
    if (truth_[s] < 0) continue;
    const bool pred = 2 * veg[s] > counted_[s];
    out.predictionTies += 2 * veg[s] == counted_[s];
    if (truth_[s] == 1)
      ++(pred ? out.confusion.tp : out.confusion.fn);
    else
      ++(pred ? out.confusion.fp : out.confusion.tn);
  }
  return out;
}

std::vector<std::string> tableGroups(const std::vector<MethodReport>& methods) {
  std::vector<std::string> seen;
  for (const MethodReport& m : methods)
    for (const std::string& g : m.report.groups())
      if (std::find(seen.begin(), seen.end(), g) == seen.end()) seen.push_back(g);
  std::vector<std::string> out;
  for (const char* g : kTableGroups)
    if (std::find(seen.begin(), seen.end(), g) != seen.end()) out.emplace_back(g);
  for (const std::string& g : seen)
    if (std::find(out.begin(), out.end(), g) == out.end()) out.push_back(g);
  out.emplace_back("all");
  return out;
}

json lightingTableJson(const std::vector<MethodReport>& methods) {
  const std::vector<std::string> groups = tableGroups(methods);
  json ms = json::array();
  for (const MethodReport& m : methods) {
    json cells = json::object();
    for (const std::string& g : groups) {
      const Rates r = rates(pooledFor(m.report, g));
      cells[g] = {{"positives", r.positives}, {"negatives", r.negatives}, {"tpr", detail::finiteOrNull(r.tpr)},
                  {"fnr", detail::finiteOrNull(r.fnr)},     {"fpr", detail::finiteOrNull(r.fpr)},      {"tnr", detail::finiteOrNull(r.tnr)}};
    }
    ms.push_back({{"name", m.name}, {"cells", std::move(cells)}});
  }
  return {{"groups", groups}, {"methods", std::move(ms)}};
}

std::string formatLightingTable(const std::vector<MethodReport>& methods, const std::string& unit) {
  const std::vector<std::string> groups = tableGroups(methods);
  constexpr std::size_t kCell = 8;
  std::size_t labelWidth = 10;
  for (const MethodReport& m : methods) labelWidth = std::max(labelWidth, m.name.size());
  const std::size_t groupWidth = std::max<std::size_t>(2 * kCell + 1, 15);
  auto pad = [](std::string s, std::size_t w, bool right) {
    const std::string fill(w > s.size() ? w - s.size() : 0, ' ');
    return right ? fill + s : s + fill;
  };
  auto pct = [](double v) {
    if (!std::isfinite(v)) return std::string("-");
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.2f", 100.0 * v);
    return std::string(buf);
  };

  std::string out = "Confusion per lighting group (" + unit +
                    "; rows = truth, columns = predicted, % of the row)\n";
  std::string h1 = pad("", labelWidth, false), h2 = pad("truth", labelWidth, false);
  for (const std::string& g : groups) {
    h1 += "  " + pad(g.size() > groupWidth ? g.substr(0, groupWidth) : g, groupWidth, false);
    h2 += "  " + pad("Pos(%)", kCell, true) + " " + pad("Neg(%)", kCell, true);
  }
  const std::string rule(h2.size(), '-');
  out += h1 + "\n" + h2 + "\n" + rule + "\n";
  for (const MethodReport& m : methods) {
    out += m.name + "\n";
    std::string pos = pad("  Pos", labelWidth, false), neg = pad("  Neg", labelWidth, false);
    for (const std::string& g : groups) {
      const Rates r = rates(pooledFor(m.report, g));
      pos += "  " + pad(pct(r.tpr), kCell, true) + " " + pad(pct(r.fnr), kCell, true);
      neg += "  " + pad(pct(r.fpr), kCell, true) + " " + pad(pct(r.tnr), kCell, true);
    }
    out += pos + "\n" + neg + "\n";
  }
  out += rule + "\n";
  // Sample counts (the same for every method under the superpixel protocol; per method otherwise
  // only when items failed for some methods).
  if (!methods.empty()) {
    std::string n = pad("n pos/neg", labelWidth, false);
    for (const std::string& g : groups) {
      const Rates r = rates(pooledFor(methods.front().report, g));
      n += "  " + pad(std::to_string(r.positives) + "/" + std::to_string(r.negatives), groupWidth, true);
    }
    out += n + "\n";
    std::string items = pad("images", labelWidth, false);
    for (const std::string& g : groups) {
      const std::size_t count =
          g == "all" ? methods.front().report.items().size() : methods.front().report.group(g).items().size();
      items += "  " + pad(std::to_string(count), groupWidth, true);
    }
    out += items + "\n";
  }
  return out;
}

}  // namespace sylva::eval
