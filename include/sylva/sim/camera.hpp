// Camera renderer of the simulator: a pinhole camera ray-cast into a sim::Scene.
//
// Contract
// - CameraModel: intrinsics fx, fy, cx, cy in pixels (pixel centres at integer + 0.5, i.e. the ray
//   of pixel (u, v) goes through ((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1)); no distortion.
//   pose maps the OpenCV camera frame (x right, y down, z forward) to the world (sim/geometry.hpp).
// - Radiometry (per channel b, units "white reflector under the direct sun = 1", as synth v1):
//     signal = albedo * (sun * V * max(0, n.s) * T[m][sun][b] + sky * (1 + n_z) / 2 * T[m][sky][b])
//              + [b = nir, active source] albedo * max(0, -n.d) * (dLed / max(r, 1))^2 * T[m][led][nir]
//   T = synth::BandTable (measured spectra), s = unit vector to the sun, V = 1 when the shadow ray
//   towards the sun is unblocked (porous foliage blocks it with its Beer-Lambert probability:
//   dappled light under crowns), sun/sky = synth::lightingSetup(lighting) strengths. Leaves lit
//   from behind get kLeafTransmission of the direct term (thin-leaf translucency); porous
//   (foliage) hits are multiplied by 1 / (1 - kCanopyMultiScatter * T[m][sun][b]) for the
//   leaf-to-leaf multiple scattering a single-bounce tracer misses. Water adds a
//   Schlick-Fresnel reflection of the sky. Sky pixels: T[sky][sky][b] * sky * (0.75 + 0.5 t),
//   t = 1 at the horizon, 0 at the zenith. Then synth::SensorModel (exposure, gain, shot/read
//   noise, clipping, 8/16-bit quantisation) with per-pixel noise from a hash of the ray key.
// - Lighting group "shadow": a large cloud/out-of-view shadow (smooth world-space field, the
//   group's shadowCoverage of the ground) removes the direct sun there.
// - Outputs: image (red, green, blue, nir; sourceMax 255 or 65535), depth = z in the camera frame
//   (metres, CV_32F, +inf for sky), classIds (CV_8U SimClass), instanceIds (CV_32S, 0 = sky),
//   vegetationMask (CV_8U 255 = grass/bush/canopy), sunlit (CV_32F 0/1 direct-sun visibility).
// - Deterministic for (scene, model, params, seed, frame) whatever the thread count: rows are
//   split with cv::parallel_for_, every random draw comes from the pixel's ray key.
// - Cost: one primary ray plus at most one shadow ray per pixel, O(pixels log primitives).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/sim/shading.hpp"
#include "sylva/synth/scene.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::sim {


struct CameraModel {
  int width = 640, height = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Pose pose;                                   // camera -> world
  // Square pixels, principal point at the image centre, horizontal field of view in degrees.
  static CameraModel fromFov(int width, int height, double hfovDeg);
  Ray pixelRay(double u, double v) const noexcept;  // u, v continuous pixel coordinates (key unset)
  void validate() const;                       // throws sylva::Error("camera.<field>", ...)
};

struct CameraParams {
  synth::Lighting lighting = synth::Lighting::Good;
  bool activeNir = false;             // 870 nm source at the camera, irradiance ∝ 1/r^2
  int bitDepth = 8;                   // 8 or 16
  double ledReferenceDistanceM = 4.0; // as synth::SceneParams
  double nirExposureWithLed = 0.5;    // as synth::SceneParams
  double maxDepthM = 500.0;           // rays beyond hit the sky
  // Frame index whose ray keys decide the porous-leaf draws (and leaf textures, shadow rays);
  // -1 = the rendered frame itself. Sensor noise always follows the rendered frame. Motion
  // sequences (sim/motion.hpp) fix it, so foliage that does not move renders the same leaves in
  // every frame, as a real static bush does, instead of a fresh turbid-medium sample.
  std::int64_t leafFrame = -1;
  bool worldTexture = false;          // view-independent fine texture (Shader::setWorldTexture; stereo)
  void validate() const;              // throws sylva::Error("camera.<field>", ...)
};

struct CameraFrame {
  MultispectralImage image;
  cv::Mat depth, classIds, instanceIds, vegetationMask, sunlit;
};

// Counter-based ray key of beam `index` of sensor `sensorTag` in frame `frame` (sensorTag: any
// constant distinguishing sensors, e.g. 'C' for the camera, 'L' for the lidar).
std::uint64_t rayKey(std::uint64_t seed, std::uint64_t sensorTag, std::uint64_t frame, std::uint64_t index) noexcept;
// Key of the camera's primary ray of pixel `index` in `frame` (honours params.leafFrame).
std::uint64_t cameraRayKey(const CameraParams& params, std::uint64_t seed, std::uint64_t frame, std::uint64_t index) noexcept;

CameraFrame renderCamera(const Scene& scene, const CameraModel& camera, const CameraParams& params,
                         const synth::BandTable& table, std::uint64_t seed, std::uint64_t frame = 0);

}  // namespace sylva::sim
