// Wind-driven vegetation motion and camera vibration of the simulator (dissertation §7.3-7.4),
// with per-pixel motion ground truth.
//
// Contract
// - Blower (§7.3): an array of outlets at the robot's front (six 7 cm pipes 30 cm apart at
//   ~0.85 m, some bent down 30°), blowing along the robot's +x. Its jet at a point ahead is
//   described by the distance x along the blow axis and the lateral / vertical offsets y, z
//   from the outlet array; jet factor
//     g = 1 / (1 + x / referenceM) * exp(-ey^2 / 2s^2) * exp(-ez^2 / 2s^2),
//     s = 0.05 m + x tan(spreadDeg),  ey = max(0, |y| - halfWidth), ez = max(0, |z| - halfHeight)
//   (dynamic pressure of a plane turbulent jet falls as 1/x; the jet widens linearly), g = 0
//   behind the outlets (x < 0). Each plant is evaluated at its point nearest to the outlet centre.
// - Plants: the primitives of one instance with a vegetation class (grass incl. tall grass and
//   corn, bush, tree canopy). Tree trunks and branches, and every other class, are rigid.
//   A plant of height H (terrain at its footprint centre to its top) gets the tip amplitude
//     A = strength * compliance(class) * H * g          (metres)
//   with compliance grass 0.35, bush 0.2, tree canopy 0.08 (a crown sways lightly), and moves a
//   material point at height h above its base by  D(h, t) = dir * A * u(t) * clamp(h / H, 0, 1)^2
//   (quadratic cantilever bending profile), dir = horizontal unit vector from the outlet to the
//   plant. u(t) is a damped oscillator (natural frequency f, damping ratio zeta) driven by the
//   blow (on at t0 = startFrame / fps, off at t1 = t0 + durationS):
//     u(t) = s(t - t0) - s(t - t1) + flutter(t),
//     s(tau) = 1 - exp(-zeta w tau) (cos(wd tau) + zeta / sqrt(1 - zeta^2) sin(wd tau)), tau >= 0
//   (exact step response; the blow's end is the superposed negative step, so after t1 the plant
//   rings down as a free damped oscillation), flutter = 0.3 sin(wf (t - t0) + phi) times an
//   envelope rising with 0.1 s during the blow and decaying with zeta w after it (jet turbulence).
//   f, zeta, wf, phi per plant from a hash of (seed, instance): grass f 1.0-2.5 Hz, bush
//   1.5-3.0 Hz, canopy 0.4-0.9 Hz; zeta 0.08-0.2; flutter 3-7 Hz. u = 0 before the blow.
// - Geometry per frame: porous ellipsoids and ellipsoids translate by D at their centre,
//   capsules move both end points by D (a stalk stays straight and pivots about its base),
//   porous slabs (grass) get Primitive::sway = dir * A * u(t) (shear with the same profile).
//   WindAnimator::sceneAt() copies the rest scene with displaced primitives and refits its BVH
//   (Scene::refit), so primitive indices are the same in every frame.
// - Camera vibration (§7.4): the running engine shakes the halted robot; per frame the robot
//   body gets independent small rotations (roll, pitch, yaw ~ N(0, sigma)) and a translation
//   ~ N(0, sigma_t) about its origin, from a hash of (seed, frame). Camera and lidar share it.
//   In the image this is the shift (dx, dy) and rotation theta of eq. 7.4's model.
// - Motion truth of camera frame k (renderMotionTruth): per pixel the forward flow to frame
//   k + 1 (pixels; the visible material point moved by the wind and re-projected with frame
//   k + 1's camera, so it includes the vibration; sky pixels: rotation only), the wind-only 3D
//   displacement of that point between k and k + 1 (metres) and from its rest position, and the
//   "moved" mask (255 where the wind moved the point by more than movedThresholdM between k
//   and k + 1). Rigid surfaces have exactly zero wind displacement.
// - Everything is deterministic for (scene, params, seed) and independent of the thread count.
// - Cost: sceneAt O(primitives) + the refit; renderMotionTruth one primary ray per pixel.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "sylva/sim/camera.hpp"
#include "sylva/sim/geometry.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::sim {

struct BlowerParams {
  // Outlet array centre in the robot frame (x forward, y left, z up; origin on the ground under
  // the lidar). AMOR is 2.5 m long: the front is 1.25 m ahead of its centre.
  double forwardM = 1.25, heightM = 0.85;
  double halfWidthM = 0.75;   // six outlets 30 cm apart (1.5 m) across the front
  double halfHeightM = 0.3;   // straight pipes plus pipes bent down 30°
  double spreadDeg = 12.0;    // jet half-angle of spread
  double referenceM = 1.0;    // distance at which the jet's pressure has halved
  void validate() const;      // throws sylva::Error("wind.blower.<field>", ...)
};

struct WindParams {
  bool enabled = false;
  int startFrame = 5;         // blower switched on at this frame (frames before: still air)
  double durationS = 5.0;     // §7.3: 5 to 10 s per halt
  double strength = 1.0;      // scales every plant's amplitude
  BlowerParams blower;
  void validate() const;      // throws sylva::Error("wind.<field>", ...)
};

struct VibrationParams {
  bool enabled = false;
  double rotationMrad = 1.0;  // sigma of roll, pitch and yaw per frame (1 mrad ≈ 0.46 px at 70° hfov, 640 px)
  double translationM = 0.0005;  // sigma per axis
  void validate() const;      // throws sylva::Error("vibration.<field>", ...)
};

struct MotionParams {
  WindParams wind;
  VibrationParams vibration;
  double fps = 30.0;              // MultiCam frame rate (§7.4)
  double movedThresholdM = 0.001; // "moved" mask: wind displacement between frames above this
  bool active() const noexcept { return wind.enabled || vibration.enabled; }
  double timeOfFrame(int frame) const noexcept { return frame / fps; }
  void validate() const;          // throws sylva::Error("motion.<field>", ...)
};

// Vibration offset of frame k: apply as robot * offset (robot frame -> world).
Pose vibrationOffset(const VibrationParams& params, std::uint64_t seed, int frame) noexcept;

// Damped-oscillator response u(t) of one plant (see the contract).
struct PlantOscillator {
  double omega = 0, zeta = 0.1, flutterOmega = 0, flutterPhase = 0;
  double response(double t, double t0, double t1) const noexcept;
};

struct PlantMotion {
  std::uint32_t instance = 0;
  SimClass cls = SimClass::Grass;
  Vec3 base;              // footprint centre on the terrain
  float height = 0;       // H, metres
  Vec3 dir{1, 0, 0};      // horizontal blow direction at the plant
  float amplitude = 0;    // A, tip displacement at u = 1, metres
  PlantOscillator oscillator;
};

class WindAnimator {
 public:
  // `rest` must outlive the animator. `robot` = the halted robot's pose (robot -> world).
  WindAnimator(const Scene& rest, const MotionParams& params, const Pose& robot, std::uint64_t seed);

  const std::vector<PlantMotion>& plants() const noexcept { return plants_; }
  // Plant of a primitive (index into plants()), or -1 when the primitive is rigid.
  int plantOf(std::uint32_t primitive) const noexcept { return plantOf_[primitive]; }
  double response(int plant, double t) const noexcept;   // u(t); 0 when the wind is off
  Pose blowerPose() const noexcept { return blower_; }  // outlet centre, x = blow axis (world)

  // The scene at time t (rest scene when the wind is off or before the blow).
  Scene sceneAt(double t) const;
  // Position at time t2 of the material point that is at `point` on `primitive` at time t
  // (the scene of time t). Rigid primitives: `point`.
  Vec3 pointAt(std::uint32_t primitive, Vec3 point, double t, double t2) const noexcept;
  // Rest position (before the blow) of that material point.
  Vec3 restPoint(std::uint32_t primitive, Vec3 point, double t) const noexcept;
  // The jet factor g at a world point (0 behind the outlets).
  double jetFactor(Vec3 worldPoint) const noexcept;

 private:
  Vec3 unitMotion(std::uint32_t primitive, Vec3 point, double t) const noexcept;  // K: displacement = u(t) K
  const Scene& rest_;
  MotionParams params_;
  Pose blower_;
  std::vector<PlantMotion> plants_;
  std::vector<int> plantOf_;
  double t0_ = 0, t1_ = 0;
};

struct MotionTruth {
  cv::Mat flow;           // CV_32FC2 (dx, dy) pixels, frame k -> k + 1
  cv::Mat windStep;       // CV_32F metres: wind displacement of the visible point between k and k + 1
  cv::Mat windOffset;     // CV_32F metres: wind displacement of the visible point from rest at k
  cv::Mat moved;          // CV_8U 255 where windStep > movedThresholdM
};

// Motion truth of camera frame k: `scene` = animator.sceneAt(t of k), `camera` = frame k's camera,
// `nextCamera` = frame k + 1's. Rays are the camera's primary rays (cameraRayKey with `params`),
// so each pixel sees the point renderCamera shaded. Sky pixels: flow of the direction at infinity.
MotionTruth renderMotionTruth(const Scene& scene, const WindAnimator& animator, const MotionParams& motion,
                              const CameraModel& camera, const CameraModel& nextCamera, const CameraParams& params,
                              std::uint64_t seed, int frame);

// Middlebury .flo (magic 202021.25, int32 width, height, then float32 dx dy per pixel, row major,
// little-endian), readable by cv::readOpticalFlow. Written atomically.
void writeFlo(const std::filesystem::path& path, const cv::Mat& flow);
// Colour coding of a flow field for pictures (hue = direction, saturation = magnitude / maxPx).
cv::Mat flowToColor(const cv::Mat& flow, double maxPx);

}  // namespace sylva::sim
