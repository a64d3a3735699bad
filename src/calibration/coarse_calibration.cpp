// Contract: include/sylva/calibration/coarse_calibration.hpp.
#include "sylva/calibration/coarse_calibration.hpp"

#include <cmath>
#include <limits>

#include "sylva/calibration/projection.hpp"
#include "sylva/core/error.hpp"

namespace sylva::calibration {

const ParamTable<CoarseCalibrationParams>& CoarseCalibrationParams::table() {
  using P = CoarseCalibrationParams;
  const Bounds beam{0, 89, false, false};
  static const ParamTable<P> t =
      ParamTable<P>()
          .choice(
              "placement", &P::placement,
              {{"tangent", CoarsePlacement::Tangent}, {"equal-steps", CoarsePlacement::EqualSteps}},
              "grid placement of the points: tangent (position on a plane) or equal-steps (beam "
              "index)")
          .real("axisPitchDeg", &P::axisPitchDeg, Bounds{-89, 89, false, false},
                "elevation of the scanner axis in the lidar frame (deg)")
          .real("scannerLeftDeg", &P::scannerLeftDeg, beam,
                "scanner beam extent to the left of its axis (deg)")
          .real("scannerRightDeg", &P::scannerRightDeg, beam,
                "scanner beam extent to the right (deg)")
          .real("scannerUpDeg", &P::scannerUpDeg, beam, "scanner beam extent above its axis (deg)")
          .real("scannerDownDeg", &P::scannerDownDeg, beam,
                "scanner beam extent below its axis (deg)")
          .real("cameraHfovDeg", &P::cameraHfovDeg, Bounds{0, 179, true, false},
                "camera horizontal aperture (deg)")
          .real("cameraVfovDeg", &P::cameraVfovDeg, Bounds{0, 179, true, false},
                "camera vertical aperture (deg)")
          .integer("imageWidth", &P::imageWidth, Bounds::atLeast(1), "camera image width (pixels)")
          .integer("imageHeight", &P::imageHeight, Bounds::atLeast(1),
                   "camera image height (pixels)")
          .real("shiftX", &P::shiftX, Bounds::any(),
                "grid centre right of the image centre (pixels, eq. 9.7)")
          .real("shiftY", &P::shiftY, Bounds::any(),
                "grid centre below the image centre (pixels, eq. 9.7)");
  return t;
}

void CoarseCalibrationParams::validate(const std::string& prefix) const {
  table().validate(*this, prefix);
}

namespace {
double tanDeg(double d) { return std::tan(d * M_PI / 180.0); }
}  // namespace

cv::Size coarseGridSize(const CoarseCalibrationParams& p) {
  p.validate();
  const double w = p.imageWidth * (tanDeg(p.scannerLeftDeg) + tanDeg(p.scannerRightDeg)) /
                   (2 * tanDeg(p.cameraHfovDeg / 2));
  const double h = p.imageHeight * (tanDeg(p.scannerUpDeg) + tanDeg(p.scannerDownDeg)) /
                   (2 * tanDeg(p.cameraVfovDeg / 2));
  return {std::max(2, static_cast<int>(std::lround(w))),
          std::max(2, static_cast<int>(std::lround(h)))};
}

cv::Mat CoarseProjection::projectedDepth(cv::Size imageSize) const {
  cv::Mat out(imageSize, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  const cv::Mat dense = densifyDepth(gridDepth);
  const int ox = static_cast<int>(std::lround(gridOrigin.x)),
            oy = static_cast<int>(std::lround(gridOrigin.y));
  for (int gy = 0; gy < dense.rows; ++gy) {
    const int y = gy + oy;
    if (y < 0 || y >= imageSize.height) continue;
    const float* d = dense.ptr<float>(gy);
    float* o = out.ptr<float>(y);
    for (int gx = 0; gx < dense.cols; ++gx) {
      const int x = gx + ox;
      if (x >= 0 && x < imageSize.width) o[x] = d[gx];
    }
  }
  return out;
}

CoarseProjection coarseProject(const PointCloud& cloud, const CoarseCalibrationParams& p) {
  p.validate();
  if (!cloud.grid.organised() || cloud.grid.rows < 2 || cloud.grid.cols < 2)
    throw Error("coarse", "needs an organised scan (scan lines x points per line, at least 2 x 2)");
  CoarseProjection out;
  out.gridSize = coarseGridSize(p);
  out.gridOrigin = {(p.imageWidth - 1) / 2.0 - (out.gridSize.width - 1) / 2.0 + p.shiftX,
                    (p.imageHeight - 1) / 2.0 - (out.gridSize.height - 1) / 2.0 + p.shiftY};
  out.cell.assign(cloud.size(), cv::Point(-1, -1));
  out.gridDepth =
      cv::Mat(out.gridSize, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  const int lines = cloud.grid.rows, perLine = cloud.grid.cols;
  // EqualSteps: eq. 9.4 / 9.6 with equally spaced beams, (L - 1) / (n - 1) cells per beam.
  const double stepX = (out.gridSize.width - 1.0) / (perLine - 1.0),
               stepY = (out.gridSize.height - 1.0) / (lines - 1.0);
  // Tangent: the axis frame (forward d, up u, left = lidar y) and the aperture tangents.
  const double e0 = p.axisPitchDeg * M_PI / 180.0;
  const double dx = std::cos(e0), dz = std::sin(e0), ux = -std::sin(e0), uz = std::cos(e0);
  const double tl = tanDeg(p.scannerLeftDeg), tr = tanDeg(p.scannerRightDeg),
               tu = tanDeg(p.scannerUpDeg), td = tanDeg(p.scannerDownDeg);
  for (int r = 0; r < lines; ++r) {
    for (int c = 0; c < perLine; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * perLine + c;
      if (!cloud.isValid(i) || !std::isfinite(cloud.x[i]) || !std::isfinite(cloud.y[i]) ||
          !std::isfinite(cloud.z[i]))
        continue;
      cv::Point g;
      if (p.placement == CoarsePlacement::EqualSteps) {
        g = {static_cast<int>(std::lround(c * stepX)), static_cast<int>(std::lround(r * stepY))};
      } else {
        const double forward = dx * cloud.x[i] + dz * cloud.z[i];
        if (!(forward > 1e-6)) continue;  // behind the scanner's plane
        const double a = cloud.y[i] / forward, b = (ux * cloud.x[i] + uz * cloud.z[i]) / forward;
        const double gx = (tl - a) / (tl + tr) * (out.gridSize.width - 1.0),
                     gy = (tu - b) / (tu + td) * (out.gridSize.height - 1.0);
        // Range test before rounding: a point almost beside the scanner has a huge tangent.
        if (!(gx > -0.5 && gx < out.gridSize.width - 0.5 && gy > -0.5 &&
              gy < out.gridSize.height - 0.5))
          continue;
        g = {static_cast<int>(std::lround(gx)), static_cast<int>(std::lround(gy))};
      }
      out.cell[i] = g;
      const float range =
          std::sqrt(cloud.x[i] * cloud.x[i] + cloud.y[i] * cloud.y[i] + cloud.z[i] * cloud.z[i]);
      float& d = out.gridDepth.at<float>(g);
      if (range < d) d = range;
    }
  }
  return out;
}

ShiftEstimate estimateShift(const std::vector<CornerPair>& pairs,
                            const CoarseCalibrationParams& p) {
  if (pairs.empty()) throw Error("coarse", "no corner pairs to estimate the shift from");
  CoarseCalibrationParams zero = p;
  zero.shiftX = zero.shiftY = 0;
  const cv::Size L = coarseGridSize(zero);
  const double ox = (p.imageWidth - 1) / 2.0 - (L.width - 1) / 2.0,
               oy = (p.imageHeight - 1) / 2.0 - (L.height - 1) / 2.0;
  double sx = 0, sy = 0, sxx = 0, syy = 0;
  for (const CornerPair& c : pairs) {
    if (!std::isfinite(c.image.x) || !std::isfinite(c.image.y) || !std::isfinite(c.grid.x) ||
        !std::isfinite(c.grid.y))
      throw Error("coarse", "corner pair with a non-finite coordinate");
    const double dx = c.image.x - (c.grid.x + ox), dy = c.image.y - (c.grid.y + oy);
    sx += dx;
    sy += dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  const double n = static_cast<double>(pairs.size());
  ShiftEstimate e;
  e.shiftX = sx / n;
  e.shiftY = sy / n;
  e.stdX = std::sqrt(std::max(0.0, sxx / n - e.shiftX * e.shiftX));
  e.stdY = std::sqrt(std::max(0.0, syy / n - e.shiftY * e.shiftY));
  return e;
}

}  // namespace sylva::calibration
