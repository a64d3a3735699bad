#include "sylva/sim/shading.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sylva/sim/camera.hpp"
#include "sylva/synth/sensor_model.hpp"

namespace sylva::sim {
namespace {

using synth::splitmix64;
using synth::unitFromBits;

bool porous(Shape s) { return s == Shape::PorousEllipsoid || s == Shape::PorousSlab; }

}  // namespace

Shader::Shader(const Scene& scene, const synth::BandTable& table, const synth::LightingSetup& light, std::uint64_t seed)
    : scene_(scene), table_(table), light_(light), seed_(seed), toSun_(scene.sun().toSun()) {
  if (light_.shadowCoverage > 0) {
    // Threshold = the (1 - coverage) quantile of the field over the terrain (sampled on a grid).
    const Terrain& T = scene_.terrain();
    const float ex = std::max(1.0f, (T.nx - 1) * T.cell), ey = std::max(1.0f, (T.ny - 1) * T.cell);
    std::vector<double> v;
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i) v.push_back(shadowField(T.x0 + (i + 0.5f) * ex / 64, T.y0 + (j + 0.5f) * ey / 64));
    std::sort(v.begin(), v.end());
    const auto k = static_cast<std::size_t>(std::clamp((1.0 - light_.shadowCoverage) * v.size(), 0.0, v.size() - 1.0));
    shadowThreshold_ = v[k];
  }
}

double Shader::shadowField(float x, float y) const noexcept {
  return 0.7 * valueNoise(seed_ ^ 0x5AD0ull, x, y, 14.0f) + 0.3 * valueNoise(seed_ ^ 0x5AD1ull, x, y, 5.0f);
}

ShadedSample Shader::sky(Vec3 dir) const noexcept {
  ShadedSample s;
  s.cls = SimClass::Sky;
  s.material = synth::Material::Sky;
  const double elev = std::asin(std::clamp(static_cast<double>(dir.z), -1.0, 1.0));
  const double t = 1.0 - std::clamp(elev / (M_PI / 2), 0.0, 1.0);  // 1 at the horizon
  const double g = 0.75 + 0.5 * t;
  for (int b = 0; b < kBandCount; ++b)
    s.signal[b] = light_.skyStrength * g * table_.value[static_cast<int>(synth::Material::Sky)][1][b];
  s.albedo = g;
  return s;
}

ShadedSample Shader::shade(const Ray& ray, const Hit& hit) const noexcept {
  ShadedSample s;
  const Vec3 p = ray.origin + ray.dir * hit.t;
  s.point = p;
  const Scene::Surface surf = scene_.surfaceAt(hit, p);
  const Primitive& prim = scene_.primitives()[hit.primitive];
  s.cls = surf.cls;
  s.material = surf.material;
  s.instance = surf.instance;
  const int m = static_cast<int>(surf.material);
  const Vec3 n = hit.normal;

  // Texture: leaf/blade-level variation for foliage, fine-grained ground, faint variation elsewhere.
  double texture = 1.0;
  if (porous(prim.shape)) {
    texture = 0.65 + 0.7 * unitFromBits(splitmix64(ray.key ^ 0x7E47ull));
  } else if (prim.shape == Shape::Triangle) {
    const double fine = worldTexture_ ? valueNoise(seed_ ^ 0x6E3ull, p.x, p.y, 0.04f) : unitFromBits(splitmix64(ray.key ^ 0x6E2ull));
    texture = 0.75 + 0.3 * valueNoise(seed_ ^ 0x6E0ull, p.x, p.y, 0.25f) + 0.2 * valueNoise(seed_ ^ 0x6E1ull, p.x, p.y, 2.0f) +
              (worldTexture_ ? 0.3 : 0.12) * (fine - 0.5);
  } else {
    texture = 0.94 + 0.12 * valueNoise(seed_ ^ surf.instance, p.x + p.z, p.y - p.z, 0.4f);
    // Fine texture on two skewed planes so that faces of any orientation get a 2D pattern.
    if (worldTexture_)
      texture += 0.35 * (0.5 * valueNoise(seed_ ^ 0x6E4ull ^ surf.instance, p.x + p.z, p.y - p.z, 0.05f) +
                         0.5 * valueNoise(seed_ ^ 0x6E5ull ^ surf.instance, p.y + p.z, p.x - p.z, 0.05f) - 0.5);
  }
  s.albedo = surf.tint * texture;
  s.ledNir = table_.value[m][2][static_cast<int>(Band::Nir)];

  // Direct sun: cosine, translucency of leaves lit from behind, shadow ray.
  float cosSun = dot(n, toSun_);
  const bool leaf = porous(prim.shape);
  double direct = 0.0;
  const bool bigShadow = light_.shadowCoverage > 0 && shadowField(p.x, p.y) > shadowThreshold_;
  if (!bigShadow && (cosSun > 0 || leaf)) {
    Ray shadow;
    shadow.origin = p + n * 0.01f;
    shadow.dir = toSun_;
    shadow.key = splitmix64(ray.key ^ 0x54AD0Bull);
    if (!scene_.occluded(shadow, 1e-3f, 1e4f)) {
      s.sunVisible = 1.0f;
      direct = cosSun > 0 ? cosSun : kLeafTransmission * -cosSun;
    }
  }
  const double skyView = 0.5 * (1.0 + n.z);
  for (int b = 0; b < kBandCount; ++b)
    s.signal[b] = s.albedo * (light_.sunStrength * direct * table_.value[m][0][b] +
                              light_.skyStrength * skyView * table_.value[m][1][b]);
  if (leaf) {
    // Multiple scattering between leaves (ignored by the single-bounce model above) brightens a
    // canopy most where leaves reflect most (NIR): gain 1 / (1 - kCanopyMultiScatter * rho_b).
    for (int b = 0; b < kBandCount; ++b)
      s.signal[b] /= 1.0 - kCanopyMultiScatter * std::min(0.9, table_.value[m][0][b]);
  }
  if (surf.material == synth::Material::Water) {
    // Schlick Fresnel reflection of the sky in the mirror direction (n up for a puddle).
    const double c = std::clamp(static_cast<double>(-dot(ray.dir, n)), 0.0, 1.0);
    const double F = 0.02 + 0.98 * std::pow(1.0 - c, 5.0);
    const Vec3 r = ray.dir - n * (2.0f * dot(ray.dir, n));
    const ShadedSample sk = sky(r);
    for (int b = 0; b < kBandCount; ++b) s.signal[b] += F * sk.signal[b];
  }
  return s;
}

}  // namespace sylva::sim
