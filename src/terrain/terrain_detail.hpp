// Internals of the terrain classifier (include/sylva/terrain/terrain_classifier.hpp): the regions
// of one frame with their model-independent statistics, feature rows, and region labels.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "sylva/core/segmentation.hpp"
#include "sylva/features/color.hpp"
#include "sylva/features/visual_words.hpp"
#include "sylva/terrain/terrain_classifier.hpp"

namespace sylva::terrain::detail {

// Everything of one frame that does not depend on the learned models.
struct TerrainRegions {
  Segmentation seg;       // lidar regions first (ids < lidarRegions), then image-only regions
  int lidarRegions = 0;
  bool has3d = false;     // the frame had a scan
  // Per region (NaN where undefined): lps shares and lidar density, gsf, height, elevation.
  std::vector<float> scatterShare, linearShare, surfaceShare, lidarDensity;
  std::vector<float> gsfMean, gsfStd, heightAboveGround, elevation;
  features::RegionHistograms hsv;
  std::vector<float> hwogf;  // count x hwogfDims
  int hwogfDims = 0;
  std::vector<std::int32_t> regionOfPoint;  // per scan point, -1 = not visible
  std::vector<features::RegionDescriptors> sift;       // [0] RGB-SIFT, [1] opponent-SIFT
  std::vector<features::RegionWordHistograms> words;   // per kind, once a vocabulary is known
};

// The two SIFT kinds in group order.
inline constexpr features::ColourSiftKind kTerrainSiftKinds[2] = {features::ColourSiftKind::Rgb,
                                                                  features::ColourSiftKind::Opponent};
features::DenseSiftParams terrainSiftParams(const TerrainParams& params);

TerrainRegions terrainRegions(const Frame& frame, const TerrainParams& params, bool with3d, StageTimings& timings);

// Per-class HSV models (one per class index; empty = the class had no training region).
struct ClassHistogramModels {
  std::vector<std::vector<float>> models;
  std::vector<features::QuadraticFormDistance> quadratic;  // parallel to the non-empty models
  std::vector<int> classOfQuadratic;
  std::vector<std::vector<std::vector<float>>> wordModels;  // [kind][class], empty = no model
  void build();  // quadratic distances from models
};

// Feature names of a group ("hi" and "hq" name one column per class; hwogf one per value).
std::vector<std::string> groupFeatureNames(const std::string& group, int hwogfDims);
// Feature rows (regions x all columns of `groups`, in group order).
cv::Mat terrainFeatureRows(const TerrainRegions& r, const ClassHistogramModels& models,
                           const std::vector<std::string>& groups);
// Column indices of `chosen` groups inside the rows of `groups`.
std::vector<int> groupColumns(const std::vector<std::string>& groups, const std::vector<std::string>& chosen,
                              int hwogfDims);
cv::Mat selectColumns(const cv::Mat& rows, const std::vector<int>& columns);

// Region class index from the truth (see the header's contract), -1 = not trained on.
std::vector<int> terrainRegionLabels(const TerrainRegions& r, const TerrainTruth& truth);

}  // namespace sylva::terrain::detail
