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

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/segmentation.hpp"
#include "sylva/features/texture.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/vegetation/spreading_colour_index.hpp"

namespace sylva::vegetation {

// Where the seeds and the spectral-reflectance spreading come from.
enum class SeedSource {
  Auto,       // NdviMndvi when red + nir are present, else RgbIndex
  NdviMndvi,  // §6.4: NDVI >= τ && MNDVI >= η
  RgbIndex,   // RGB-only mode: rgbIndex >= t (thresholds from rgbThreshold)
};
enum class RgbThreshold {
  Otsu,   // per image: t_low = Otsu over all finite values, t_up = Otsu over the values >= t_low
  Fixed,  // rgbTauUp / rgbTauLow (set by hand, or learned with `sylva train spreading` on RGB data)
};
// Which planes give the colour term C_ij.
enum class ColourSpace {
  Auto,           // Opponent with red + green + blue, else VisibleAndNir
  Opponent,       // (O1, O2) of eq. 6.2 (needs red, green, blue)
  VisibleAndNir,  // Helmert contrasts of the visible bands present + nir (red+nir: (N − R)/√2)
};
enum class TextureSign { Absolute, Signed };  // T_ij = |T_R(i) − T_R(j)| or signed (eq. 6.16)
enum class SpreadUnit { Superpixel, Pixel };  // nodes of the vision-based spreading graph
enum class TextureBand { Auto, VisibleGrey, Nir };  // grey image of the Gabor bank
enum class Lighting { Good, Harsh };  // Harsh = strong shine or shadow (§6.4: c = 1.8)

struct SpreadingParams {
  // Step 1 / step 5 thresholds, §6.4 ("τ0 = 0.429, η0 = 0.961, τ_low = 0.231, η_low = 0.956").
  double tauUp = 0.429;
  double etaUp = 0.961;
  double tauLow = 0.231;
  double etaLow = 0.956;
  SeedSource seedSource = SeedSource::Auto;
  // false: the MNDVI half of the seed and SRbS tests is dropped (NDVI only). §6.5: without an
  // active NIR light source "the MNDVI is no longer useful" — e.g. CWFID's passive camera.
  bool useMndvi = true;
  spectral::IndexParams indexParams;  // MNDVI ε and digital-number scale (spectral/indices.hpp)

  // Exposure normalisation (spreading_exposure.hpp): before every stage that uses absolute
  // intensity (MNDVI, lighting check, superpixels, texture, colour term), every band is scaled by
  // exposureReference / s, s = the frame's median band mean (normalised units). Default 0.29: the
  // median of s over CWFID's even half (per image 0.265–0.302), so a normally exposed CWFID frame
  // keeps a gain within 0.9–1.1 (docs/methods.md "Exposure invariance").
  bool exposureNormalise = true;
  double exposureReference = 0.29;
  // A sample >= clipLevel · sourceMax is clipped. Pixels whose seed index depends on a clipped
  // band it falls with (red + NIR: red; RGB: red or blue) are spectrally undecided: never
  // seeds and never vegetation, or with clippedFollowVision vegetation when their node is in VbS
  // (off: on CWFID at gain 2.5 the soil clips in red, and spreading into it cost 0.34 mean IoU).
  double clipLevel = 1.0;
  bool clippedFollowVision = false;

  // RGB-only mode (not in the dissertation): ExG (Woebbecke 1995) or ExGR (Meyer & Neto 2008).
  spectral::IndexKind rgbIndex = spectral::IndexKind::ExG;
  RgbThreshold rgbThreshold = RgbThreshold::Otsu;
  double rgbTauUp = 0.10;   // Fixed mode, seeds
  double rgbTauLow = 0.02;  // Fixed mode, lower bound of step 5
  // true: the RGB-only index is the learned linear colour index (spreading_colour_index.hpp) with
  // these weights instead of rgbIndex (`train spreading --learn index` sets both).
  bool rgbColourIndex = false;
  ColourIndexWeights colourIndex;
  // RGB-only mode: the index of every pixel is replaced by the mean over its superpixel (step 2)
  // before seeds and step 5 — noisy soil specks and leaf glints take their region's value.
  bool regionMeanIndex = false;

  // Spreading scale c, §6.4: 2.4 in good light, 1.8 under strong shine or shadow. With
  // autoSpreadScale the lighting check below picks one per image; otherwise spreadScale is used.
  double spreadScale = 2.4;
  double spreadScaleHarsh = 1.8;
  bool autoSpreadScale = true;
  // Lighting check (ours; the text only says "an early step of checking lighting conditions"):
  // Harsh when more than saturatedShare of the valid pixels have a visible band >= saturatedLevel
  // (normalised) — highlights: shine, glare, over-exposure, and the sunlit parts of a frame whose
  // exposure was opened for a large shadow — or more than darkShare of the pixels have a visible
  // mean <= darkLevel. Defaults measured on synth v1 scenes (docs/methods.md "Lighting check"):
  // the brightest visible band reaches half of full scale on <= 0.3 % of the pixels of good-light
  // scenes and on >= 3.4 % under shining, shadow and over-exposure. The dark test is off
  // (darkShare = 1): plants are dark in every visible band (green grass at 5–7 % of full scale), so
  // a visible-darkness share mistakes a well-lit meadow for shadow. CWFID's parameter file keeps
  // the earlier levels (0.98 / 0.05 / 0.08 / 0.30), under which all of its images are Good.
  double saturatedLevel = 0.5;
  double saturatedShare = 0.015;
  double darkLevel = 0.08;
  double darkShare = 1.0;

  // Eq. 6.17 weights, w1 + w2 = 1 (validate() checks it to 1e-9). Learned with
  // `sylva train spreading` on CWFID's even half (data/params/spreading_cwfid.json; the command is
  // in docs/methods.md): the constraint D_ij <= D_ip is best met with almost only colour.
  double w1 = 0.03;  // texture
  double w2 = 0.97;  // colour
  double colourScale = 1.0;  // multiplies C_ij (chromatic coordinates of normalised values)
  ColourSpace colourSpace = ColourSpace::Auto;
  TextureSign textureSign = TextureSign::Absolute;
  TextureBand textureBand = TextureBand::Auto;  // Auto: visible grey with RGB, else nir
  features::UnstructuredTextureParams texture;

  SpreadUnit spreadUnit = SpreadUnit::Superpixel;
  int connectivity = 4;  // 4 or 8: pixel neighbours (and region adjacency) of the spreading graph
  // A superpixel is a tree node when it holds at least one sVeg pixel and at least this share of
  // its pixels is in sVeg. 0 (any sVeg pixel) measured best on CWFID's training half (0.5 lost
  // 0.06–0.14 mean IoU: seeds of small plants rarely fill half a superpixel); docs/methods.md.
  double treeShare = 0.0;
  // Step 7: stop when |added| / |VbS ∪ SRbS| <= tolerance; never more than maxIterations rounds.
  // 0 = repeat until a round adds nothing: SRbS holds many pixels far from every tree node, so
  // the ratio is small from round 1 on and a tolerance of a few percent stops after one round
  // (docs/methods.md has the CWFID numbers).
  double tolerance = 0.0;
  int maxIterations = 30;

  // Step 2 superpixels (segmentation of the colour bands; red + nir for a red+NIR image). k in
  // 8-bit units: 100 (finer than the segmentation module's 300, which merged small plants with
  // soil; docs/methods.md has the CWFID numbers).
  segmentation::ImageParams segmentation = [] {
    segmentation::ImageParams p;
    p.sigma = 0.5;
    p.k = 100.0;
    p.minSize = 100;
    return p;
  }();

  // The one description of every field (key, range, default, doc): validate(), applyOverride(),
  // JSON, help and the docs table come from it (core/param_table.hpp). Keys as below, nested
  // structs dotted ("segmentation.k", "texture.bank.omega0", "indexParams.mndviEpsilon").
  static const ParamTable<SpreadingParams>& table();
  // Throws sylva::Error("spreading.<field>", ...) naming the bad field, e.g.
  // "spreading.texture.bank.kernelSize".
  void validate() const;
  // `key` = a field name, optionally prefixed "spreading." ("tauUp", "segmentation.k",
  // "texture.t0", "seedSource", ...); value as text. Throws sylva::Error("spreading.<key>", ...)
  // for unknown keys or values that do not parse. Does not validate (call validate()).
  void applyOverride(std::string_view key, std::string_view value);
  static std::vector<std::string> overrideKeys();
};

// JSON: {"spreading": {field: value, ...}} or the bare object, the flat form of the table
// (dotted keys: {"segmentation.k": 100}; nested objects read too); unknown keys are errors.
nlohmann::json toJson(const SpreadingParams& params);
SpreadingParams spreadingParamsFromJson(const nlohmann::json& j, const SpreadingParams& base = {});
// Reads a params file written by `sylva train spreading` (or by hand). Throws sylva::Error(path, ...).
SpreadingParams loadSpreadingParams(const std::filesystem::path& path, const SpreadingParams& base = {});

// Milliseconds (wall). The superpixels and the Gabor bank run as two concurrent tasks when
// OpenCV has 2+ threads, so segmentation + texture can exceed their share of total.
struct SpreadingTimings {
  double segmentation = 0, texture = 0, seeds = 0, visionSpreading = 0, spectralSpreading = 0,
         total = 0;
};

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
  SpreadingTimings ms;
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
};

// The spreading graph (nodes with features, CSR adjacency), as the vision-based step sees it.
struct SpreadingGraph {
  int nodes = 0;
  int dims = 0;                    // chromatic dimensions
  std::vector<float> colour;       // nodes x dims, node means of the chromatic coordinates
  std::vector<float> texture;      // T_R per node
  std::vector<int> offset;         // CSR: neighbours of n are adj[offset[n] .. offset[n+1])
  std::vector<int> adj;
  double dissimilarity(int i, int j, const SpreadingParams& p) const;  // D_ij of eq. 6.17
};
SpreadingGraph buildSpreadingGraph(const SpreadingInputs& in, const SpreadingParams& p);

// Steps 3–4 on the graph: tree = nodes already in sVeg. Returns 1 for the tree and every joined
// node. ζ starts at the tree size. Exposed for tests and for training.
std::vector<unsigned char> visionSpread(const SpreadingGraph& g, const std::vector<unsigned char>& tree,
                                        const SpreadingParams& p, double spreadScale);

// The lighting check that picks c when autoSpreadScale is set (see SpreadingParams).
Lighting checkLighting(const MultispectralImage& image, const SpreadingParams& p);
// The chromatic planes of the colour term (normalised units): (O1, O2) of eq. 6.2, or the Helmert
// contrasts h_k = (Σ_{m<k} b_m − k·b_k)/√(k(k+1)) of the visible bands present + nir (red+nir:
// one plane (R − N)/√2). Either way an equal shift of every band used leaves them unchanged.
std::vector<cv::Mat> spreadingChroma(const MultispectralImage& image, const SpreadingParams& p);

class SpreadingDetector {
 public:
  explicit SpreadingDetector(SpreadingParams params);  // validates
  const SpreadingParams& params() const noexcept { return params_; }
  SpreadingResult detect(const MultispectralImage& image) const;
  // Steps 1–2 only (indices, thresholds, superpixels, texture).
  SpreadingInputs prepare(const MultispectralImage& image, SpreadingTimings* ms = nullptr) const;
  // Steps 3–7 on prepared inputs.
  SpreadingResult spread(const SpreadingInputs& in, SpreadingTimings* ms = nullptr) const;

 private:
  SpreadingParams params_;
};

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
WeightLearningResult learnSpreadingWeights(const std::vector<io::DatasetItem>& items,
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
ThresholdLearningResult learnSpreadingThresholds(const std::vector<io::DatasetItem>& items,
                                                 const SpreadingParams& params,
                                                 const ThresholdLearningOptions& options = {});
// The same on inputs prepared by SpreadingDetector::prepare() (seedIndex2 = MNDVI must be present
// when options.tryMndvi) and truth masks (CV_8UC1, non-zero = vegetation) of the same sizes.
ThresholdLearningResult learnSpreadingThresholds(const std::vector<SpreadingInputs>& inputs,
                                                 const std::vector<cv::Mat>& truths,
                                                 const SpreadingParams& params,
                                                 const ThresholdLearningOptions& options = {});

}  // namespace sylva::vegetation
