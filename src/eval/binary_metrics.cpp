#include "sylva/eval/binary_metrics.hpp"

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "metrics_detail.hpp"

namespace sylva::eval {
namespace {

std::string describe(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " with " +
         std::to_string(m.channels()) + " channel(s), depth " + std::to_string(m.depth());
}

void requireMask(const cv::Mat& m, const char* what, cv::Size size) {
  if (m.type() != CV_8UC1)
    throw Error(what, "expected an 8-bit single-channel mask, got " + describe(m));
  if (m.size() != size)
    throw Error(what, "size " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                          " differs from the prediction's " + std::to_string(size.width) + "x" +
                          std::to_string(size.height));
}

}  // namespace

double BinaryConfusion::iou() const noexcept { return detail::ratioOrNaN(tp, tp + fp + fn); }
double BinaryConfusion::precision() const noexcept { return detail::ratioOrNaN(tp, tp + fp); }
double BinaryConfusion::recall() const noexcept { return detail::ratioOrNaN(tp, tp + fn); }
double BinaryConfusion::f1() const noexcept { return detail::ratioOrNaN(2 * tp, 2 * tp + fp + fn); }
double BinaryConfusion::accuracy() const noexcept { return detail::ratioOrNaN(tp + tn, total()); }
double BinaryConfusion::tnr() const noexcept { return detail::ratioOrNaN(tn, tn + fp); }

BinaryConfusion& BinaryConfusion::operator+=(const BinaryConfusion& other) noexcept {
  tp += other.tp;
  fp += other.fp;
  fn += other.fn;
  tn += other.tn;
  return *this;
}

BinaryConfusion comparePixels(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& valid) {
  if (predicted.type() != CV_8UC1)
    throw Error("prediction", "expected an 8-bit single-channel mask, got " + describe(predicted));
  requireMask(truth, "truth", predicted.size());
  if (!valid.empty()) requireMask(valid, "valid mask", predicted.size());

  // Per-row counts of the four cells; the outcome index (2 * pred + truth) avoids branches.
  BinaryConfusion c;
  for (int y = 0; y < predicted.rows; ++y) {
    const std::uint8_t* p = predicted.ptr<std::uint8_t>(y);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(y);
    const std::uint8_t* v = valid.empty() ? nullptr : valid.ptr<std::uint8_t>(y);
    std::uint64_t cell[4] = {0, 0, 0, 0};  // tn, fn, fp, tp
    if (v) {
      for (int x = 0; x < predicted.cols; ++x)
        if (v[x]) ++cell[(p[x] != 0) * 2 + (t[x] != 0)];
    } else {
      for (int x = 0; x < predicted.cols; ++x) ++cell[(p[x] != 0) * 2 + (t[x] != 0)];
    }
    c.tn += cell[0];
    c.fn += cell[1];
    c.fp += cell[2];
    c.tp += cell[3];
  }
  return c;
}

nlohmann::json toJson(const BinaryConfusion& c) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return nlohmann::json{{"tp", c.tp},
                        {"fp", c.fp},
                        {"fn", c.fn},
                        {"tn", c.tn},
                        {"iou", num(c.iou())},
                        {"precision", num(c.precision())},
                        {"recall", num(c.recall())},
                        {"f1", num(c.f1())},
                        {"accuracy", num(c.accuracy())},
                        {"tnr", num(c.tnr())}};
}

}  // namespace sylva::eval
