// Learning the spreading detector's parameters from labelled images (core/labelled_image.hpp):
// the weights w1, w2 of eq. 6.17 and the thresholds of steps 1 and 5. The learners take samples
// (or a loader), never files: the CLI turns a dataset into samples with io::labelledImages.
// Every sample needs a truth mask (CV_8UC1 of its image's size, non-zero = vegetation), else
// sylva::Error(sample id, ...). The weight learner loads samples in order, one at a time; the
// threshold learner loads them from parallel workers (one sample per thread in memory).
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <utility>
#include <vector>

#include "sylva/core/labelled_image.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::vegetation {

// ---- learning w1, w2 (§6.4: "If j belongs to sVeg, we certainly have D_ij <= D_ip; this
// constraint is used to optimize w1 and w2") ---------------------------------------------------
struct WeightLearningOptions {
  double step = 0.01;  // grid over w1 in [0, 1]
};
struct WeightLearningResult {
  double w1 = 0.5, w2 = 0.5;
  double score = 0;          // balanced share of satisfied constraints at the optimum
  std::size_t positives = 0; // (p, i, j) triples with j vegetation
  std::size_t negatives = 0; // triples with j not vegetation
  std::vector<std::pair<double, double>> curve;  // (w1, score)
};
// Triples (p, i, j) on the spreading graph of each item: p, i adjacent truth-vegetation nodes
// (majority label), j a neighbour of i. Vegetation j must satisfy D_ij <= D_ip, non-vegetation j
// must violate it; w1 maximises the balanced share of satisfied constraints (ties: smallest w1).
WeightLearningResult learnSpreadingWeights(const LabelledImages& samples,
                                           const SpreadingParams& params,
                                           const WeightLearningOptions& options = {});

// ---- learning the thresholds τ_up, τ_low, η_up, η_low (and whether MNDVI helps) -------------------
// Not in §6.4 (which gives fixed values fitted to the MultiCam). A grid search on a training set:
// steps 1–2 run once per item (prepare()), then steps 3–7 (spread()) for every candidate, scored
// against the item's truth mask. Candidates: every (τ_up, τ_low) with τ_low < τ_up, each once with
// useMndvi = false and, when tryMndvi, with every (η_up, η_low), η_low < η_up. The best candidate
// maximises the criterion; ties go to the earlier candidate in this order: useMndvi = false first,
// then τ_up, τ_low, η_up, η_low in the order the grid lists them. Other parameters (w1, w2, c,
// superpixels, ...) are the ones passed in. Results are identical for any thread count (items run
// in parallel into their own slots, sums in item order).
// RGB-only items (prepare() without NIR: seeds from the RGB index): the τ grid is the grid of the
// RGB index thresholds (rgbTauUp, rgbTauLow with rgbThreshold = Fixed; pass a grid in the index's
// units, e.g. ExG in [-1, 2]); MNDVI candidates are an error (Error(item, ...): no NIR), so set
// tryMndvi = false. A training set must be all RGB-only or all red + NIR (else Error(item, ...)).
enum class ThresholdCriterion {
  MeanIou,     // mean over items of the pixel IoU (items whose truth and prediction are both empty skipped)
  BalancedRate // (TP rate + TN rate) / 2 of the pixels pooled over all items
};
struct ThresholdLearningOptions {
  std::vector<double> tauUp{0.3, 0.35, 0.4, 0.429, 0.5, 0.6};
  std::vector<double> tauLow{0.0, 0.05, 0.1, 0.15, 0.2, 0.231, 0.25, 0.3, 0.35};
  std::vector<double> etaUp{0.92, 0.94, 0.95, 0.961};
  std::vector<double> etaLow{0.85, 0.9, 0.92, 0.956};
  bool tryMndvi = true;
  ThresholdCriterion criterion = ThresholdCriterion::MeanIou;
};
struct ThresholdCandidate {
  double tauUp = 0, tauLow = 0, etaUp = 0, etaLow = 0;
  bool useMndvi = false;
  double meanIou = 0;     // mean pixel IoU over the items
  double tpRate = 0, tnRate = 0;  // pooled pixels
  double score = 0;       // the criterion
};
struct ThresholdLearningResult {
  ThresholdCandidate best;
  bool rgbOnly = false;  // the items were RGB-only: best.tauUp / tauLow are rgbTauUp / rgbTauLow
  std::vector<ThresholdCandidate> candidates;  // every candidate, in grid order
  std::vector<Lighting> lighting;              // the lighting check of each item (prepare())
};
// Writes a candidate's thresholds into params: rgbTauUp / rgbTauLow with rgbThreshold = Fixed for
// RGB-only data, else tauUp / tauLow; useMndvi, and etaUp / etaLow when it uses MNDVI.
void applyThresholds(SpreadingParams& params, const ThresholdCandidate& candidate, bool rgbOnly);
// Throws sylva::Error("dataset", ...) without items / truth, Error("tauUp" | ..., ...) for an
// empty grid or one with no valid pair.
ThresholdLearningResult learnSpreadingThresholds(const LabelledImages& samples,
                                                 const SpreadingParams& params,
                                                 const ThresholdLearningOptions& options = {});
// The same on inputs prepared by SpreadingDetector::prepare() (seedIndex2 = MNDVI must be present
// when options.tryMndvi) and truth masks (CV_8UC1, non-zero = vegetation) of the same sizes.
ThresholdLearningResult learnSpreadingThresholds(const std::vector<SpreadingInputs>& inputs,
                                                 const std::vector<cv::Mat>& truths,
                                                 const SpreadingParams& params,
                                                 const ThresholdLearningOptions& options = {});

}  // namespace sylva::vegetation
