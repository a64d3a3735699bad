// terrain::TerrainClassifier — six-class terrain classification from camera + lidar (dissertation
// ch. 9, §9.4-9.5): tree trunk, human, wall/building, sky, vegetation and road, plus "other".
//
// Contract
// - Classes (class index order, terrainClassNames()): 0 trunk, 1 human, 2 wall_building, 3 sky,
//   4 vegetation, 5 road, 6 other. Per-pixel products use these indices, kTerrainUnknown (255) for
//   pixels of no region (only with a scan: none, since image-only regions cover the rest).
// - Input: a Frame with a camera (red, green, blue); with a scan it also needs calibration.rig
//   (calibration::attachRig). A model trained on frames with scans ("uses_3d") needs scans; a
//   model trained on image-only frames (CamVid: the 2D-only path) never reads one.
// - Regions (regions = "regions", the default), in this order of ids:
//   1. lidar regions: the camera + lidar regions of vegetation/camera_lidar_regions.hpp — FH on the
//      densified DIoI inside the IoI (§9.4.1: sigma 0.8, k 2.5 m x pixels = the text's 250 cm,
//      S_min = minSizeFraction x IoI pixels, scaled for the scan density), joint with colour
//      (colourWeight, the fusion classifier's default 32) — each with its visible scan points;
//   2. image-only regions: FH on the colour image (R, G, B in values / sourceMax, sigma 0.8, k =
//      imageK, S_min = imageMinSizeFraction x image pixels) over the pixels no lidar region covers
//      (sky, far areas, the part of the image the scan misses). They have no points: their 3D
//      features are NaN (the learners impute the training mean) and lidar_density is 0.
//   Without a scan only step 2 runs, over the whole image. regions = "blocks" is the per-pixel
//   baseline: blockPx x blockPx pixel windows, the same 2D features, no regions and no 3D.
// - Features per region, by group (the text's seven features; the order of columns is this list):
//     lps    scatter_share, linear_share, surface_share (share of the region's points whose largest
//            saliency of lambda2 / lambda0, (lambda0 - lambda1) / lambda0, (lambda1 - lambda2) /
//            lambda0 — the ch. 8 structure classes — over a neighbourRadiusM radius restricted to
//            the region is scatter / linear / surface), lidar_density (visible points / pixels)
//     gsf    mu_gsf, sigma_gsf (eq. 9.8-9.11, features/geometric_similarity.hpp) of the scan
//            resampled on the camera grid (cells = the median gaps between hits along image rows
//            and columns; per cell the nearest point)
//     height height_above_ground (mean over the region's points of z minus the lowest z of the
//            scan within groundCellM around the point, scan frame z up), elevation (mean z, m)
//     hi     histogram intersection (eq. 4.5) of the region's HSV 20:4:3 histogram with the
//            per-class model H_c (mean histogram of the class's training regions), per class (0 for
//            a class without training regions: a constant column)
//     hq     quadratic distance d_q (eq. 9.12-9.13) to the same per-class models
//     hwogf  HWoGF (features/texture.hpp), [LL_1, D_1, ...] per scale
//     rgb_sift, opponent_sift  bags of visual words (features/visual_words.hpp: dense colour SIFT,
//            step siftStep, a k = siftWords vocabulary per kind learned by k-means on the
//            descriptors of the training regions and stored in the model): the histogram
//            intersection of the region's word histogram with each class's mean word histogram
//            (one column per class; NaN for a region without a keypoint)
//   2D-only models (no scan, or blocks) use hi, hq, hwogf, rgb_sift, opponent_sift.
// - Training truth (TerrainTruth, one per frame): per-pixel class indices (CV_8UC1, 255 = not
//   counted) and/or per-point class indices (-1 = not counted). A region's label is the majority
//   class of its counted pixels when more than half of its pixels are counted, else (no pixel
//   truth) the majority class of its counted points; regions with neither are not trained on.
// - Learners (TerrainLearner):
//     multiclass  one RBF SVM over every feature, C / gamma by cross-validated grid search
//                 (balanced accuracy), class weights N / (K n_k);
//     ova         one binary RBF SVM per class (not "other"), each on a feature-group subset chosen
//                 by forward selection: start empty, add the group whose selectionFolds-fold CV
//                 balanced accuracy (SVM C 8, gamma 1 / D, on at most maxSelectionRegions regions)
//                 is highest, stop when no group improves it by more than 0.002; then grid search
//                 on the chosen groups. Decision: the class with the largest positive decision
//                 value; "other" when none is positive;
//     forest      a random forest (ml::ForestClassifier defaults) on every feature.
//   Classes without a training region are not learned and never predicted.
// - Model document: toDocument() is one JSON object {"format": "sylva-terrain-model", "version": 1,
//   "method": "terrain", "params", "classes", "trained_classes", "uses_3d", "features", "groups",
//   "hsv_models", "vocabularies", "word_models", "classifiers": [{"class", "groups", "grid_search", "sidecar", "model"}],
//   "selection", "training_regions"}. fromDocument refuses another format, a damaged document, a
//   model whose class list differs from terrainClassNames() or whose HSV models have another bin
//   count than 20:4:3, or a vocabulary of another kind or size than params.siftWords
//   (sylva::Error(subject, ...) naming both).
// - classify() is const and thread-safe. Errors: sylva::Error naming the frame for missing parts,
//   sylva::Error("terrain.<field>") for bad params.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/frame.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/ml/grid_search.hpp"

namespace sylva::terrain {

inline constexpr const char* kTerrainModelFormat = "sylva-terrain-model";
inline constexpr std::uint8_t kTerrainUnknown = 255;
inline constexpr int kTerrainOther = 6;

// trunk, human, wall_building, sky, vegetation, road, other.
const std::vector<std::string>& terrainClassNames();

enum class TerrainLearner { MultiClass, OneVsAll, Forest };
enum class TerrainRegionMode { Regions, Blocks };
const char* toString(TerrainLearner learner) noexcept;  // "multiclass" | "ova" | "forest"

struct TerrainParams {
  TerrainLearner learner = TerrainLearner::OneVsAll;
  TerrainRegionMode regions = TerrainRegionMode::Regions;
  double segmentationSigma = 0.8;      // §9.4.1
  double segmentationK = 2.5;          // m x pixels (the text's 250 cm)
  double minSizeFraction = 0.002;      // S_min / IoI pixels
  int segmentationPyramid = 0;         // FH on a pyramid level
  double colourWeight = 32.0;          // m per unit colour contrast in the lidar region graph
  double imageK = 1.0;                 // FH k of the image-only regions (colour in [0, 1])
  double imageMinSizeFraction = 0.002; // S_min of the image-only regions / image pixels
  int blockPx = 16;                    // per-pixel baseline window
  double kappa = 0.15;                 // HSV Value threshold (§4.4)
  double neighbourRadiusM = 0.5;       // local point statistics support
  double groundCellM = 2.0;            // ground search radius for height_above_ground
  int gsfReach = 3;                    // k = -3..3, §9.4.2.1
  int siftWords = 200;                 // visual vocabulary size k per SIFT kind
  int siftStep = 8;                    // dense SIFT grid step (pixels)
  int selectionFolds = 3;
  int maxSelectionRegions = 1500;
  ml::GridSearchParams grid{{-1, 11, 2}, {-7, 3, 2}, 3, 1, ml::CvMetric::BalancedAccuracy, true};

  static const ParamTable<TerrainParams>& table();
  void validate(const std::string& prefix = "terrain") const;
};

// The feature groups, in column order: "lps", "gsf", "height", "hi", "hq", "hwogf", "rgb_sift",
// "opponent_sift" (the first three only with3d).
std::vector<std::string> terrainFeatureGroups(bool with3d);

struct TerrainTruth {
  cv::Mat pixelClasses;                  // CV_8UC1 class index, 255 = not counted; may be empty
  std::vector<std::int16_t> pointClasses;  // per scan point, -1 = not counted; may be empty
};

struct TerrainResult {
  cv::Mat classes;                          // CV_8UC1 class index per pixel, 255 = unknown
  cv::Mat regionLabels;                     // CV_32SC1 region per pixel, -1 = none
  std::vector<std::uint8_t> pointClasses;   // per scan point, 255 = not seen by the camera
  int regions = 0, lidarRegions = 0;
  StageTimings timings;
};

namespace detail {
struct TerrainModel;
}

// One forward-selection step (ova): the group added and the CV balanced accuracy reached.
struct SelectionStep {
  std::string group;
  double score = 0;
};
struct ClassSelection {
  std::string className;
  std::vector<SelectionStep> steps;
};

class TerrainClassifier {
 public:
  // truths[i] belongs to frames[i]; frames either all have a scan (2D + 3D model) or none (2D only).
  static TerrainClassifier train(const std::vector<Frame>& frames, const std::vector<TerrainTruth>& truths,
                                 const TerrainParams& params = {});
  TerrainResult classify(const Frame& frame) const;

  nlohmann::json toDocument() const;
  static TerrainClassifier fromDocument(const nlohmann::json& document, const std::string& subject);

  const TerrainParams& params() const noexcept;
  bool uses3d() const noexcept;
  std::vector<std::string> trainedClasses() const;
  std::vector<std::string> featureNames() const;
  const std::vector<ClassSelection>& selection() const noexcept;  // empty unless ova
  std::size_t trainingRegions() const noexcept;

  TerrainClassifier(TerrainClassifier&&) noexcept;
  TerrainClassifier& operator=(TerrainClassifier&&) noexcept;
  ~TerrainClassifier();

 private:
  explicit TerrainClassifier(std::unique_ptr<detail::TerrainModel> model);
  std::unique_ptr<detail::TerrainModel> model_;
};

}  // namespace sylva::terrain
