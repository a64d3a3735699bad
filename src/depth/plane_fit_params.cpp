// The parameter table of the fitting-plane corrector (one table drives validate, JSON, --set, docs).
#include <nlohmann/json.hpp>

#include "sylva/depth/plane_fit_corrector.hpp"

namespace sylva::depth {

const ParamTable<PlaneFitParams>& PlaneFitParams::table() {
  using P = PlaneFitParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("segmentationSigma", &P::segmentationSigma, Bounds::atLeast(0),
                "FH Gaussian pre-smoothing of the colour image, pixels (§2.5.1.3 step 1)")
          .real("segmentationK", &P::segmentationK, Bounds::above(0),
                "FH k (tau = k / facet size), full-resolution pixels; larger gives larger facets")
          .integer("segmentationMinSize", &P::segmentationMinSize, Bounds::atLeast(0),
                   "FH minimum facet size, full-resolution pixels")
          .integer("pyramidLevels", &P::pyramidLevels, Bounds::between(0, 4),
                   "Gaussian-pyramid reductions before segmenting (the text's advice for speed and noise)")
          .real("texturedFraction", &P::texturedFraction, Bounds::between(0, 1),
                "a facet is textured when more than this share of its pixels has a disparity (step 2: 10 %)")
          .real("defectFactor", &P::defectFactor, Bounds::above(0),
                "eq. 2.15: a point is a defect when its plane distance > this x the mean distance")
          .integer("maxRefits", &P::maxRefits, Bounds::atLeast(0), "bound on the drop-defects-and-refit loop (step 4)")
          .integer("minPoints", &P::minPoints, Bounds::atLeast(3), "fewer fit points give no plane")
          .real("minDefectDistance", &P::minDefectDistance, Bounds::atLeast(0),
                "px; plane distances at or below this are never defects (float noise on exact planes)")
          .flag("continuityDenoise", &P::continuityDenoise, "sort-based continuity denoise (eq. 2.19) before fitting")
          .real("continuityMinGap", &P::continuityMinGap, Bounds::atLeast(0),
                "px; gaps between sorted disparities below this are never discontinuities")
          .real("maxSlope", &P::maxSlope, Bounds::above(0),
                "px of disparity per pixel; steeper (degenerate) planes are rejected")
          .real("uniformMixTolerance", &P::uniformMixTolerance, Bounds::above(0),
                "px; when a neighbour's plane differs more from the pooled fit at the facet centre, take one neighbour's plane")
          .integer("uniformPasses", &P::uniformPasses, Bounds::between(1, 16),
                   "rounds for uniform facets whose neighbours got planes only in an earlier round")
          .integer("uniformMaxPoints", &P::uniformMaxPoints, Bounds::atLeast(0),
                   "neighbour points in one uniform facet's fit, every n-th kept (0 = all)")
          .flag("replaceInliers", &P::replaceInliers,
                "every pixel of a fitted facet takes the plane's disparity (default: only missing and defects)");
  return t;
}

void PlaneFitParams::validate() const { table().validate(*this, "depth"); }
nlohmann::json PlaneFitParams::toJson() const { return table().toJson(*this); }
void PlaneFitParams::readJson(const nlohmann::json& j) { table().readJson(*this, j, "depth"); }
void PlaneFitParams::applyOverride(const std::string& key, const std::string& text) {
  table().set(*this, key, text, "depth");
}

segmentation::ImageParams PlaneFitParams::segmentationParams() const {
  segmentation::ImageParams s;
  s.sigma = segmentationSigma;
  s.k = segmentationK;
  s.minSize = segmentationMinSize;
  s.connectivity = 4;
  s.pyramidLevels = pyramidLevels;
  return s;
}

const char* facetKindName(FacetKind kind) {
  switch (kind) {
    case FacetKind::Textured: return "textured";
    case FacetKind::Uniform: return "uniform";
    case FacetKind::Rejected: return "rejected";
  }
  return "rejected";
}

nlohmann::json PlaneFitResult::summary() const {
  return {{"facets", facets.count},       {"textured", textured},         {"uniform", uniform},
          {"rejected", rejected},         {"filled_pixels", filledPixels}, {"replaced_pixels", replacedPixels},
          {"unknown_pixels", unknownPixels}};
}

}  // namespace sylva::depth
