// Contract: include/sylva/calibration/multicam_geometry.hpp.
#include "sylva/calibration/multicam_geometry.hpp"

#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"

namespace sylva::calibration {
namespace {

constexpr float kNoPoint = std::numeric_limits<float>::quiet_NaN();
constexpr double kMountToleranceM = 0.02;
constexpr double kMountToleranceDeg = 0.5;

int floorDivide(int a, int b) noexcept { return a >= 0 ? a / b : -((-a + b - 1) / b); }

void requirePmdPlane(const cv::Mat& m, cv::Size size, const std::string& subject, const char* what) {
  if (m.empty() || m.type() != CV_32FC1 || m.size() != size)
    throw Error(subject, std::string(what) + " must be a " + std::to_string(size.width) + "x" +
                             std::to_string(size.height) + " float32 PMD image, got " + std::to_string(m.cols) + "x" +
                             std::to_string(m.rows));
}

bool usable(const cv::Mat& valid, int j, int i) { return valid.empty() || valid.at<std::uint8_t>(j, i) != 0; }

MultiCamPoints emptyPoints(cv::Size size) {
  MultiCamPoints out;
  out.points.create(size, CV_32FC3);
  out.points.setTo(cv::Scalar::all(kNoPoint));
  out.height.create(size, CV_32FC1);
  out.height.setTo(kNoPoint);
  out.ground.create(size, CV_32FC1);
  out.ground.setTo(kNoPoint);
  return out;
}

void checkMount(const MultiCamMount& m, const char* subject) {
  if (!(m.heightM > 0) || !std::isfinite(m.heightM)) throw Error(subject, "mount height must be a positive number");
  if (!(std::abs(m.pitchDeg) < 90)) throw Error(subject, "mount pitch must be in (-90, 90) degrees");
}

}  // namespace

cv::Point MultiCamIntrinsics::colourToPmd(int u, int v) const noexcept {
  return {floorDivide(u - offsetPx.x, block), floorDivide(v - offsetPx.y, block)};
}

cv::Rect MultiCamIntrinsics::pmdBlock(int i, int j) const noexcept {
  return {block * i + offsetPx.x, block * j + offsetPx.y, block, block};
}

cv::Vec3d MultiCamIntrinsics::pmdRay(double x, double y) const noexcept {
  const cv::Vec3d r((x - cx) / fx, (y - cy) / fy, 1.0);
  return r / cv::norm(r);
}

void MultiCamIntrinsics::validate(const std::string& subject) const {
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(cx) || !std::isfinite(cy))
    throw Error(subject, "PMD intrinsics must have positive focal lengths");
  if (pmdSize.width < 2 || pmdSize.height < 2) throw Error(subject, "PMD image must be at least 2x2");
  if (block < 1) throw Error(subject, "registration block must be >= 1");
  if (offsetPx.x < 0 || offsetPx.y < 0 || offsetPx.x >= block || offsetPx.y >= block)
    throw Error(subject, "registration offset must be in [0, block)");
  if (colourSize.width < block * pmdSize.width + offsetPx.x || colourSize.height < block * pmdSize.height + offsetPx.y)
    throw Error(subject, "colour image smaller than the registered PMD grid");
}

double lookDownPitch(double heightM, double farSlantM, double vfovDeg) {
  if (!(heightM > 0) || !std::isfinite(heightM)) throw Error("multicam.heightM", "must be a positive number");
  if (!(farSlantM > heightM) || !std::isfinite(farSlantM))
    throw Error("multicam.farSlantM", "must be larger than the mounting height");
  if (!(vfovDeg > 0 && vfovDeg < 180)) throw Error("multicam.vfovDeg", "must be in (0, 180)");
  return std::asin(heightM / farSlantM) * 180.0 / M_PI + 0.5 * vfovDeg;
}

double verticalFov(double fy, int height) { return 2.0 * std::atan(0.5 * height / fy) * 180.0 / M_PI; }

const ParamTable<PmdValidityParams>& PmdValidityParams::table() {
  using P = PmdValidityParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("minAmplitude", &P::minAmplitude, Bounds::atLeast(0), "amplitude floor of a usable phase")
          .real("saturationLevel", &P::saturationLevel, Bounds::above(0), "a sample at or above this is clipped")
          .real("flyingJumpFraction", &P::flyingJumpFraction, Bounds::atLeast(0),
                "flying-pixel test: relative jump to both neighbours")
          .real("flyingJumpM", &P::flyingJumpM, Bounds::atLeast(0), "flying-pixel test: absolute jump (m)");
  return t;
}

void PmdValidityParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

PmdValidity pmdValidity(const cv::Mat* samples, const cv::Mat& amplitude, const cv::Mat& distance,
                        const PmdValidityParams& params, const std::string& subject) {
  params.validate();
  const cv::Size size = distance.size();
  requirePmdPlane(distance, size, subject, "PMD distance");
  requirePmdPlane(amplitude, size, subject, "PMD amplitude");
  for (int k = 0; k < 4; ++k) requirePmdPlane(samples[k], size, subject, "PMD sample");
  PmdValidity v;
  for (cv::Mat* m : {&v.valid, &v.weak, &v.saturated, &v.flying}) *m = cv::Mat::zeros(size, CV_8UC1);
  const auto at = [&](int j, int i) { return distance.at<float>(j, i); };
  // Along one axis: d strictly between its neighbours a, b, and far from the extrapolation of each
  // side (2a - a2, 2b - b2, from the pixels two steps away): a mixed pixel fits neither surface,
  // while a smooth oblique surface (far ground rows, where distances grow fast) fits both.
  const auto mixed = [&](float d, float a2, float a, float b, float b2) {
    if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(a2) || !std::isfinite(b2)) return false;
    const double jump = params.flyingJumpFraction * d + params.flyingJumpM;
    const bool inside = (a < d && d < b) || (b < d && d < a);
    return inside && std::abs(d - (2.0 * a - a2)) > jump && std::abs(d - (2.0 * b - b2)) > jump;
  };
  for (int j = 0; j < size.height; ++j)
    for (int i = 0; i < size.width; ++i) {
      const float d = at(j, i);
      bool sat = false;
      for (int k = 0; k < 4; ++k) {
        const float s = samples[k].at<float>(j, i);
        sat = sat || !(s > 0) || s >= params.saturationLevel;
      }
      const float a = amplitude.at<float>(j, i);
      const bool weak = !(a >= params.minAmplitude);
      bool fly = false;
      if (std::isfinite(d) && i > 1 && i + 2 < size.width)
        fly = mixed(d, at(j, i - 2), at(j, i - 1), at(j, i + 1), at(j, i + 2));
      if (!fly && std::isfinite(d) && j > 1 && j + 2 < size.height)
        fly = mixed(d, at(j - 2, i), at(j - 1, i), at(j + 1, i), at(j + 2, i));
      v.weak.at<std::uint8_t>(j, i) = weak ? 255 : 0;
      v.saturated.at<std::uint8_t>(j, i) = sat ? 255 : 0;
      v.flying.at<std::uint8_t>(j, i) = fly ? 255 : 0;
      const bool ok = std::isfinite(d) && !weak && !sat && !fly;
      v.valid.at<std::uint8_t>(j, i) = ok ? 255 : 0;
      v.weakCount += weak;
      v.saturatedCount += sat;
      v.flyingCount += fly;
      v.validCount += ok;
    }
  return v;
}

double flatGroundHeight(double r, double d, double heightM) noexcept { return heightM * (r - d) / r; }

double flatGroundDistance(double r, double h, double heightM) noexcept {
  const double g = std::sqrt(std::max(0.0, r * r - heightM * heightM));
  return g - g * h / heightM;
}

cv::Vec3d cameraToVehicle(const cv::Vec3d& p, const MultiCamMount& mount) noexcept {
  // Camera axes in the level vehicle frame: z_cam = +x, x_cam = -y, y_cam = -z; then pitch down
  // by theta about the vehicle's y axis (the optical axis goes to (cos theta, 0, -sin theta)).
  const double x = p[2], y = -p[0], z = -p[1];
  const double t = mount.pitchDeg * M_PI / 180.0;
  const double c = std::cos(t), s = std::sin(t);
  return {c * x + s * z, y, -s * x + c * z + mount.heightM};
}

cv::Mat idealFlatGroundRange(const MultiCamIntrinsics& in, const MultiCamMount& mount) {
  in.validate("multicam.intrinsics");
  checkMount(mount, "multicam.mount");
  cv::Mat r(in.pmdSize, CV_32FC1);
  for (int j = 0; j < in.pmdSize.height; ++j)
    for (int i = 0; i < in.pmdSize.width; ++i) {
      const cv::Vec3d v = cameraToVehicle(in.pmdRay(i + 0.5, j + 0.5), {0.0, mount.pitchDeg});
      r.at<float>(j, i) = v[2] < -1e-9 ? static_cast<float>(mount.heightM / -v[2]) : kNoPoint;
    }
  return r;
}

MultiCamPoints reconstructFlatGround(const cv::Mat& distance, const cv::Mat& valid, const FlatGroundReference& ref,
                                     const MultiCamIntrinsics& in, const MultiCamMount& mount,
                                     const std::string& distanceSource) {
  in.validate("multicam.intrinsics");
  checkMount(mount, "multicam.mount");
  const std::string refName = ref.source.empty() ? std::string("ground reference") : ref.source;
  if (ref.range.empty()) throw Error(refName, "missing flat-ground reference");
  requirePmdPlane(distance, in.pmdSize, distanceSource, "PMD distance");
  requirePmdPlane(ref.range, in.pmdSize, refName, "flat-ground reference");
  if (std::abs(ref.mount.heightM - mount.heightM) > kMountToleranceM ||
      std::abs(ref.mount.pitchDeg - mount.pitchDeg) > kMountToleranceDeg)
    throw Error(refName, "recorded at height " + std::to_string(ref.mount.heightM) + " m, pitch " +
                             std::to_string(ref.mount.pitchDeg) + " deg, but the frame's mount is " +
                             std::to_string(mount.heightM) + " m, " + std::to_string(mount.pitchDeg) +
                             " deg (a reference from another pose)");
  MultiCamPoints out = emptyPoints(in.pmdSize);
  const double H = mount.heightM;
  for (int j = 0; j < in.pmdSize.height; ++j)
    for (int i = 0; i < in.pmdSize.width; ++i) {
      const double r = ref.range.at<float>(j, i), d = distance.at<float>(j, i);
      if (!usable(valid, j, i) || !std::isfinite(d) || !(r > H) || !std::isfinite(r)) continue;
      const double h = flatGroundHeight(r, d, H);
      const double s = flatGroundDistance(r, h, H);
      // Only the horizontal azimuth of the ray is taken from the intrinsics (the text's "position
      // of the point projected into the imagery plane").
      const cv::Vec3d v = cameraToVehicle(in.pmdRay(i + 0.5, j + 0.5), {0.0, mount.pitchDeg});
      const double psi = std::atan2(v[1], v[0]);
      out.height.at<float>(j, i) = static_cast<float>(h);
      out.ground.at<float>(j, i) = static_cast<float>(s);
      out.points.at<cv::Vec3f>(j, i) =
          cv::Vec3f(static_cast<float>(s * std::cos(psi)), static_cast<float>(s * std::sin(psi)), static_cast<float>(h));
    }
  return out;
}

MultiCamPoints reconstructFromIntrinsics(const cv::Mat& distance, const cv::Mat& valid, const MultiCamIntrinsics& in,
                                         const MultiCamMount& mount, const std::string& distanceSource) {
  in.validate("multicam.intrinsics");
  checkMount(mount, "multicam.mount");
  requirePmdPlane(distance, in.pmdSize, distanceSource, "PMD distance");
  MultiCamPoints out = emptyPoints(in.pmdSize);
  for (int j = 0; j < in.pmdSize.height; ++j)
    for (int i = 0; i < in.pmdSize.width; ++i) {
      const double d = distance.at<float>(j, i);
      if (!usable(valid, j, i) || !std::isfinite(d)) continue;
      const cv::Vec3d p = cameraToVehicle(d * in.pmdRay(i + 0.5, j + 0.5), mount);
      out.points.at<cv::Vec3f>(j, i) = cv::Vec3f(p);
      out.height.at<float>(j, i) = static_cast<float>(p[2]);
      out.ground.at<float>(j, i) = static_cast<float>(std::hypot(p[0], p[1]));
    }
  return out;
}

}  // namespace sylva::calibration
