// Terrain classifier parameters, feature groups, feature rows and region labels (contract:
// include/sylva/terrain/terrain_classifier.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"
#include "terrain_detail.hpp"

namespace sylva::terrain {

const std::vector<std::string>& terrainClassNames() {
  static const std::vector<std::string> names = {"trunk", "human", "wall_building", "sky",
                                                 "vegetation", "road", "other"};
  return names;
}

const char* toString(TerrainLearner learner) noexcept {
  switch (learner) {
    case TerrainLearner::MultiClass: return "multiclass";
    case TerrainLearner::OneVsAll: return "ova";
    case TerrainLearner::Forest: return "forest";
  }
  return "?";
}

const ParamTable<TerrainParams>& TerrainParams::table() {
  using P = TerrainParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .choice("learner", &P::learner,
                  {{"multiclass", TerrainLearner::MultiClass},
                   {"ova", TerrainLearner::OneVsAll},
                   {"forest", TerrainLearner::Forest}},
                  "multi-class RBF SVM, one-vs-all SVMs on selected feature groups, or a random forest")
          .choice("regions", &P::regions,
                  {{"regions", TerrainRegionMode::Regions}, {"blocks", TerrainRegionMode::Blocks}},
                  "FH regions (lidar + image-only) or the per-pixel baseline's blocks (2D features only)")
          .real("segmentationSigma", &P::segmentationSigma, Bounds::atLeast(0), "FH pre-smoothing (pixels)")
          .real("segmentationK", &P::segmentationK, Bounds::above(0), "FH k of the lidar regions (m x pixels)")
          .real("minSizeFraction", &P::minSizeFraction, Bounds{0, 1, false, false},
                "smallest lidar region as a fraction of the IoI pixels")
          .integer("segmentationPyramid", &P::segmentationPyramid, Bounds::between(0, 3),
                   "segment the lidar regions on a Gaussian-pyramid level (0 = full size)")
          .real("colourWeight", &P::colourWeight, Bounds::atLeast(0),
                "colour in the lidar region graph: m of depth step per unit RGB contrast (0 = depth only)")
          .real("imageK", &P::imageK, Bounds::above(0), "FH k of the image-only regions (colour in [0, 1])")
          .real("imageMinSizeFraction", &P::imageMinSizeFraction, Bounds{0, 1, false, false},
                "smallest image-only region as a fraction of the image pixels")
          .integer("blockPx", &P::blockPx, Bounds::between(2, 256), "per-pixel baseline window side (pixels)")
          .real("kappa", &P::kappa, Bounds{0, 1, false, false}, "HSV Value threshold (values / sourceMax)")
          .real("neighbourRadiusM", &P::neighbourRadiusM, Bounds::above(0),
                "support radius of the local point statistics (m)")
          .real("groundCellM", &P::groundCellM, Bounds::above(0), "ground search cell for height above ground (m)")
          .integer("gsfReach", &P::gsfReach, Bounds::between(1, 16), "fitting-plane offsets k = -reach..reach")
          .integer("siftWords", &P::siftWords, Bounds::between(2, 4096), "visual vocabulary size per SIFT kind")
          .integer("siftStep", &P::siftStep, Bounds::between(2, 64), "dense SIFT grid step (pixels)")
          .integer("selectionFolds", &P::selectionFolds, Bounds::between(2, 10), "CV folds of the forward selection")
          .integer("maxSelectionRegions", &P::maxSelectionRegions, Bounds::between(50, 100000),
                   "regions drawn for the forward selection")
          .nested("grid", &P::grid, ml::GridSearchParams::table());
  return t;
}

void TerrainParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

std::vector<std::string> terrainFeatureGroups(bool with3d) {
  if (with3d) return {"lps", "gsf", "height", "hi", "hq", "hwogf", "rgb_sift", "opponent_sift"};
  return {"hi", "hq", "hwogf", "rgb_sift", "opponent_sift"};
}

namespace detail {

void ClassHistogramModels::build() {
  quadratic.clear();
  classOfQuadratic.clear();
  for (std::size_t c = 0; c < models.size(); ++c) {
    if (models[c].empty()) continue;
    quadratic.push_back(features::QuadraticFormDistance::fromModel(models[c]));
    classOfQuadratic.push_back(static_cast<int>(c));
  }
}

std::vector<std::string> groupFeatureNames(const std::string& group, int hwogfDims) {
  if (group == "lps") return {"scatter_share", "linear_share", "surface_share", "lidar_density"};
  if (group == "gsf") return {"mu_gsf", "sigma_gsf"};
  if (group == "height") return {"height_above_ground", "elevation"};
  if (group == "hi" || group == "hq" || group == "rgb_sift" || group == "opponent_sift") {
    std::vector<std::string> out;
    for (const std::string& c : terrainClassNames())
      if (c != "other") out.push_back(group + "_" + c);
    return out;
  }
  if (group == "hwogf") {
    std::vector<std::string> out;
    for (int i = 0; i < hwogfDims; ++i) out.push_back("hwogf_" + std::to_string(i));
    return out;
  }
  throw Error("terrain", "unknown feature group '" + group + "'");
}

cv::Mat terrainFeatureRows(const TerrainRegions& r, const ClassHistogramModels& models,
                           const std::vector<std::string>& groups) {
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  int cols = 0;
  for (const std::string& g : groups) cols += static_cast<int>(groupFeatureNames(g, r.hwogfDims).size());
  cv::Mat f(r.seg.count, cols, CV_32F, cv::Scalar(nan));
  const int bins = r.hsv.bins;
  const int modelled = static_cast<int>(terrainClassNames().size()) - 1;  // hi / hq per class but other
  for (int k = 0; k < r.seg.count; ++k) {
    const auto u = static_cast<std::size_t>(k);
    float* row = f.ptr<float>(k);
    int j = 0;
    const bool empty = r.seg.size.empty() || r.seg.size[u] == 0;
    for (const std::string& g : groups) {
      if (g == "lps") {
        row[j++] = r.scatterShare[u];
        row[j++] = r.linearShare[u];
        row[j++] = r.surfaceShare[u];
        row[j++] = r.lidarDensity[u];
      } else if (g == "gsf") {
        row[j++] = r.gsfMean[u];
        row[j++] = r.gsfStd[u];
      } else if (g == "height") {
        row[j++] = r.heightAboveGround[u];
        row[j++] = r.elevation[u];
      } else if (g == "hi" || g == "hq") {
        for (int c = 0; c < modelled; ++c, ++j) {
          const auto& m = models.models[static_cast<std::size_t>(c)];
          if (m.empty()) {  // a class without training regions: a constant column (no information)
            row[j] = 0.0f;
            continue;
          }
          if (empty) continue;  // NaN: imputed by the learner
          if (g == "hi") {
            row[j] = static_cast<float>(features::histogramIntersection(r.hsv.row(k), m.data(), bins));
          } else {
            const auto it = std::find(models.classOfQuadratic.begin(), models.classOfQuadratic.end(), c);
            row[j] = static_cast<float>(models.quadratic[static_cast<std::size_t>(it - models.classOfQuadratic.begin())](
                r.hsv.row(k)));
          }
        }
      } else if (g == "rgb_sift" || g == "opponent_sift") {
        const std::size_t kind = g == "rgb_sift" ? 0 : 1;
        const features::RegionWordHistograms& w = r.words.at(kind);
        for (int c = 0; c < modelled; ++c, ++j) {
          const auto& m = models.wordModels.at(kind)[static_cast<std::size_t>(c)];
          if (m.empty()) {
            row[j] = 0.0f;
            continue;
          }
          if (!w.hasWords(k)) continue;
          row[j] = static_cast<float>(features::histogramIntersection(w.histograms.row(k), m.data(), w.histograms.bins));
        }
      } else {  // hwogf
        for (int d = 0; d < r.hwogfDims; ++d) row[j++] = r.hwogf[u * static_cast<std::size_t>(r.hwogfDims) + static_cast<std::size_t>(d)];
      }
    }
  }
  // ±Inf never reaches the learners (TrainingSet refuses it).
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x)
      if (std::isinf(f.at<float>(y, x))) f.at<float>(y, x) = nan;
  return f;
}

std::vector<int> groupColumns(const std::vector<std::string>& groups, const std::vector<std::string>& chosen,
                              int hwogfDims) {
  std::vector<int> out;
  int first = 0;
  for (const std::string& g : groups) {
    const int n = static_cast<int>(groupFeatureNames(g, hwogfDims).size());
    if (std::find(chosen.begin(), chosen.end(), g) != chosen.end())
      for (int i = 0; i < n; ++i) out.push_back(first + i);
    first += n;
  }
  return out;
}

cv::Mat selectColumns(const cv::Mat& rows, const std::vector<int>& columns) {
  cv::Mat out(rows.rows, static_cast<int>(columns.size()), rows.type());
  for (int y = 0; y < rows.rows; ++y)
    for (std::size_t c = 0; c < columns.size(); ++c)
      out.at<float>(y, static_cast<int>(c)) = rows.at<float>(y, columns[c]);
  return out;
}

std::vector<int> terrainRegionLabels(const TerrainRegions& r, const TerrainTruth& truth) {
  const auto n = static_cast<std::size_t>(r.seg.count);
  const auto classes = static_cast<std::size_t>(terrainClassNames().size());
  std::vector<int> out(n, -1);
  if (!truth.pixelClasses.empty()) {
    if (truth.pixelClasses.type() != CV_8UC1 || truth.pixelClasses.size() != r.seg.labels.size())
      throw Error("terrain", "pixel truth must be CV_8UC1 of the camera's size");
    std::vector<int> votes(n * classes, 0), counted(n, 0);
    for (int y = 0; y < r.seg.labels.rows; ++y) {
      const int* l = r.seg.labels.ptr<int>(y);
      const std::uint8_t* t = truth.pixelClasses.ptr<std::uint8_t>(y);
      for (int x = 0; x < r.seg.labels.cols; ++x) {
        if (l[x] < 0 || t[x] >= classes) continue;
        ++votes[static_cast<std::size_t>(l[x]) * classes + t[x]];
        ++counted[static_cast<std::size_t>(l[x])];
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (2 * counted[k] <= r.seg.size[k]) continue;
      const auto* v = votes.data() + k * classes;
      out[k] = static_cast<int>(std::max_element(v, v + classes) - v);
    }
    return out;
  }
  if (truth.pointClasses.empty()) return out;
  if (truth.pointClasses.size() != r.regionOfPoint.size())
    throw Error("terrain", std::to_string(truth.pointClasses.size()) + " point classes for a scan of " +
                               std::to_string(r.regionOfPoint.size()) + " points");
  std::vector<int> votes(n * classes, 0), counted(n, 0);
  for (std::size_t i = 0; i < truth.pointClasses.size(); ++i) {
    const int region = r.regionOfPoint[i];
    const int c = truth.pointClasses[i];
    if (region < 0 || c < 0 || c >= static_cast<int>(classes)) continue;
    ++votes[static_cast<std::size_t>(region) * classes + static_cast<std::size_t>(c)];
    ++counted[static_cast<std::size_t>(region)];
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (counted[k] == 0) continue;
    const auto* v = votes.data() + k * classes;
    out[k] = static_cast<int>(std::max_element(v, v + classes) - v);
  }
  return out;
}

}  // namespace detail
}  // namespace sylva::terrain
