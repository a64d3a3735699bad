// Camera + lidar regions — the region step both camera + lidar classifiers share (the ch. 4 fusion
// vegetation classifier, fusion_classifier.hpp, and the ch. 9 terrain classifier,
// terrain/terrain_classifier.hpp): project the scan, densify the depth image of interest (DIoI),
// segment it with Felzenszwalb-Huttenlocher and give every visible point its region.
//
// Contract
// - Input: a Frame with a camera (red, green, blue), a scan and calibration.rig (attachRig);
//   sylva::Error(frame id, ...) otherwise.
// - Segmentation (§9.4.1, docs/methods.md "Fusion classifier"): sigma, k (m x pixels: the text's
//   250 cm), S_min = minSizeFraction x IoI pixels; with colourWeight > 0 the FH graph is joint:
//   each pixel carries (depth m, colourWeight x R, G, B in values / sourceMax) and an edge weighs
//   their Euclidean distance; colourWeight 0 is the depth-only graph of the text. Pixels outside
//   the IoI (no lidar coverage) get label -1.
// - Visible points: the scan points kept by the projection's z-buffer whose pixel has a region,
//   copied into `visible` (x, y, z in the scan frame, metres) with their scan index and region.
// - visibleEigenFeatures: eigen-features (features/geometry.hpp: lambda0 >= lambda1 >= lambda2, raw)
//   of the visible points over a radius neighbourhood restricted to the point's own region (the
//   conditional local point statistics of ch. 8, features::SameSegment); fewer than 3 neighbours
//   give NaN. Empty when fewer than 3 points are visible.
// - Timings: "projection" and "segmentation" laps are added to `timings`.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "sylva/calibration/projection.hpp"
#include "sylva/core/frame.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/core/segmentation.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/features/geometry.hpp"

namespace sylva::vegetation {

struct CameraLidarRegionParams {
  double sigma = 0.8;             // FH pre-smoothing (pixels), §9.4.1
  double k = 2.5;                 // FH merge constant (m x pixels; the text's 250 cm)
  double minSizeFraction = 0.002; // S_min / IoI pixels
  int pyramid = 0;                // FH on a pyramid level (segmentation::ImageParams)
  double colourWeight = 32.0;     // m of depth step per unit colour contrast (0 = depth only)
};

struct CameraLidarRegions {
  calibration::CloudProjection projection;
  cv::Mat dense;                              // CV_32FC1 dense DIoI, +inf outside
  cv::Mat ioi;                                // CV_8UC1 255 inside the image of interest
  Segmentation seg;                           // labels -1 outside the IoI
  std::vector<std::int32_t> regionOfPoint;    // per scan point, -1 = not visible
  PointCloud visible;                         // the visible points with a region
  std::vector<std::int32_t> visibleRegion;    // region of visible[j]
  std::vector<std::int32_t> visibleIndex;     // scan index of visible[j]
};

CameraLidarRegions cameraLidarRegions(const Frame& frame, const CameraLidarRegionParams& params,
                                      StageTimings& timings);

features::EigenFeatureSet visibleEigenFeatures(const CameraLidarRegions& regions, double radiusM);

}  // namespace sylva::vegetation
