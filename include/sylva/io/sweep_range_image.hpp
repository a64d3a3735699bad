// The range image of a frame's lidar sweep, whatever order its file stored the points in.
//
// Contract
// - rangeImageOf(sweep) dispatches on LidarSweep::order (core/frame.hpp) to the projections of
//   io/range_image.hpp, with the sweep's scanGrid as rows x cols when set:
//     OusterColumnMajor  ousterRangeImage (destaggered, per-ring shifts estimated from the data)
//     KittiLaserOrder    kittiRangeImage (RowMethod::ScanOrder)
//     Organised          the cloud as it is (index = point i, range from x, y, z, NaN where invalid)
//   Labels and intensity travel with the points into `organised`.
// - Unknown order (unorganised clouds, the simulator's valid-points-only .bin) has no ring
//   structure to recover: sylva::Error(sweep.source or "lidar", "...") — use
//   scannerAnglesRangeImage with the scanner's elevation table instead.
#pragma once

#include "sylva/core/frame.hpp"
#include "sylva/io/range_image.hpp"

namespace sylva::io {

RangeImage rangeImageOf(const LidarSweep& sweep);

}  // namespace sylva::io
