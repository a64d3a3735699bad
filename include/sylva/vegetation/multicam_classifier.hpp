// MultiCamClassifier — the ch. 5 vegetation classifier of the MultiCam (colour + PMD behind one
// lens): colour superpixels with NDVI (IPVI), brightness, S_smooth, P_noise, uTexf and the HI / HQ
// distances to three colour models, in an RBF SVM with grid-searched C and gamma (§5.5, Table
// 5.1); and, in the same model document, the baselines of ch. 3 on the same data: the per-pixel
// SVM on (NIR, red, luminance) (Table 3.1) and NDVI / MNDVI thresholds.
//
// Contract
// - Input: MultiCamView (multicam_features.hpp); training views need vegetationTruth. The
//   flat-ground geometry needs view.reference (the caller loads it).
// - Features (MultiCamFeatureSet), columns in this order when selected: ndvi, brightness,
//   s_smooth, p_noise, u_texf, hi_green, hi_yellow, hi_orange, hq_green, hq_yellow, hq_orange.
//   Presets (Table 5.1 rows): "spatial" = ndvi,brightness,ssmooth,pnoise; "spatial-utexf" = + utexf;
//   "spatial-utexf-hq" = + utexf,hq; "spatial-utexf-hi" = + utexf,hi (the text's best trade-off).
// - Colour models: the training vegetation regions split by the hue of their mean colour —
//   orange: hue < 35 deg or >= 300 deg, yellow: 35..70 deg, green: 70..300 deg — each model the
//   mean histogram of its group (eq. 4.1); a group without regions takes the model of all
//   vegetation regions. HI = histogram intersection (eq. 4.5), HQ = quadratic-form distance (eq.
//   4.6) against each model.
// - Training: region label = majority of its pixels' truth; at most maxTrainingRegions regions
//   (a deterministic stride subsample), class weights = inverse class frequency, grid search by
//   balanced accuracy (ml/grid_search.hpp), then one SVM on every kept region.
// - Output (MultiCamResult): mask (CV_8UC1 colour size, 255 = vegetation), score (CV_32FC1 SVM
//   decision value, larger = vegetation; pixel methods: the index or decision value), the
//   reconstructed 3D points (PMD size, vehicle frame) with the colour of each PMD block and the
//   per-point class (2 vegetation, 1 other, 0 no point), timings.
// - Baselines (MultiCamMethod): PixelSvm: per colour pixel (NIR reflectance of the covering PMD
//   pixel, red, luminance (R+G+B)/3), all / sourceMax except NIR; RBF SVM trained on
//   pixelsPerFrame pixels per training frame (deterministic stride), predicted through a 32^3
//   lookup table over the training feature range (clamped), built once after training / loading.
//   NdviThreshold / MndviThreshold: per-pixel NDVI of (NIR reflectance, red) or MNDVI (eq. 3.11 on
//   8-bit-scaled values), vegetation where index >= t, t chosen on the training pixels to maximise
//   balanced accuracy (a sweep over 200 quantiles).
// - Model documents: JSON {"format": "sylva-multicam-model", "version": 1, "method", "params",
//   "features", "colour_models", "svm": {"model", "sidecar"}, "threshold"}; toJson / fromJson
//   (fromJson throws sylva::Error(subject, ...)). The CLI writes and reads the file.
// - classify() is const and thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/param_table.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/ml/grid_search.hpp"
#include "sylva/vegetation/multicam_features.hpp"

namespace sylva::vegetation {

enum class MultiCamMethod { Regions, PixelSvm, NdviThreshold, MndviThreshold };
const char* multiCamMethodName(MultiCamMethod m) noexcept;  // "regions", "pixel-svm", "ndvi", "mndvi"
MultiCamMethod parseMultiCamMethod(const std::string& name);  // throws Error("multicam.method")

struct MultiCamFeatureSet {
  bool ndvi = true, brightness = true, sSmooth = true, pNoise = true, uTexf = true, hi = true, hq = false;
  // "ndvi,brightness,ssmooth,pnoise,utexf,hi,hq" (any subset, at least one) or a preset name.
  static MultiCamFeatureSet parse(const std::string& list);
  static MultiCamFeatureSet preset(const std::string& name);  // throws Error("multicam.preset")
  std::vector<std::string> columnNames() const;
  std::string toString() const;  // the list form
  bool needsDepth() const noexcept { return sSmooth || pNoise; }
};
std::vector<std::string> multiCamPresetNames();

struct MultiCamParams {
  MultiCamMethod method = MultiCamMethod::Regions;
  MultiCamFeatureSet features;
  MultiCamFeatureParams extraction;
  int maxTrainingRegions = 2500;
  int pixelsPerFrame = 400;  // pixel baselines: training pixels per frame
  ml::GridSearchParams grid{{-1, 11, 4}, {-7, 2, 3}, 3, 1, ml::CvMetric::BalancedAccuracy, true};
  static const ParamTable<MultiCamParams>& table();
  void validate(const std::string& prefix = "multicam") const;
};

struct MultiCamResult {
  cv::Mat mask;           // CV_8UC1 colour size, 255 = vegetation
  cv::Mat score;          // CV_32FC1 colour size
  cv::Mat points;         // CV_32FC3 PMD size, vehicle frame, NaN = none
  cv::Mat pointColours;   // CV_8UC3 PMD size, BGR mean of the PMD pixel's colour block
  cv::Mat pointClasses;   // CV_8UC1 PMD size: 2 vegetation, 1 other, 0 no point
  cv::Mat regionLabels;   // CV_32SC1 colour size (regions method), empty otherwise
  int regions = 0;
  StageTimings timings;
};

namespace detail {
struct MultiCamModel;
}

class MultiCamClassifier {
 public:
  static MultiCamClassifier train(const std::vector<MultiCamView>& views, const MultiCamParams& params = {});
  MultiCamResult classify(const MultiCamView& view) const;

  const MultiCamParams& params() const noexcept;
  const ml::GridSearchResult& gridSearch() const noexcept;
  std::size_t trainingSamples() const noexcept;
  double threshold() const noexcept;  // index methods: the learned threshold

  nlohmann::json toJson() const;
  static MultiCamClassifier fromJson(const nlohmann::json& document, const std::string& subject);

  MultiCamClassifier(MultiCamClassifier&&) noexcept;
  MultiCamClassifier& operator=(MultiCamClassifier&&) noexcept;
  ~MultiCamClassifier();

 private:
  explicit MultiCamClassifier(std::unique_ptr<detail::MultiCamModel> model);
  std::unique_ptr<detail::MultiCamModel> model_;
};

}  // namespace sylva::vegetation
