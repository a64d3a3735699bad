// FusionClassifier — the 2D/3D feature-fusion vegetation classifier of ch. 4 (Nguyen et al.
// 2011b): regions of the lidar depth image projected into the camera, six features per region
// (Table 4.2), an RBF SVM with grid-searched C and gamma.
//
// Contract
// - Input: a Frame with a camera (red, green, blue), a scan and calibration.rig (attachRig).
//   Training frames also need the camera's vegetation truth (PixelTruth::vegetation, 255 = veg).
// - Regions: the scan is projected (calibration/projection.hpp), the dense depth image of interest
//   is segmented with Felzenszwalb-Huttenlocher (§9.4.1: sigma 0.8, k 250, S_min 750 for scans of
//   6k-17k points; k is taken as 2.5 m x pixels (the text's unit is the LMS221's centimetres) and
//   S_min scales with the IoI: minSizeFraction x IoI pixels, so a denser depth image keeps a region
//   count instead of a pixel count; the text's ratio is 750 / 6437 = 0.1165, for depth-only regions).
//   With colourWeight > 0 (the default) the FH graph is joint: each pixel carries (depth in m,
//   colourWeight x R, G, B in values / sourceMax) and an edge weighs the Euclidean distance, so a
//   colour edge of full-scale contrast counts as colourWeight metres of depth step. This departs
//   from §4.3's depth-only segmentation (grass on a trail is one smooth depth surface); 0 restores
//   it (with minSizeFraction 0.1165, the text's ratio). The defaults (32, 0.002) were chosen on
//   simulator validation seeds (docs/methods.md "Fusion classifier": the sweep).
// - Features per region, in this order (Table 4.2): intensity mean and standard deviation of
//   (R + G + B) / 3 (values / sourceMax), d_q (eq. 4.6, HSV 20:4:3 region histogram against the
//   vegetation model H_v learned from the training regions, Value threshold kappa), S_scatter and
//   S_surface (region means of the points' scattering lambda2 / lambda0 and planarity
//   (lambda1 - lambda2) / lambda0 over a radius neighbourhood restricted to the point's own region:
//   the conditional local point statistics of ch. 8 through features::SameSegment), D_k (eq.
//   4.1-4.3, the region's range histogram against the scatter model H_s of the vegetation
//   regions). A region with fewer than 3 points has NaN 3D features (the SVM imputes the training
//   mean). FusionFeatureSet picks all six, the 2D three (ablation) or the 3D three (ablation).
// - Region label for training: vegetation when more than half of its IoI pixels are vegetation
//   (of its usable pixels with truthMasks).
// - Output: per pixel inside the IoI the region's class (mask 255 / 0) and its SVM decision value
//   (score, larger = more vegetation); outside the IoI `known` is 0 and the score NaN ("unknown",
//   not "other"). Per point: 2 = vegetation, 1 = other, 0 = unknown (not visible in the camera).
// - Model document (docs/formats.md "Fusion model files"): toDocument() is one JSON object,
//   {"format": "sylva-fusion-model", "version": 1, "method": "fusion", "params", "features",
//   "h_v", "h_s", "grid_search", "training_regions", "classifier": {"sidecar", "model"}} with the
//   SVM's sidecar and libsvm text embedded, so a model is one file. fromDocument(document,
//   subject) rebuilds the classifier; a document of another format (a cloud or spreading model)
//   or a damaged one throws sylva::Error(subject, ...) saying what it is. No file is written here.
// - classify() is const and thread-safe. Errors: sylva::Error naming the frame for a missing
//   camera / scan / rig / truth, sylva::Error("fusion.<field>") for bad params.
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

namespace sylva::vegetation {

enum class FusionFeatureSet { All, TwoD, ThreeD };

struct FusionParams {
  FusionFeatureSet features = FusionFeatureSet::All;
  double segmentationSigma = 0.8;           // §9.4.1
  double segmentationK = 2.5;               // m x pixels (the text's 250 cm)
  double minSizeFraction = 0.002;           // S_min / IoI pixels (§9.4.1's 750 / 6437 with depth only)
  int segmentationPyramid = 0;              // FH on a pyramid level (segmentation::ImageParams)
  double colourWeight = 32.0;               // m per unit colour contrast in the FH graph (0 = depth only)
  double kappa = 0.15;                      // HSV Value threshold, §4.4
  double neighbourRadiusM = 0.5;            // conditional local statistics support
  ml::GridSearchParams grid{{-1, 11, 2}, {-7, 3, 2}, 3, 1, ml::CvMetric::BalancedAccuracy, true};

  static const ParamTable<FusionParams>& table();
  void validate(const std::string& prefix = "fusion") const;
};

// Table 4.2 names of the chosen set: "intensity_mean", "intensity_std", "d_q", "s_scatter",
// "s_surface", "d_k".
std::vector<std::string> fusionFeatureNames(FusionFeatureSet set);

inline constexpr const char* kFusionModelFormat = "sylva-fusion-model";

struct FusionResult {
  cv::Mat mask;                           // CV_8UC1 255 = vegetation, 0 = other or unknown
  cv::Mat known;                          // CV_8UC1 255 = inside the image of interest
  cv::Mat score;                          // CV_32FC1 SVM decision value, NaN outside the IoI
  std::vector<std::uint8_t> pointLabels;  // 2 vegetation, 1 other, 0 unknown
  cv::Mat regionLabels;  // CV_32SC1 region of each pixel (the depth-image segmentation), -1 outside
                         // the IoI
  int regions = 0;
  StageTimings timings;
};

namespace detail {
struct FusionModel;
}

class FusionClassifier {
 public:
  // Learns H_v, H_s and the SVM (grid search, then training on every region) from the frames.
  // truthMasks (optional, one CV_8UC1 per frame, camera size): only pixels where it is non-zero
  // give truth, and a region with at most half of its pixels there is not trained on (a spatial
  // split inside one frame: train on one part of the image, score the rest).
  static FusionClassifier train(const std::vector<Frame>& frames, const FusionParams& params = {},
                                const std::vector<cv::Mat>& truthMasks = {});
  FusionResult classify(const Frame& frame) const;

  nlohmann::json toDocument() const;
  static FusionClassifier fromDocument(const nlohmann::json& document, const std::string& subject);

  const FusionParams& params() const noexcept;
  const ml::GridSearchResult& gridSearch() const noexcept;
  std::size_t trainingRegions() const noexcept;

  FusionClassifier(FusionClassifier&&) noexcept;
  FusionClassifier& operator=(FusionClassifier&&) noexcept;
  ~FusionClassifier();

 private:
  explicit FusionClassifier(std::unique_ptr<detail::FusionModel> model);
  std::unique_ptr<detail::FusionModel> model_;
};

}  // namespace sylva::vegetation
