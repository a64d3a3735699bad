// Shared pieces of `sylva depth correct`, `sylva eval depth` and `sylva bench depth`: reading a
// stereo pair or a disparity image (errors name the file), the corrector's parameters from
// --params / --set, the four same-run baselines, the facets of the facet measure, the pictures.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sylva/core/segmentation.hpp"
#include "sylva/depth/plane_fit_corrector.hpp"
#include "sylva/depth/stereo_matching.hpp"

namespace sylva::cli {

struct StereoPairFiles {
  std::string left, right;
};

// Both views, decoded; sylva::Error(file, ...) for an unreadable file or views of different sizes.
struct StereoViews {
  cv::Mat left, right;
};
StereoViews readStereoViews(const StereoPairFiles& files);

// Both views resized by `scale` (0 < scale < 1, area averaging, the same size for both);
// Error(files.left, ...) when the result would be smaller than 16 x 16 pixels.
StereoViews resizedViews(const StereoViews& views, double scale, const StereoPairFiles& files);

// Matcher options shared by the commands: --matcher, --num-disparities, --block-size.
struct MatcherOptions {
  std::string matcher = "bm";
  int numDisparities = 64;
  int blockSize = 0;
};
void addMatcherOptions(CLI::App& cmd, MatcherOptions& o, bool withMatcherChoice);
depth::StereoMatchParams matchParams(const MatcherOptions& o, depth::MatcherKind kind, bool wls);
depth::MatcherKind matcherKind(const std::string& name);  // Error("--matcher", ...) when unknown

// A match whose library errors ("left" / "right") name the files.
depth::StereoMatch matchFiles(const StereoViews& views, const StereoPairFiles& files,
                              const depth::StereoMatchParams& params);

// --params FILE (JSON object of PlaneFitParams keys) then --set key=value (keys with or without
// the "depth." prefix); validated. Errors name the file or the --set entry.
depth::PlaneFitParams correctorParams(const std::string& paramsFile, const std::vector<std::string>& sets);

// The corrector on a pair's left view / an image, errors naming `imageFile` / `disparityFile`.
depth::PlaneFitResult correctFiles(const depth::PlaneFitCorrector& corrector, const cv::Mat& image,
                                   const cv::Mat& disparity, const std::string& imageFile,
                                   const std::string& disparityFile);

// The superpixels the facet measure counts: FH on the left colour image with the segmentation
// defaults (sigma 0.5, k 300, minSize 100, full size), independent of the corrector's settings so
// every method is scored on the same facets.
Segmentation evaluationFacets(const cv::Mat& image);

// The four baselines of issue 18 from one pair: "bm", "sgbm", "bm_wls", "sgbm_wls" (and, when
// `corrector` is given, "bm_corrected" and "sgbm_corrected").
std::vector<std::pair<std::string, cv::Mat>> baselineDisparities(const StereoViews& views,
                                                                 const StereoPairFiles& files,
                                                                 const MatcherOptions& o,
                                                                 const depth::PlaneFitCorrector* corrector);

// The non-occluded mask of the bad1_nonocc rate from --mask (255 = non-occluded, Middlebury) or
// --occluded (255 = occluded, the simulator's): empty when neither is given; Error(file, ...) when
// its size is not `size`.
cv::Mat nonOccludedMask(const std::string& mask, const std::string& occluded, cv::Size size);

// Pictures: viridis disparity with a colour bar over [0, max]; the facet kinds over the image
// (textured green, uniform blue, rejected red, facet borders dark).
// `unit` names the mapped quantity on the colour bar ("disparity px", "inverse depth").
cv::Mat disparityPicture(const cv::Mat& disparity, double maxDisparity, const std::string& unit = "disparity px");
// Before | after: the input and the corrected disparity side by side on one colour scale.
cv::Mat beforeAfterPicture(const cv::Mat& before, const cv::Mat& after, double maxDisparity,
                           const std::string& unit = "disparity px");
cv::Mat facetKindPicture(const cv::Mat& image, const depth::PlaneFitResult& r);

}  // namespace sylva::cli
