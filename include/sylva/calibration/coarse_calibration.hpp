// The dissertation's coarse 2D/3D calibration (§4.2, §9.3, eq. 9.1-9.7): an organised scan is laid
// onto a grid of L_size pixels by its scan-line structure alone, the empty cells are interpolated,
// and the grid is placed on the camera image with its centre shifted by (shiftX, shiftY) from the
// image centre. No intrinsics, no extrinsics: three numbers per rig.
//
// Contract
// - Inputs: an organised scan (cloud.grid rows = scan lines numSL, cols = points per line nSPL;
//   invalid points are skipped); the apertures of the scanner and the camera as beam / view
//   extents; the camera image size.
// - L_size (eq. 9.1-9.2, coarseGridSize): the scanner scene measured in camera pixels,
//     L_w = W * (tan(left) + tan(right)) / (2 tan(cameraHfov / 2)),
//     L_h = H * (tan(top) + tan(bottom)) / (2 tan(cameraVfov / 2)).
//   The text writes tan(aperture) (tan 41 / tan 55); a pinhole's scene width at distance d is
//   d (tan(left) + tan(right)), i.e. 2 d tan(aperture / 2) for a symmetric one, so we use the
//   half-angle form (docs/methods.md "Coarse calibration").
// - Grid placement (eq. 9.3-9.6), two readings of "x_i, z_i: the position of the i-th point":
//   EqualSteps (the literal scan-line reading): along every scan line the first and last beam go to
//   the first and last grid column, along every grid column the first and last line to the first
//   and last grid row; with equally spaced beams (x_i - x_1) / lambda_x = i, so point (line r, beam
//   c) goes to cell (round(c (L_w - 1) / (nSPL - 1)), round(r (L_h - 1) / (numSL - 1))): beam
//   angles are spread linearly over the grid.
//   Tangent (default): x_i, z_i are the point's position on a plane one metre in front of the
//   scanner, perpendicular to its axis (axisPitchDeg below the lidar's x axis): a = left /
//   forward, b = up / forward; the aperture extents go to the grid edges, col = (tan(left) - a) /
//   (tan(left) + tan(right)) (L_w - 1), row = (tan(up) - b) / (tan(up) + tan(down)) (L_h - 1).
//   This is the "two images on two parallel planes" of Property 1 made exact for a pinhole; the
//   equal-step reading bends the image by the difference between angle and tangent (about 28 px
//   at 20 deg off axis for the LMS221 on a 640-pixel camera). A cell holding several points keeps
//   the nearest.
// - The projected image: grid cell (gx, gy) sits on image pixel
//     (gx - (L_w - 1) / 2 + (W - 1) / 2 + shiftX,  gy - (L_h - 1) / 2 + (H - 1) / 2 + shiftY);
//   empty cells between points are filled by calibration::densifyDepth (linear, depth edges kept).
// - estimateShift(pairs) (eq. 9.7): each pair is a target corner seen in the camera image and in
//   the projected grid (grid cell coordinates); shift = mean over pairs of image position minus
//   the zero-shift placement of the grid position; the standard deviations say how consistent the
//   corners are (the text's confidence measure). At least one pair; non-finite coordinates throw.
// - Errors: sylva::Error("coarse.<field>", ...) for bad params, sylva::Error("coarse", ...) for an
//   unorganised cloud or no pairs.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "sylva/core/param_table.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::calibration {

enum class CoarsePlacement { EqualSteps, Tangent };

struct CoarseCalibrationParams {
  CoarsePlacement placement = CoarsePlacement::Tangent;
  // Elevation of the scanner's axis in the lidar frame (deg, negative = down): the centre of its
  // vertical aperture (-16.67 for the LMS221's +10 .. -43.3 deg). Tangent placement only.
  double axisPitchDeg = -16.67;
  // Scanner beam extents from its forward axis (degrees): azimuth to the left / right, elevation up
  // / down. Defaults: the tilting LMS221 of §8.3 (82.5 deg x 53.3 deg, +10 .. -43.3 deg).
  double scannerLeftDeg = 41.25, scannerRightDeg = 41.25, scannerUpDeg = 26.67,
         scannerDownDeg = 26.67;
  double cameraHfovDeg = 70.0, cameraVfovDeg = 55.4;  // full apertures of the camera
  int imageWidth = 640, imageHeight = 480;
  double shiftX = 0, shiftY = 0;  // pixels, eq. 9.7

  static const ParamTable<CoarseCalibrationParams>& table();
  void validate(const std::string& prefix = "coarse") const;
};

// L_size (eq. 9.2), rounded to whole pixels.
cv::Size coarseGridSize(const CoarseCalibrationParams& params);

struct CoarseProjection {
  cv::Size gridSize;            // L_size
  cv::Point2d gridOrigin;       // image position of grid cell (0, 0)
  std::vector<cv::Point> cell;  // per point: its grid cell, (-1, -1) = invalid point
  cv::Mat gridDepth;  // CV_32FC1 L_size: range (m) of the kept point per cell, +inf = none
  // Per point: image position of its cell (continuous pixel coordinates), or (-1, -1).
  cv::Point2d imagePosition(std::size_t i) const {
    return cell[i].x < 0 ? cv::Point2d(-1, -1)
                         : cv::Point2d(gridOrigin.x + cell[i].x, gridOrigin.y + cell[i].y);
  }
  // The projected image: the interpolated grid placed on the camera image (CV_32FC1, +inf outside
  // the grid or where nothing was interpolated).
  cv::Mat projectedDepth(cv::Size imageSize) const;
};

CoarseProjection coarseProject(const PointCloud& organised, const CoarseCalibrationParams& params);

struct CornerPair {
  cv::Point2d image;  // corner in the camera image (pixels)
  cv::Point2d grid;   // the same corner in the grid (cell coordinates)
};
struct ShiftEstimate {
  double shiftX = 0, shiftY = 0, stdX = 0, stdY = 0;
};
ShiftEstimate estimateShift(const std::vector<CornerPair>& pairs,
                            const CoarseCalibrationParams& params);

}  // namespace sylva::calibration
