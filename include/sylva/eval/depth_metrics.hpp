// Disparity quality against ground truth: Middlebury-style bad-pixel rates with holes counted as
// bad, mean absolute error, coverage, and the dissertation's facet measure (§2.5.1.4, Table 2.3:
// the share of superpixels whose corrected depth is the true depth).
//
// Contract
// - pred, truth: CV_32FC1 disparity in pixels of one size; NaN (or non-finite, or <= 0) = unknown.
//   Evaluated pixels: truth known (and, when `evaluate` is given, evaluate != 0).
// - bad1 / bad2: share of evaluated pixels where pred is unknown (a hole: the Middlebury
//   convention for incomplete maps) or |pred - truth| > 1 / 2 px.
// - bad1_nonocc: the same as bad1 over evaluated pixels with nonOccluded != 0; NaN without a mask.
// - mae: mean |pred - truth| over evaluated pixels where pred is known (holes are excluded here:
//   they are counted by coverage and the bad rates), px.
// - coverage: share of evaluated pixels where pred is known.
// - facets_within_tolerance: over facets (superpixels of the left image) with at least
//   facetMinTruthPixels evaluated pixels, the share whose median |pred - truth| (holes count as
//   infinitely wrong) is <= facetTolerance (1 px): a facet is "true depth" when at least half of
//   it is within a pixel of the truth. NaN without facets. The text does not state its criterion;
//   this is ours (docs/methods.md).
// - Shares are fractions in [0, 1]; NaN when their denominator is 0. JSON writes NaN as null.
// - Errors: sylva::Error("prediction" / "truth" / "mask", ...) for wrong types or sizes.
#pragma once

#include <opencv2/core.hpp>

#include <nlohmann/json.hpp>

#include "sylva/core/segmentation.hpp"

namespace sylva::eval {

struct DepthEvalParams {
  double facetTolerance = 1.0;   // px
  int facetMinTruthPixels = 20;
};

struct DepthMetrics {
  double bad1 = NAN, bad2 = NAN, bad1NonOcc = NAN, mae = NAN, facetsWithinTolerance = NAN, coverage = NAN;
  long evaluatedPixels = 0, nonOccludedPixels = 0;
  int facetsEvaluated = 0;
};

DepthMetrics evaluateDisparity(const cv::Mat& pred, const cv::Mat& truth, const cv::Mat& nonOccluded = {},
                               const Segmentation* facets = nullptr, const DepthEvalParams& params = {},
                               const cv::Mat& evaluate = {});

// {"bad1", "bad2", "bad1_nonocc", "mae", "facets_within_tolerance", "coverage"} plus the counts
// {"evaluated_pixels", "nonocc_pixels", "facets_evaluated"}.
nlohmann::json toJson(const DepthMetrics& m);

}  // namespace sylva::eval
