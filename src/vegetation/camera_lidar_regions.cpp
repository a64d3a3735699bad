// Contract: include/sylva/vegetation/camera_lidar_regions.hpp.
#include "sylva/vegetation/camera_lidar_regions.hpp"

#include <algorithm>
#include <chrono>

#include "sylva/core/error.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::vegetation {
namespace {

// The joint region graph's vertices: (depth m, w R, w G, w B) with colour in values / sourceMax,
// 0 where the depth is undefined (those pixels are outside the IoI mask and never get an edge).
cv::Mat jointDepthColourImage(const cv::Mat& dense, const MultispectralImage& image, double weight) {
  const double s = weight / image.sourceMax();
  cv::Mat depth = dense.clone();
  depth.setTo(0, depth != depth);
  std::vector<cv::Mat> planes = {depth};
  for (Band b : {Band::Red, Band::Green, Band::Blue}) {
    cv::Mat c;
    image.band(b).convertTo(c, CV_32F, s);
    c.setTo(0, c != c);
    planes.push_back(c);
  }
  cv::Mat joint;
  cv::merge(planes, joint);
  return joint;
}

}  // namespace

CameraLidarRegions cameraLidarRegions(const Frame& frame, const CameraLidarRegionParams& p,
                                      StageTimings& timings) {
  if (frame.camera() == nullptr || frame.scan() == nullptr || !frame.calibration.rig)
    throw Error(frame.id, "needs a camera, a scan and a rig (calibration::attachRig)");
  const MultispectralImage& image = frame.camera()->image;
  const PointCloud& cloud = frame.scan()->cloud;
  CameraLidarRegions r;
  auto t0 = std::chrono::steady_clock::now();
  auto lap = [&](const char* name) {
    const auto t1 = std::chrono::steady_clock::now();
    timings.add(name, std::chrono::duration<double, std::milli>(t1 - t0).count());
    t0 = t1;
  };
  r.projection = calibration::projectCloud(cloud, *frame.calibration.rig);
  r.dense = calibration::densifyDepth(r.projection.depthImage());
  r.ioi = calibration::imageOfInterest(r.dense);
  lap("projection");
  segmentation::ImageParams sp;
  sp.sigma = p.sigma;
  sp.k = p.k;
  sp.minSize = std::max(1, static_cast<int>(p.minSizeFraction * cv::countNonZero(r.ioi)));
  sp.pyramidLevels = p.pyramid;
  r.seg = p.colourWeight > 0
              ? segmentation::segmentImage(jointDepthColourImage(r.dense, image, p.colourWeight), sp, r.ioi)
              : segmentation::segmentDepth(r.dense, r.ioi, sp);
  lap("segmentation");
  r.regionOfPoint.assign(cloud.size(), -1);
  const int* labels = r.seg.labels.ptr<int>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!r.projection.visible(i)) continue;
    const int region = labels[r.projection.pixel[i]];
    if (region < 0) continue;
    r.regionOfPoint[i] = region;
    r.visible.push(cloud.x[i], cloud.y[i], cloud.z[i]);
    r.visibleRegion.push_back(region);
    r.visibleIndex.push_back(static_cast<std::int32_t>(i));
  }
  return r;
}

features::EigenFeatureSet visibleEigenFeatures(const CameraLidarRegions& r, double radiusM) {
  if (r.visible.size() < 3) return {};
  features::SameSegment nb;
  nb.segmentOfPoint = r.visibleRegion;
  nb.base = features::Radius{static_cast<float>(radiusM), 3};
  features::GeometryOptions go;
  go.withVectors = false;
  return features::computeEigenFeatures(r.visible, nb, go);
}

}  // namespace sylva::vegetation
