// Lidar points -> camera pixels through a Rig: the per-point pixel, the z-buffer, the depth image
// of interest (DIoI, sparse and densified) and the image of interest (IoI).
//
// Contract
// - projectCloud(cloud, rig, params): point i lands when it is valid (cloud.isValid, finite),
//   its camera-frame z > params.minDepthM (points behind or too close to the camera never land),
//   its normalised radius is inside the camera's trusted distortion range, and its rounded pixel
//   lies inside the image. pixel[i] = row * width + col, or -1; depth[i] = camera z (metres) of a
//   landed point, NaN otherwise. Several points on one pixel: the z-buffer keeps the nearest
//   (ties: the lower index), so a far point never overwrites a near one; `visible(i)` says whether
//   point i is the one kept. A point exactly at the sensor origin is a missing return (RELLIS-3D
//   and KITTI store those as 0 0 0) and never lands. Deterministic, O(points): one pass, no
//   per-pixel work (the z-buffer is zeroed memory touched only where points land).
// - depthImage(): CV_32FC1 camera z of the kept point, +inf where no point landed (the sparse
//   DIoI); pointOfPixel(): CV_32SC1 index of the kept point, -1 none. Both allocate an image.
// - densifyDepth(sparse, params): the dense DIoI from a CV_32FC1 sparse one (+inf = no point).
// Holes are filled along image columns, then
//   along rows, between two hits at most maxGapPx apart (0 = automatic: gapFactor x the median gap
//   between neighbouring hits of the same column / row); a gap whose ends differ by more than
//   edgeRatio (relative) is a depth edge: each half takes its own end's depth (no surface is
//   invented between a bush and the wall behind it), otherwise linear interpolation. +inf outside.
// - imageOfInterest(dense): CV_8UC1 255 where the dense DIoI is finite — the part of the image the
//   lidar covers (sky and no-return areas stay outside; consumers call those pixels "unknown").
// - Errors: sylva::Error("projection.<field>", ...) for bad params; sylva::Error("rig", ...) when
//   the rig's camera has no size.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sylva/calibration/rig.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::calibration {

struct ProjectionParams {
  double minDepthM = 0.1;  // points nearer than this (camera z) do not land
  double maxGapPx = 0;     // densification: largest hole bridged (pixels); 0 = automatic
  double gapFactor = 2.5;  // automatic maxGapPx = gapFactor x median gap between hits
  double edgeRatio = 0.1;  // relative depth jump treated as an edge when densifying

  static const ParamTable<ProjectionParams>& table();
  void validate(const std::string& prefix = "projection") const;
};

struct CloudProjection {
  cv::Size imageSize;
  std::vector<std::int32_t> pixel;  // per point: row * width + col, -1 = did not land
  std::vector<float> depth;         // per point: camera z (m) when landed, NaN otherwise
  std::size_t landed = 0;           // points with a pixel
  std::size_t kept = 0;             // pixels with a point (= visible points)
  // The z-buffer: per pixel (row * width + col) the kept point's index + 1, 0 = none. Zeroed
  // memory from calloc, so the pages of an image region no point reaches are never touched (a
  // 1920 x 1200 buffer costs nothing until a point lands there).
  std::shared_ptr<const std::int32_t> owner;

  // Index of the point kept on pixel `px` (row * width + col), -1 = none.
  std::int32_t pointAt(std::int32_t px) const noexcept { return owner.get()[px] - 1; }
  bool visible(std::size_t i) const noexcept {
    return pixel[i] >= 0 && pointAt(pixel[i]) == static_cast<std::int32_t>(i);
  }
  cv::Mat depthImage() const;    // CV_32FC1 sparse DIoI: camera z of the kept point, +inf = none
  cv::Mat pointOfPixel() const;  // CV_32SC1 kept point index, -1 = none
};

CloudProjection projectCloud(const PointCloud& cloud, const Rig& rig,
                             const ProjectionParams& params = {});

cv::Mat densifyDepth(const cv::Mat& sparseDepth, const ProjectionParams& params = {});
cv::Mat imageOfInterest(const cv::Mat& denseDepth);

}  // namespace sylva::calibration
