// Passive shading of a ray hit (sun + sky, cast shadows) shared by the camera renderer and later
// sensors (PMD/MultiCam colour, stereo): the radiometric model of sim/camera.hpp without the
// sensor. Active sources are added by the caller (their geometry depends on the sensor).
//
// Contract: shade(ray, hit) returns the per-band signal (white under the direct sun = 1), the
// hit's class, instance and material, its albedo factor (tint x texture) and the NIR response of
// the material under the 870 nm source (table column, for active lighting), and whether the sun
// is visible. Deterministic: the shadow ray's key derives from the primary ray's key. O(log n).
#pragma once

#include <array>
#include <cstdint>

#include "sylva/core/band.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/synth/scene.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::sim {

inline constexpr float kLeafTransmission = 0.35f;     // direct-sun fraction through a back-lit leaf
inline constexpr double kCanopyMultiScatter = 0.6;    // leaf-to-leaf multiple-scattering gain factor

struct ShadedSample {
  std::array<double, kBandCount> signal{};
  double albedo = 0.0;            // tint x texture factor applied to the material table values
  double ledNir = 0.0;            // table value (material, led, nir)
  SimClass cls = SimClass::Sky;
  synth::Material material = synth::Material::Sky;
  std::uint32_t instance = 0;
  float sunVisible = 0.0f;        // 1 = direct sun reaches the point (before the cosine)
  Vec3 point;
};

class Shader {
 public:
  Shader(const Scene& scene, const synth::BandTable& table, const synth::LightingSetup& light, std::uint64_t seed);
  // worldTexture: replace the per-ray (view-dependent) texture jitter of solid surfaces by a fine
  // world-space value-noise texture (4-5 cm lattice), identical from every viewpoint, so that two
  // views of a surface can be matched (stereo block matching). Off by default: camera output is
  // unchanged. Foliage keeps its per-ray texture (its leaf hits are per-ray draws anyway).
  void setWorldTexture(bool on) noexcept { worldTexture_ = on; }
  ShadedSample shade(const Ray& ray, const Hit& hit) const noexcept;
  ShadedSample sky(Vec3 dir) const noexcept;

 private:
  double shadowField(float x, float y) const noexcept;  // smooth 0..1 field for the "shadow" group
  const Scene& scene_;
  const synth::BandTable& table_;
  synth::LightingSetup light_;
  std::uint64_t seed_;
  Vec3 toSun_;
  double shadowThreshold_ = 2.0;  // field > threshold = in the large shadow (never when 2)
  bool worldTexture_ = false;
};

}  // namespace sylva::sim
