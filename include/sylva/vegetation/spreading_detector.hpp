// SpreadingDetector — the spreading vegetation detector of dissertation ch. 6 (§6.4, steps 1–7).
//
// Contract
// - Input: a MultispectralImage with red + nir (and optionally green, blue), or red + green + blue
//   only (RGB-only mode, seeds from an RGB index). Values in source units; everything below uses
//   normalised values (value / sourceMax) except MNDVI, which works on 8-bit digital numbers as
//   spectral/indices.hpp documents (the thresholds of §6.4 were fitted on them).
// - Exposure invariance (exposureNormalise, default on; spreading_exposure.hpp): every stage runs on
//   the frame scaled by exposureReference / (its median band mean). A frame multiplied by any gain
//   a > 0 that clips no sample therefore gives the same superpixels, texture, colour term, MNDVI,
//   lighting check and mask (up to float rounding; sensor noise and quantisation of a darkened
//   frame are of course not undone). NDVI and the RGB indices are band ratios, invariant anyway.
//   Clipped samples carry no ratio information: see spreading_exposure.hpp for the rule.
// - Steps (docs/methods.md "## vegetation — spreading detector" lists every reading we chose):
//   1. SEEDS = {NDVI >= tauUp && MNDVI >= etaUp} (RGB-only: index >= t_up); sVeg = SEEDS.
//   2. Felzenszwalb–Huttenlocher superpixels of the colour bands; unstructured-texture confidence
//      T_R per superpixel (eq. 6.15) on the Gabor bank of eq. 6.5.
//   3.–4. Vision-based spreading (VbS) over the spreading graph (nodes = superpixels by default,
//      or pixels): from every tree node i (FIFO, raster/id order, newly joined nodes appended),
//      a neighbour j outside the tree joins when D_ij <= D_ip, with
//        D_ij = w1 · T_ij + w2 · colourScale · C_ij                             (eq. 6.17)
//      T_ij = |T_R(i) − T_R(j)| (or signed, eq. 6.16 as printed), C_ij the colour distance of the
//      chromatic coordinates (eq. 6.4 over O1, O2 of eq. 6.2 for RGB); D_ip = 1/ζ for a root and
//      D_ij + c/ζ stored on j when it joins (ζ = tree size, incremented on every join).
//   5. τ = (τ + tauLow)/2, η = (η + etaLow)/2; SRbS = {NDVI >= τ && MNDVI >= η}.
//   6. sVeg += VbS ∩ SRbS (pixel sets; VbS = the pixels of the tree and joined nodes).
//   7. ratio = |added| / |VbS ∪ SRbS| (candidates outside sVeg); repeat from 3 while
//      ratio > tolerance (and at most maxIterations times).
// - Results are identical for any thread count (parallel parts write disjoint outputs; all
//   reductions and the spreading itself are serial in a fixed order). detect() is const and
//   thread-safe (per-call workspaces, no globals).
// - Complexity: O(N log maxIterations) once (each pixel's first SRbS round, by binary search over
//   the halving thresholds), then per round O(V + E) on the spreading graph plus the pixels of
//   the VbS nodes; at most maxIterations rounds.
#pragma once
#include <opencv2/core.hpp>

#include <limits>
#include <vector>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/segmentation.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/vegetation/spreading_params.hpp"

// Learning w1, w2 and the thresholds: spreading_training.hpp. The graph of steps 3–4 (for tests):
// detail/spreading_graph.hpp.

namespace sylva::vegetation {

// The stages of SpreadingResult::ms (core/stage_timings.hpp), in this order: "segmentation",
// "texture", "seeds", "vision_spreading", "spectral_spreading"; detect() sets the total to its
// wall time. Milliseconds (wall). The superpixels and the Gabor bank run as two concurrent tasks
// when OpenCV has 2+ threads, so segmentation + texture can exceed their share of the total.
inline constexpr const char* kSpreadingStages[] = {"segmentation", "texture", "seeds", "vision_spreading",
                                                   "spectral_spreading"};
// A StageTimings with the spreading stages declared (not run) in their order.
StageTimings spreadingStageTimings();

struct SpreadingResult {
  cv::Mat mask;              // CV_8UC1, 255 = vegetation (sVeg at the end)
  cv::Mat seedMask;          // CV_8UC1, step 1
  cv::Mat visionMask;        // CV_8UC1, VbS of the last iteration (tree + joined nodes)
  cv::Mat spectralMask;      // CV_8UC1, SRbS of the last iteration
  cv::Mat textureConfidence; // CV_32FC1, T_R of each pixel's superpixel (eq. 6.15)
  // CV_32FC1 per-pixel score: 2^-k for a pixel that joined sVeg in round k (seeds: k = 0, score
  // 1), 0 for a pixel that never joined. 2^-k = (τ_k − τ_low)/(τ_up − τ_low): the share of the
  // seed threshold's margin above τ_low that was left when the pixel was admitted, so
  // {score >= 2^-k} is exactly sVeg after round k and mask = {score > 0}.
  cv::Mat score;
  Segmentation superpixels;  // step 2
  int iterations = 0;        // rounds of steps 3–7
  double spreadScaleUsed = 0;
  Lighting lighting = Lighting::Good;
  bool rgbOnly = false;      // seeds came from the RGB index
  double exposureGain = 1;   // gain of the exposure normalisation (spreading_exposure.hpp)
  int undecidedPixels = 0;   // clipped, spectrally undecided pixels
  double tauFinal = 0, etaFinal = 0;  // thresholds of the last step 5 (RGB mode: t, NaN)
  std::vector<double> addedRatio;     // step 7 ratio per iteration
  StageTimings ms;  // kSpreadingStages
};

// Per-image inputs of the spreading steps, computed once (steps 1–2) — exposed so tests and the
// trainer can run the steps on hand-made inputs.
struct SpreadingInputs {
  cv::Mat seedIndex;   // CV_32FC1: NDVI (or the RGB index), NaN where undefined
  cv::Mat seedIndex2;  // CV_32FC1: MNDVI, or empty in RGB mode
  double tUp = 0, tLow = 0, eUp = 0, eLow = 0;  // thresholds for the two maps
  std::vector<cv::Mat> chroma;  // CV_32FC1 chromatic coordinates (normalised units)
  Segmentation superpixels;
  std::vector<float> regionTexture;  // T_R per superpixel
  cv::Mat textureConfidence;
  bool rgbOnly = false;
  Lighting lighting = Lighting::Good;
  double exposureGain = 1;  // gain of the exposure normalisation
  cv::Mat undecided;        // CV_8UC1, 255 = spectrally undecided (clipped); empty when none
  cv::Mat lowerBound;       // CV_8UC1, 255 = NIR clipped, red not (NDVI a lower bound, MNDVI gate passes)
  // Lower-bound pixels with NDVI >= boundFloor follow the vision step from round 1 (+inf: none).
  double boundFloor = std::numeric_limits<double>::infinity();
};

// The lighting check that picks c when autoSpreadScale is set (see SpreadingParams).
Lighting checkLighting(const MultispectralImage& image, const SpreadingParams& p);

class SpreadingDetector {
 public:
  explicit SpreadingDetector(SpreadingParams params);  // validates
  const SpreadingParams& params() const noexcept { return params_; }
  SpreadingResult detect(const MultispectralImage& image) const;
  // Steps 1–2 only (indices, thresholds, superpixels, texture).
  SpreadingInputs prepare(const MultispectralImage& image, StageTimings* ms = nullptr) const;
  // Steps 3–7 on prepared inputs.
  SpreadingResult spread(const SpreadingInputs& in, StageTimings* ms = nullptr) const;

 private:
  SpreadingParams params_;
};

}  // namespace sylva::vegetation
