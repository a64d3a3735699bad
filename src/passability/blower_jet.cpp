#include "sylva/passability/blower_jet.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sylva/core/error.hpp"

namespace sylva::passability {

const ParamTable<BlowerJetParams>& BlowerJetParams::table() {
  using P = BlowerJetParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("halfWidthM", &P::halfWidthM, Bounds::atLeast(0), "half width of the outlet array (m)")
          .real("halfHeightM", &P::halfHeightM, Bounds::atLeast(0), "half height of the outlet array (m)")
          .real("spreadDeg", &P::spreadDeg, {0.0, 45.0, true, false}, "jet half-angle of spread (deg)")
          .real("referenceM", &P::referenceM, Bounds::above(0), "distance at which the jet's pressure has halved (m)");
  return t;
}

double jetStrength(const BlowerJetParams& jet, const cv::Vec3d& p) noexcept {
  const double along = p[0];
  if (!(along >= 0)) return 0.0;
  const double width = 0.05 + along * std::tan(jet.spreadDeg * std::numbers::pi / 180.0);
  const double beyondSide = std::max(0.0, std::abs(p[1]) - jet.halfWidthM);
  const double beyondHeight = std::max(0.0, std::abs(p[2]) - jet.halfHeightM);
  const double spread = std::exp(-(beyondSide * beyondSide + beyondHeight * beyondHeight) / (2 * width * width));
  return spread / (1.0 + along / jet.referenceM);
}

cv::Mat jetStrengthMap(const BlowerJetParams& jet, const cv::Mat& depth, const cv::Matx33d& K,
                       const cv::Matx34d& cameraToBlower) {
  if (depth.type() != CV_32FC1) throw Error("depth", "expected a float (CV_32F) depth map");
  cv::Mat out(depth.size(), CV_32FC1, cv::Scalar(0));
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    float* g = out.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      if (!(std::isfinite(z[x]) && z[x] > 0)) continue;
      const cv::Vec4d pc((x - cx) / fx * z[x], (y - cy) / fy * z[x], z[x], 1.0);
      g[x] = static_cast<float>(jetStrength(jet, cameraToBlower * pc));
    }
  }
  return out;
}

}  // namespace sylva::passability
