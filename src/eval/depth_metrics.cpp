// Disparity metrics (contract in the header).
#include "sylva/eval/depth_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"

namespace sylva::eval {
namespace {

bool hasDisparityValue(float d) noexcept { return std::isfinite(d) && d > 0.0f; }

void checkDepthInput(const cv::Mat& m, const cv::Mat& truth, int type, const char* subject) {
  if (m.type() != type) throw Error(subject, type == CV_32FC1 ? "expected CV_32FC1 disparity" : "expected an 8-bit mask");
  if (m.size() != truth.size())
    throw Error(subject, "size " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + " differs from the truth's " +
                             std::to_string(truth.cols) + "x" + std::to_string(truth.rows));
}

double depthShare(long num, long den) { return den > 0 ? double(num) / double(den) : std::numeric_limits<double>::quiet_NaN(); }

nlohmann::json depthJsonNumber(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

DepthMetrics evaluateDisparity(const cv::Mat& pred, const cv::Mat& truth, const cv::Mat& nonOccluded,
                               const Segmentation* facets, const DepthEvalParams& params, const cv::Mat& evaluate) {
  if (truth.type() != CV_32FC1) throw Error("truth", "expected CV_32FC1 disparity");
  checkDepthInput(pred, truth, CV_32FC1, "prediction");
  if (!nonOccluded.empty()) checkDepthInput(nonOccluded, truth, CV_8UC1, "mask");
  if (!evaluate.empty()) checkDepthInput(evaluate, truth, CV_8UC1, "mask");
  if (facets && facets->labels.size() != truth.size()) throw Error("facets", "label image size differs from the truth's");
  DepthMetrics m;
  long evaluated = 0, bad1 = 0, bad2 = 0, covered = 0, nonocc = 0, badNonocc = 0;
  double absSum = 0;
  const int facetCount = facets ? facets->count : 0;
  std::vector<std::vector<float>> facetErr(static_cast<std::size_t>(facetCount));
  const float inf = std::numeric_limits<float>::infinity();
  for (int y = 0; y < truth.rows; ++y) {
    const float* t = truth.ptr<float>(y);
    const float* p = pred.ptr<float>(y);
    const std::uint8_t* no = nonOccluded.empty() ? nullptr : nonOccluded.ptr<std::uint8_t>(y);
    const std::uint8_t* ev = evaluate.empty() ? nullptr : evaluate.ptr<std::uint8_t>(y);
    const int* lab = facets ? facets->labels.ptr<int>(y) : nullptr;
    for (int x = 0; x < truth.cols; ++x) {
      if (!hasDisparityValue(t[x]) || (ev && !ev[x])) continue;
      ++evaluated;
      const bool has = hasDisparityValue(p[x]);
      const float err = has ? std::abs(p[x] - t[x]) : inf;
      if (has) {
        ++covered;
        absSum += err;
      }
      bad1 += err > 1.0f;
      bad2 += err > 2.0f;
      if (no && no[x]) {
        ++nonocc;
        badNonocc += err > 1.0f;
      }
      if (lab && lab[x] >= 0 && lab[x] < facetCount) facetErr[static_cast<std::size_t>(lab[x])].push_back(err);
    }
  }
  m.evaluatedPixels = evaluated;
  m.nonOccludedPixels = nonocc;
  m.bad1 = depthShare(bad1, evaluated);
  m.bad2 = depthShare(bad2, evaluated);
  m.coverage = depthShare(covered, evaluated);
  m.mae = covered ? absSum / double(covered) : std::numeric_limits<double>::quiet_NaN();
  if (!nonOccluded.empty()) m.bad1NonOcc = depthShare(badNonocc, nonocc);
  if (facets) {
    long good = 0;
    for (auto& e : facetErr) {
      if (static_cast<int>(e.size()) < params.facetMinTruthPixels) continue;
      ++m.facetsEvaluated;
      // The lower median: at least half of the facet's pixels are within the tolerance.
      const auto mid = e.begin() + static_cast<std::ptrdiff_t>((e.size() - 1) / 2);
      std::nth_element(e.begin(), mid, e.end());
      good += *mid <= params.facetTolerance;
    }
    m.facetsWithinTolerance = depthShare(good, m.facetsEvaluated);
  }
  return m;
}

nlohmann::json toJson(const DepthMetrics& m) {
  return {{"bad1", depthJsonNumber(m.bad1)},
          {"bad2", depthJsonNumber(m.bad2)},
          {"bad1_nonocc", depthJsonNumber(m.bad1NonOcc)},
          {"mae", depthJsonNumber(m.mae)},
          {"facets_within_tolerance", depthJsonNumber(m.facetsWithinTolerance)},
          {"coverage", depthJsonNumber(m.coverage)},
          {"evaluated_pixels", m.evaluatedPixels},
          {"nonocc_pixels", m.nonOccludedPixels},
          {"facets_evaluated", m.facetsEvaluated}};
}

}  // namespace sylva::eval
