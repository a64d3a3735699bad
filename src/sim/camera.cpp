#include "sylva/sim/camera.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include "sylva/core/error.hpp"
#include "sylva/sim/shading.hpp"
#include "sylva/synth/sensor_model.hpp"

namespace sylva::sim {

using synth::splitmix64;

std::uint64_t rayKey(std::uint64_t seed, std::uint64_t sensorTag, std::uint64_t frame, std::uint64_t index) noexcept {
  const std::uint64_t stream = splitmix64(splitmix64(seed ^ 0xC0FFEE5117ull) ^ (sensorTag << 40) ^ (frame * 0x9E37ull));
  return splitmix64(stream + index * 0xD1B54A32D192ED03ull);
}

std::uint64_t cameraRayKey(const CameraParams& params, std::uint64_t seed, std::uint64_t frame, std::uint64_t index) noexcept {
  return rayKey(seed, 'C', params.leafFrame < 0 ? frame : static_cast<std::uint64_t>(params.leafFrame), index);
}

CameraModel CameraModel::fromFov(int width, int height, double hfovDeg) {
  CameraModel c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * hfovDeg * M_PI / 180.0);
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

Ray CameraModel::pixelRay(double u, double v) const noexcept {
  const Vec3 dc = normalized(Vec3{static_cast<float>((u - cx) / fx), static_cast<float>((v - cy) / fy), 1.0f});
  Ray r;
  r.origin = pose.t;
  r.dir = normalized(pose.rotate(dc));
  return r;
}

void CameraModel::validate() const {
  if (width < 1 || width > 16384) throw Error("camera.width", "must be in [1, 16384]");
  if (height < 1 || height > 16384) throw Error("camera.height", "must be in [1, 16384]");
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy))
    throw Error("camera.fx", "focal lengths must be positive");
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw Error("camera.cx", "principal point must be finite");
}

void CameraParams::validate() const {
  if (bitDepth != 8 && bitDepth != 16) throw Error("camera.bitDepth", "must be 8 or 16");
  if (!(ledReferenceDistanceM > 0) || !std::isfinite(ledReferenceDistanceM))
    throw Error("camera.ledReferenceDistanceM", "must be a positive number");
  if (!(nirExposureWithLed > 0) || !std::isfinite(nirExposureWithLed))
    throw Error("camera.nirExposureWithLed", "must be a positive number");
  if (!(maxDepthM > 1) || !std::isfinite(maxDepthM)) throw Error("camera.maxDepthM", "must be > 1");
  if (leafFrame < -1) throw Error("camera.leafFrame", "must be -1 (the rendered frame) or a frame index");
}

CameraFrame renderCamera(const Scene& scene, const CameraModel& camera, const CameraParams& params,
                         const synth::BandTable& table, std::uint64_t seed, std::uint64_t frame) {
  camera.validate();
  params.validate();
  const synth::LightingSetup light = synth::lightingSetup(params.lighting);
  const synth::SensorModel sensor = synth::SensorModel::make(params.bitDepth, light.exposure, light.gain,
                                                             params.activeNir ? params.nirExposureWithLed : 1.0);
  Shader shader(scene, table, light, seed);
  shader.setWorldTexture(params.worldTexture);
  const cv::Size size(camera.width, camera.height);
  std::array<cv::Mat, kBandCount> planes;
  for (cv::Mat& p : planes) p.create(size, CV_32F);
  CameraFrame out;
  out.depth.create(size, CV_32F);
  out.classIds.create(size, CV_8U);
  out.instanceIds.create(size, CV_32S);
  out.vegetationMask.create(size, CV_8U);
  out.sunlit.create(size, CV_32F);
  const Mat3 Rinv = camera.pose.R.transposed();
  const double ledRef2 = params.ledReferenceDistanceM * params.ledReferenceDistanceM;
  const float maxDepth = static_cast<float>(params.maxDepthM);

  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      std::array<float*, kBandCount> band{};
      for (int b = 0; b < kBandCount; ++b) band[b] = planes[b].ptr<float>(y);
      float* dep = out.depth.ptr<float>(y);
      std::uint8_t* cls = out.classIds.ptr<std::uint8_t>(y);
      std::int32_t* ins = out.instanceIds.ptr<std::int32_t>(y);
      std::uint8_t* veg = out.vegetationMask.ptr<std::uint8_t>(y);
      float* lit = out.sunlit.ptr<float>(y);
      for (int x = 0; x < size.width; ++x) {
        const std::uint64_t index = static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(size.width) + x;
        Ray ray = camera.pixelRay(x + 0.5, y + 0.5);
        ray.key = cameraRayKey(params, seed, frame, index);
        const std::uint64_t noiseKey = params.leafFrame < 0 ? ray.key : rayKey(seed, 'C', frame, index);
        const Hit hit = scene.intersect(ray, 1e-3f, maxDepth);
        ShadedSample s;
        if (hit.hit()) {
          s = shader.shade(ray, hit);
          if (params.activeNir) {
            // 870 nm source at the camera: cosine at the surface, inverse square of the range.
            const double r = std::max(1.0, static_cast<double>(hit.t));
            const double cosView = std::max(0.0f, -dot(hit.normal, ray.dir));
            s.signal[static_cast<int>(Band::Nir)] += s.albedo * cosView * ledRef2 / (r * r) * s.ledNir;
          }
          dep[x] = hit.t * (Rinv * ray.dir).z;
        } else {
          s = shader.sky(ray.dir);
          dep[x] = kNoHit;
        }
        for (int b = 0; b < kBandCount; ++b) {
          const double z = synth::normalFromBits(splitmix64(noiseKey + 0x632BE59BD9B4E019ull * (b + 1)));
          band[b][x] = static_cast<float>(sensor.toDigitalNumber(s.signal[b], b, z));
        }
        cls[x] = static_cast<std::uint8_t>(s.cls);
        ins[x] = static_cast<std::int32_t>(s.instance);
        veg[x] = isVegetationClass(s.cls) ? 255 : 0;
        lit[x] = s.sunVisible;
      }
    }
  });
  out.image = MultispectralImage(size, sensor.fullScale);
  for (int b = 0; b < kBandCount; ++b) out.image.setBand(static_cast<Band>(b), planes[b]);
  return out;
}

}  // namespace sylva::sim
