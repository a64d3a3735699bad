// Internal pieces of the structure features shared by the radius path (structure_features.cpp)
// and the organised-grid path (structure_features_grid.cpp). Not installed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/point_cloud.hpp"
#include "sylva/terrain/structure_features.hpp"

namespace sylva::terrain::detail {

// Range-image graph segmentation of an organised cloud (§8.2.1; contract in structure_features.hpp).
std::vector<std::int32_t> segmentOrganised(const PointCloud& c, const CloudSegmentationParams& p, int& count);

struct SegmentStats {
  float lin, plan, scat, vert, dirz, logsize, zext, ext, height;
};
std::vector<SegmentStats> segmentStatistics(const PointCloud& c, const std::vector<std::int32_t>& seg, int count,
                                            const std::vector<float>& height);

struct ColumnFeatures {
  std::vector<float> below, above, extent;
};
ColumnFeatures columnFeatures(const PointCloud& c, const std::vector<std::uint8_t>& usable,
                              const std::vector<float>& height, float cell, float slab);

// Grid mode (structure_features_grid.cpp).
std::vector<std::string> gridStructureFeatureNames(const StructureFeatureParams& p);
StructureFeatures computeGridStructureFeatures(const PointCloud& cloud, const StructureFeatureParams& p);

}  // namespace sylva::terrain::detail
