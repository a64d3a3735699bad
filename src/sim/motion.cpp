// Wind-driven vegetation motion, camera vibration and motion ground truth (sim/motion.hpp).
#include "sylva/sim/motion.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <unordered_map>

#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/synth/sensor_model.hpp"

namespace sylva::sim {
namespace {

using synth::normalFromBits;
using synth::splitmix64;
using synth::unitFromBits;

bool finitePositive(double v) { return std::isfinite(v) && v > 0; }

// Bounding box of a primitive at rest (ellipsoids bounded by their largest horizontal radius).
void primitiveBox(const Primitive& p, Vec3& lo, Vec3& hi) {
  switch (p.shape) {
    case Shape::Triangle:
      lo = vmin(vmin(p.a, p.b), p.c);
      hi = vmax(vmax(p.a, p.b), p.c);
      return;
    case Shape::Capsule: {
      const Vec3 r{p.radius, p.radius, p.radius};
      lo = vmin(p.a, p.b) - r;
      hi = vmax(p.a, p.b) + r;
      return;
    }
    case Shape::Box:
    case Shape::Ellipsoid:
    case Shape::PorousEllipsoid: {
      const float rxy = p.shape == Shape::Box ? std::sqrt(p.b.x * p.b.x + p.b.y * p.b.y) : std::max(p.b.x, p.b.y);
      lo = p.a - Vec3{rxy, rxy, p.b.z};
      hi = p.a + Vec3{rxy, rxy, p.b.z};
      return;
    }
    case Shape::Disc:
      lo = p.a - Vec3{p.b.x, p.b.y, 0};
      hi = p.a + Vec3{p.b.x, p.b.y, 0};
      return;
    case Shape::PorousSlab:
      lo = p.a;
      hi = p.b;
      return;
  }
}

// Per-class motion constants (see the header contract).
struct ClassMotion {
  float compliance;
  double fLo, fHi;  // natural frequency range, Hz
};
ClassMotion classMotion(SimClass c) {
  switch (c) {
    case SimClass::Bush: return {0.2f, 1.5, 3.0};
    case SimClass::TreeCanopy: return {0.08f, 0.4, 0.9};
    default: return {0.35f, 1.0, 2.5};  // grass, tall grass, corn
  }
}

constexpr double kFlutter = 0.3;        // jet-turbulence flutter relative to the steady bend
constexpr double kFlutterRiseS = 0.1;   // flutter envelope rise time after switch-on

double stepResponse(double tau, double w, double zeta) {
  if (tau <= 0) return 0.0;
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  return 1.0 - std::exp(-zeta * w * tau) * (std::cos(wd * tau) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * tau));
}

}  // namespace

void BlowerParams::validate() const {
  if (!std::isfinite(forwardM) || std::fabs(forwardM) > 10) throw Error("wind.blower.forwardM", "must be within +-10 m");
  if (!std::isfinite(heightM) || heightM < 0 || heightM > 5) throw Error("wind.blower.heightM", "must be in [0, 5] m");
  if (!std::isfinite(halfWidthM) || halfWidthM < 0 || halfWidthM > 5) throw Error("wind.blower.halfWidthM", "must be in [0, 5] m");
  if (!std::isfinite(halfHeightM) || halfHeightM < 0 || halfHeightM > 5) throw Error("wind.blower.halfHeightM", "must be in [0, 5] m");
  if (!(spreadDeg > 0 && spreadDeg < 60)) throw Error("wind.blower.spreadDeg", "must be in (0, 60) degrees");
  if (!finitePositive(referenceM)) throw Error("wind.blower.referenceM", "must be positive");
}

void WindParams::validate() const {
  if (startFrame < 0) throw Error("wind.startFrame", "must be >= 0");
  if (!finitePositive(durationS)) throw Error("wind.durationS", "must be positive");
  if (!std::isfinite(strength) || strength < 0 || strength > 10) throw Error("wind.strength", "must be in [0, 10]");
  blower.validate();
}

void VibrationParams::validate() const {
  if (!std::isfinite(rotationMrad) || rotationMrad < 0 || rotationMrad > 50) throw Error("vibration.rotationMrad", "must be in [0, 50]");
  if (!std::isfinite(translationM) || translationM < 0 || translationM > 0.1) throw Error("vibration.translationM", "must be in [0, 0.1]");
}

void MotionParams::validate() const {
  if (!(fps > 0 && fps <= 1000)) throw Error("motion.fps", "must be in (0, 1000]");
  if (!finitePositive(movedThresholdM)) throw Error("motion.movedThresholdM", "must be positive");
  wind.validate();
  vibration.validate();
}

Pose vibrationOffset(const VibrationParams& params, std::uint64_t seed, int frame) noexcept {
  if (!params.enabled) return Pose{};
  const std::uint64_t h = splitmix64(splitmix64(seed ^ 0x71B3A710Full) + static_cast<std::uint64_t>(frame) * 0x9E3779B97F4A7C15ull);
  auto n = [&](int j) { return static_cast<float>(normalFromBits(splitmix64(h + static_cast<std::uint64_t>(j) * 0xD1B54A32D192ED03ull))); };
  const float s = static_cast<float>(params.rotationMrad * 1e-3), st = static_cast<float>(params.translationM);
  Pose p;
  p.R = Mat3::rotZ(s * n(0)) * Mat3::rotY(s * n(1)) * Mat3::rotX(s * n(2));
  p.t = {st * n(3), st * n(4), st * n(5)};
  return p;
}

double PlantOscillator::response(double t, double t0, double t1) const noexcept {
  double u = stepResponse(t - t0, omega, zeta) - stepResponse(t - t1, omega, zeta);
  const double tau = t - t0;
  if (tau > 0) {
    double env;
    if (t <= t1) env = 1.0 - std::exp(-tau / kFlutterRiseS);
    else env = (1.0 - std::exp(-(t1 - t0) / kFlutterRiseS)) * std::exp(-zeta * omega * (t - t1));
    u += kFlutter * env * std::sin(flutterOmega * tau + flutterPhase);
  }
  return u;
}

WindAnimator::WindAnimator(const Scene& rest, const MotionParams& params, const Pose& robot, std::uint64_t seed)
    : rest_(rest), params_(params) {
  params_.validate();
  const BlowerParams& bp = params_.wind.blower;
  blower_ = robot * Pose{Mat3{}, {static_cast<float>(bp.forwardM), 0.0f, static_cast<float>(bp.heightM)}};
  t0_ = params_.timeOfFrame(params_.wind.startFrame);
  t1_ = t0_ + params_.wind.durationS;
  const std::vector<Primitive>& prims = rest_.primitives();
  plantOf_.assign(prims.size(), -1);
  if (!params_.wind.enabled) return;

  // Group the primitives of every instance; an instance with a vegetation primitive is a plant.
  struct Acc {
    Vec3 lo{kNoHit, kNoHit, kNoHit}, hi{-kNoHit, -kNoHit, -kNoHit};        // whole instance
    Vec3 mlo{kNoHit, kNoHit, kNoHit}, mhi{-kNoHit, -kNoHit, -kNoHit};      // its movable part
    SimClass cls = SimClass::Grass;
    float slabHeight = 0;
    bool vegetation = false;
  };
  std::unordered_map<std::uint32_t, std::size_t> index;
  std::vector<Acc> acc;
  std::vector<std::uint32_t> instances;
  for (const Primitive& p : prims) {
    if (p.shape == Shape::Triangle) continue;  // terrain
    auto [it, fresh] = index.emplace(p.instance, acc.size());
    if (fresh) {
      acc.emplace_back();
      instances.push_back(p.instance);
    }
    Acc& a = acc[it->second];
    Vec3 lo, hi;
    primitiveBox(p, lo, hi);
    a.lo = vmin(a.lo, lo);
    a.hi = vmax(a.hi, hi);
    if (isVegetationClass(p.cls)) {
      a.vegetation = true;
      a.cls = p.cls;
      a.mlo = vmin(a.mlo, lo);
      a.mhi = vmax(a.mhi, hi);
      if (p.shape == Shape::PorousSlab) a.slabHeight = p.radius;
    }
  }
  // Plants in first-appearance order of their instances in the (deterministic) primitive list.
  std::vector<int> plantOfAcc(acc.size(), -1);
  const Vec3 outlet = blower_.t;
  const Vec3 axis = blower_.rotate({1, 0, 0});
  const Vec3 lateral = blower_.rotate({0, 1, 0});
  // Streamlines of the spreading jet radiate from a virtual origin behind the outlet array.
  const float virtualBack = static_cast<float>(bp.halfWidthM / std::tan(bp.spreadDeg * M_PI / 180.0));
  for (std::size_t k = 0; k < acc.size(); ++k) {
    const Acc& a = acc[k];
    if (!a.vegetation) continue;
    PlantMotion pm;
    pm.instance = instances[k];
    pm.cls = a.cls;
    const float cx = 0.5f * (a.lo.x + a.hi.x), cy = 0.5f * (a.lo.y + a.hi.y);
    pm.base = {cx, cy, rest_.terrain().heightAt(cx, cy)};
    pm.height = a.slabHeight > 0 ? a.slabHeight : std::max(0.05f, a.hi.z - pm.base.z);
    const Vec3 exposure{std::clamp(outlet.x, a.mlo.x, a.mhi.x), std::clamp(outlet.y, a.mlo.y, a.mhi.y),
                        std::clamp(outlet.z, a.mlo.z, a.mhi.z)};
    const Vec3 rel = exposure - outlet;
    const float along = dot(rel, axis), side = dot(rel, lateral);
    Vec3 d = axis * (std::max(along, 0.0f) + virtualBack) + lateral * side;
    d.z = 0;
    pm.dir = normalized(d);
    const ClassMotion cm = classMotion(a.cls);
    pm.amplitude = static_cast<float>(params_.wind.strength * cm.compliance * pm.height * jetFactor(exposure));
    const std::uint64_t h = splitmix64(splitmix64(seed ^ 0x3A1DB10Eull) + static_cast<std::uint64_t>(pm.instance) * 0x9E3779B97F4A7C15ull);
    auto uni = [&](int j, double lo, double hi) { return lo + (hi - lo) * unitFromBits(splitmix64(h + static_cast<std::uint64_t>(j))); };
    pm.oscillator.omega = 2 * M_PI * uni(0, cm.fLo, cm.fHi);
    pm.oscillator.zeta = uni(1, 0.08, 0.2);
    pm.oscillator.flutterOmega = 2 * M_PI * uni(2, 3.0, 7.0);
    pm.oscillator.flutterPhase = uni(3, 0.0, 2 * M_PI);
    plantOfAcc[k] = static_cast<int>(plants_.size());
    plants_.push_back(pm);
  }
  for (std::size_t i = 0; i < prims.size(); ++i) {
    const Primitive& p = prims[i];
    if (!isVegetationClass(p.cls) || p.shape == Shape::Triangle) continue;
    plantOf_[i] = plantOfAcc[index.at(p.instance)];
  }
}

double WindAnimator::jetFactor(Vec3 worldPoint) const noexcept {
  const BlowerParams& bp = params_.wind.blower;
  const Vec3 q = blower_.inverse().apply(worldPoint);
  if (q.x < 0) return 0.0;
  const double s = 0.05 + q.x * std::tan(bp.spreadDeg * M_PI / 180.0);
  const double ey = std::max(0.0, std::fabs(q.y) - bp.halfWidthM), ez = std::max(0.0, std::fabs(q.z) - bp.halfHeightM);
  return 1.0 / (1.0 + q.x / bp.referenceM) * std::exp(-(ey * ey + ez * ez) / (2 * s * s));
}

double WindAnimator::response(int plant, double t) const noexcept {
  if (plant < 0 || !params_.wind.enabled) return 0.0;
  return plants_[static_cast<std::size_t>(plant)].oscillator.response(t, t0_, t1_);
}

namespace {
float relHeight2(float z, const PlantMotion& pm) {
  const float r = std::clamp((z - pm.base.z) / pm.height, 0.0f, 1.0f);
  return r * r;
}
}  // namespace

Vec3 WindAnimator::unitMotion(std::uint32_t primitive, Vec3 point, double t) const noexcept {
  const int plant = plantOf_[primitive];
  if (plant < 0) return {};
  const PlantMotion& pm = plants_[static_cast<std::size_t>(plant)];
  const Primitive& p = rest_.primitives()[primitive];
  const Vec3 tip = pm.dir * pm.amplitude;
  switch (p.shape) {
    case Shape::Ellipsoid:
    case Shape::PorousEllipsoid: return tip * relHeight2(p.a.z, pm);
    case Shape::Capsule: {
      const float u = static_cast<float>(response(plant, t));
      const Vec3 ka = tip * relHeight2(p.a.z, pm), kb = tip * relHeight2(p.b.z, pm);
      const Vec3 a = p.a + ka * u, b = p.b + kb * u;
      const Vec3 ab = b - a;
      const float len2 = dot(ab, ab);
      const float s = len2 > 0 ? std::clamp(dot(point - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
      return ka * (1 - s) + kb * s;
    }
    case Shape::PorousSlab: {
      const float u = static_cast<float>(response(plant, t));
      const float H = p.radius;
      // Relative height from the terrain under the rest position (one fixed-point step).
      const Terrain& T = rest_.terrain();
      float r = std::clamp((point.z - T.heightAt(point.x, point.y)) / H, 0.0f, 1.0f);
      const Vec3 sway = tip * u;
      const float rx = point.x - sway.x * r * r, ry = point.y - sway.y * r * r;
      r = std::clamp((point.z - T.heightAt(rx, ry)) / H, 0.0f, 1.0f);
      return tip * (r * r);
    }
    default: return {};
  }
}

Vec3 WindAnimator::pointAt(std::uint32_t primitive, Vec3 point, double t, double t2) const noexcept {
  const int plant = plantOf_[primitive];
  if (plant < 0) return point;
  return point + unitMotion(primitive, point, t) * static_cast<float>(response(plant, t2) - response(plant, t));
}

Vec3 WindAnimator::restPoint(std::uint32_t primitive, Vec3 point, double t) const noexcept {
  const int plant = plantOf_[primitive];
  if (plant < 0) return point;
  return point - unitMotion(primitive, point, t) * static_cast<float>(response(plant, t));
}

Scene WindAnimator::sceneAt(double t) const {
  Scene scene = rest_;
  if (!params_.wind.enabled || plants_.empty()) return scene;
  std::vector<double> u(plants_.size());
  for (std::size_t k = 0; k < plants_.size(); ++k) u[k] = response(static_cast<int>(k), t);
  std::vector<Primitive> prims = rest_.primitives();
  for (std::size_t i = 0; i < prims.size(); ++i) {
    const int plant = plantOf_[i];
    if (plant < 0) continue;
    const PlantMotion& pm = plants_[static_cast<std::size_t>(plant)];
    const Vec3 tip = pm.dir * static_cast<float>(pm.amplitude * u[static_cast<std::size_t>(plant)]);
    Primitive& p = prims[i];
    switch (p.shape) {
      case Shape::Ellipsoid:
      case Shape::PorousEllipsoid: p.a = p.a + tip * relHeight2(p.a.z, pm); break;
      case Shape::Capsule: {
        const Vec3 a = p.a + tip * relHeight2(p.a.z, pm), b = p.b + tip * relHeight2(p.b.z, pm);
        p.a = a;
        p.b = b;
        break;
      }
      case Shape::PorousSlab: p.sway = {tip.x, tip.y, 0.0f}; break;
      default: break;
    }
  }
  scene.refit(std::move(prims));
  return scene;
}

MotionTruth renderMotionTruth(const Scene& scene, const WindAnimator& animator, const MotionParams& motion,
                              const CameraModel& camera, const CameraModel& nextCamera, const CameraParams& params,
                              std::uint64_t seed, int frame) {
  camera.validate();
  nextCamera.validate();
  params.validate();
  motion.validate();
  const cv::Size size(camera.width, camera.height);
  MotionTruth out;
  out.flow.create(size, CV_32FC2);
  out.windStep.create(size, CV_32F);
  out.windOffset.create(size, CV_32F);
  out.moved.create(size, CV_8U);
  const double t = motion.timeOfFrame(frame), t2 = motion.timeOfFrame(frame + 1);
  const Mat3 Rn = nextCamera.pose.R.transposed();
  const Vec3 tn = nextCamera.pose.t;
  const float maxDepth = static_cast<float>(params.maxDepthM);
  const float threshold = static_cast<float>(motion.movedThresholdM);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      cv::Vec2f* flow = out.flow.ptr<cv::Vec2f>(y);
      float* step = out.windStep.ptr<float>(y);
      float* offset = out.windOffset.ptr<float>(y);
      std::uint8_t* moved = out.moved.ptr<std::uint8_t>(y);
      for (int x = 0; x < size.width; ++x) {
        const std::uint64_t index = static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(size.width) + x;
        Ray ray = camera.pixelRay(x + 0.5, y + 0.5);
        ray.key = cameraRayKey(params, seed, static_cast<std::uint64_t>(frame), index);
        const Hit hit = scene.intersect(ray, 1e-3f, maxDepth);
        Vec3 c;  // the point (or direction at infinity) in frame k + 1's camera
        float s = 0, o = 0;
        if (hit.hit()) {
          const Vec3 p = ray.origin + ray.dir * hit.t;
          const Vec3 p2 = animator.pointAt(hit.primitive, p, t, t2);
          s = norm(p2 - p);
          o = norm(p - animator.restPoint(hit.primitive, p, t));
          c = Rn * (p2 - tn);
        } else {
          c = Rn * ray.dir;
        }
        if (c.z > 1e-6f) {
          flow[x] = cv::Vec2f(static_cast<float>(nextCamera.fx * c.x / c.z + nextCamera.cx - (x + 0.5)),
                              static_cast<float>(nextCamera.fy * c.y / c.z + nextCamera.cy - (y + 0.5)));
        } else {
          flow[x] = cv::Vec2f(std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::quiet_NaN());
        }
        step[x] = s;
        offset[x] = o;
        moved[x] = s > threshold ? 255 : 0;
      }
    }
  });
  return out;
}

void writeFlo(const std::filesystem::path& path, const cv::Mat& flow) {
  static_assert(std::endian::native == std::endian::little, ".flo files are little-endian");
  if (flow.type() != CV_32FC2) throw Error(path.string(), "flow must be CV_32FC2");
  std::string bytes(12 + flow.total() * 8, '\0');
  const float magic = 202021.25f;
  const std::int32_t w = flow.cols, h = flow.rows;
  std::memcpy(bytes.data(), &magic, 4);
  std::memcpy(bytes.data() + 4, &w, 4);
  std::memcpy(bytes.data() + 8, &h, 4);
  for (int y = 0; y < flow.rows; ++y)
    std::memcpy(bytes.data() + 12 + static_cast<std::size_t>(y) * flow.cols * 8, flow.ptr(y), static_cast<std::size_t>(flow.cols) * 8);
  io::writeFileAtomic(path, bytes);
}

cv::Mat flowToColor(const cv::Mat& flow, double maxPx) {
  cv::Mat hsv(flow.size(), CV_8UC3);
  for (int y = 0; y < flow.rows; ++y) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
    cv::Vec3b* o = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < flow.cols; ++x) {
      const float dx = f[x][0], dy = f[x][1];
      if (!std::isfinite(dx) || !std::isfinite(dy)) {
        o[x] = cv::Vec3b(0, 0, 0);
        continue;
      }
      const double ang = std::atan2(dy, dx);  // -pi..pi
      const double mag = std::min(1.0, std::hypot(dx, dy) / maxPx);
      o[x] = cv::Vec3b(static_cast<std::uint8_t>((ang < 0 ? ang + 2 * M_PI : ang) / (2 * M_PI) * 179.0),
                       static_cast<std::uint8_t>(255.0 * mag), 255);
    }
  }
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr;
}

}  // namespace sylva::sim
