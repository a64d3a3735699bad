// Fitting-plane depth correction (dissertation §2.5.1, Nguyen et al. ICCE 2012): superpixels of
// the colour image are small planar facets; each facet's missing and wrong disparities are
// replaced from a plane fitted to its own valid disparities (textured facets) or to its
// neighbours' (uniform facets, Property 1).
//
// Contract
// - Inputs: `image` the left (reference) colour or grey image, CV_8U / CV_16U / CV_32F, 1 or 3
//   channels; `disparity` CV_32FC1 of the same size, in pixels, left-referenced (a point at column
//   u of the left image is at u - d in the right one). Unknown pixels are NaN, +-inf or <= 0
//   (StereoBM's -1 / 0 "no match" and most drivers' 0 alike); a disparity image in another
//   encoding is converted by the caller. Depth from other sensors is corrected as inverse depth
//   (disparity = f B / Z up to a constant), see "Why disparity space" below.
// - Why disparity space: for a pinhole camera a 3D plane n.X = e projects to
//   1/Z = (n_x (u - cx) / fx + n_y (v - cy) / fy + n_z) / e, i.e. inverse depth, hence disparity
//   f B / Z, is an exact affine function of the pixel (u, v). A plane fitted to (u, v, d) points is
//   therefore a planar 3D facet, needs no calibration, and the fill of eq. 2.14 is exact; in
//   (u, v, Z) space a slanted 3D plane is curved. Stereo matching noise is also roughly constant in
//   disparity (matching error in pixels), so least squares in d weighs points evenly.
// - Steps (§2.5.1.3): 1. Felzenszwalb–Huttenlocher superpixels of `image` (Gaussian-pyramid
//   reduced first, params.segmentation.pyramidLevels, as the text advises). 2. A facet is
//   textured when more than texturedFraction (10 %) of its pixels have a disparity. Before any
//   fit, the continuity denoise of eq. 2.19 runs per facet: the facet's disparities are sorted;
//   walking outward from the median P_c, a value whose gap to its inner neighbour P_j exceeds
//   both |P_j - P_c| and continuityMinGap is set to P_j (the text's rule; the floor keeps a
//   smooth slanted facet, whose consecutive gaps are tiny, unchanged). 3.–4. Total-least-squares
//   plane through the centroid along the smallest eigenvector of the (u, v, d) covariance (eq.
//   2.16–2.18, features::fitPlane); points farther than defectFactor (3) x the mean distance are
//   defects (eq. 2.15), dropped, and the plane refitted until no defect remains (at most
//   maxRefits). Missing pixels and defects get the plane's disparity (eq. 2.14); the other valid
//   pixels keep their (denoised) value unless replaceInliers is set. 5. Uniform facets (not
//   textured) take the points of their neighbouring fitted facets (4-adjacency on the label image)
//   and run steps 3–4 on them. When neighbours lie on different surfaces (some textured
//   neighbour's own plane, evaluated at the facet's centre, differs from the pooled plane by more
//   than uniformMixTolerance) no single plane explains them; the facet then takes the one
//   neighbour plane that best explains the facet's own valid disparities (median |residual|,
//   when it has at least minPoints of them) or else the neighbour with the longest shared
//   boundary. Uniform facets next to no fitted facet are retried after their neighbours got
//   planes (up to uniformPasses rounds). A uniform facet's own few measurements are replaced by
//   its plane too (the text: "we also are not sure if those points are correct"); a textured
//   facet whose own fit fails is treated as uniform.
// - A facet is Rejected (left as measured: its valid disparities kept, the rest NaN) when its
//   fit has fewer than minPoints points, the plane is steeper than maxSlope pixels of disparity per
//   pixel (|grad d| = sqrt(nu^2 + nv^2) / |nd|: near-vertical planes in (u, v, d) are degenerate
//   fits of line-like point sets), or a uniform facet never finds a fitted neighbour.
// - Output disparity is NaN where nothing is known; filled values are clamped to >= 0 (a plane
//   extrapolated below zero disparity is "infinitely far", not negative).
// - Deterministic and identical for any thread count (facets are independent; parallel over
//   facets with cv::parallel_for_). Cost: FH O(N / 4^L) + O(N) gathering + per facet
//   O(M log M) sort and O(M) per refit.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "sylva/core/param_table.hpp"
#include "sylva/core/segmentation.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::depth {

struct PlaneFitParams {
  // FH on the colour image (§2.5.1.3 step 1). k and minSize in full-resolution pixels.
  double segmentationSigma = 0.5;
  double segmentationK = 200.0;
  int segmentationMinSize = 60;
  int pyramidLevels = 1;             // "downsample 2D image using Gaussian Pyramid" (§2.5.1.3)
  double texturedFraction = 0.10;    // step 2: textured when > 10 % of the facet has depth
  double defectFactor = 3.0;         // eq. 2.15
  int maxRefits = 50;                // step 4 repeats "until m = 0"; a bound for safety
  int minPoints = 6;                 // fewer points: no plane
  double minDefectDistance = 1e-3;   // px; residuals below this are float noise, never defects
  bool continuityDenoise = true;     // eq. 2.19 before fitting
  double continuityMinGap = 1.0;     // px; smaller gaps are never discontinuities
  double maxSlope = 2.0;             // px of disparity per pixel; steeper planes are rejected
  double uniformMixTolerance = 1.0;  // px; neighbour planes further apart pick one plane
  int uniformPasses = 3;             // rounds for uniform facets whose neighbours are uniform
  int uniformMaxPoints = 2048;       // neighbour points per uniform fit, thinned evenly (0 = all)
  bool replaceInliers = false;       // true: every pixel of a fitted facet takes the plane value

  static const ParamTable<PlaneFitParams>& table();
  void validate() const;  // throws sylva::Error("depth.<field>", ...)
  nlohmann::json toJson() const;
  void readJson(const nlohmann::json& j);                          // fields present overwrite
  void applyOverride(const std::string& key, const std::string& text);  // "--set depth.key=v"
  segmentation::ImageParams segmentationParams() const;
};

enum class FacetKind : std::uint8_t { Textured = 0, Uniform = 1, Rejected = 2 };
const char* facetKindName(FacetKind kind);

// d(u, v) = a u + b v + c, u = column, v = row (full-resolution pixels).
struct FacetPlane {
  double a = 0, b = 0, c = 0;
  bool valid = false;
  double at(double u, double v) const noexcept { return a * u + b * v + c; }
};

struct FacetResult {
  FacetKind kind = FacetKind::Rejected;
  FacetPlane plane;
  int pixels = 0;          // facet size
  int validPixels = 0;     // measured disparities in the facet
  int fitPoints = 0;       // points of the final fit (own inliers, or the neighbours' inliers)
  int defects = 0;         // points dropped by eq. 2.15 over all refits
  int refits = 0;
  int sourceNeighbour = -1;  // uniform facets that took one neighbour's plane: its id
};

// Per-pixel outcome (CV_8U codes of PlaneFitResult::pixelStatus).
enum PixelStatus : std::uint8_t {
  kPixelKept = 0,      // measured and kept
  kPixelFilled = 1,    // missing, filled from the plane
  kPixelReplaced = 2,  // measured but a defect (or denoised, or replaceInliers): plane value
  kPixelUnknown = 3,   // missing and not filled (rejected facet)
};

struct PlaneFitResult {
  cv::Mat disparity;         // CV_32FC1 corrected, NaN = unknown
  cv::Mat pixelStatus;       // CV_8UC1 PixelStatus
  Segmentation facets;       // the superpixels (labels at full size)
  std::vector<FacetResult> facet;  // facets.count entries
  int textured = 0, uniform = 0, rejected = 0;
  int filledPixels = 0, replacedPixels = 0, unknownPixels = 0;
  StageTimings timings;      // "segmentation", "denoise_fit", "uniform", "fill"
  nlohmann::json summary() const;  // counts (no per-facet data)
};

class PlaneFitCorrector {
 public:
  explicit PlaneFitCorrector(PlaneFitParams params = {});
  const PlaneFitParams& params() const noexcept { return params_; }
  // Throws sylva::Error("disparity", ...) / ("image", ...) for wrong types or sizes and
  // Error("disparity", "no valid disparity") when nothing is measured.
  PlaneFitResult correct(const cv::Mat& image, const cv::Mat& disparity) const;
  // Same with a given segmentation (labels CV_32SC1 of the image size, -1 = no facet, others
  // < facets.count; Error("facets", ...) otherwise): for tests and for callers that already hold
  // superpixels.
  PlaneFitResult correct(const Segmentation& facets, const cv::Mat& disparity) const;

 private:
  PlaneFitParams params_;
};

}  // namespace sylva::depth
