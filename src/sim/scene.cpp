// Scene geometry: ray/primitive intersection, porous volumes, BVH.
#include "sylva/sim/scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "sylva/core/error.hpp"
#include "sylva/synth/sensor_model.hpp"

namespace sylva::sim {

Mat3 Mat3::rotZ(float rad) noexcept {
  const float c = std::cos(rad), s = std::sin(rad);
  Mat3 r;
  r.m[0][0] = c; r.m[0][1] = -s; r.m[1][0] = s; r.m[1][1] = c;
  return r;
}
Mat3 Mat3::rotY(float rad) noexcept {
  const float c = std::cos(rad), s = std::sin(rad);
  Mat3 r;
  r.m[0][0] = c; r.m[0][2] = s; r.m[2][0] = -s; r.m[2][2] = c;
  return r;
}
Mat3 Mat3::rotX(float rad) noexcept {
  const float c = std::cos(rad), s = std::sin(rad);
  Mat3 r;
  r.m[1][1] = c; r.m[1][2] = -s; r.m[2][1] = s; r.m[2][2] = c;
  return r;
}

const Ontology& simOntology() {
  static const Ontology ontology = [] {
    // BGR; RGB values chosen near the SemanticKITTI / RELLIS-3D palettes for familiar reading.
    struct C { const char* name; int r, g, b; };
    static constexpr std::array<C, kSimClassCount> kClasses = {{
        {"unlabelled", 0, 0, 0},      {"sky", 135, 206, 235},    {"soil", 139, 87, 42},
        {"road", 128, 128, 128},      {"grass", 120, 220, 60},   {"bush", 40, 130, 40},
        {"tree_canopy", 0, 90, 0},    {"tree_trunk", 110, 60, 20}, {"human", 255, 30, 30},
        {"building", 200, 120, 80},   {"wire_pole", 255, 220, 0}, {"fence", 250, 130, 200},
        {"vehicle", 30, 60, 255},     {"water", 0, 160, 200},    {"rock", 220, 220, 200},
    }};
    std::vector<OntologyClass> classes;
    for (int i = 0; i < kSimClassCount; ++i)
      classes.push_back({i, kClasses[i].name,
                         cv::Vec3b(static_cast<std::uint8_t>(kClasses[i].b), static_cast<std::uint8_t>(kClasses[i].g),
                                   static_cast<std::uint8_t>(kClasses[i].r))});
    return Ontology(std::move(classes));
  }();
  return ontology;
}

bool isVegetationClass(SimClass c) noexcept {
  return c == SimClass::Grass || c == SimClass::Bush || c == SimClass::TreeCanopy;
}

float Terrain::heightAt(float x, float y) const noexcept {
  if (nx < 2 || ny < 2) return 0.0f;
  const float gx = std::clamp((x - x0) / cell, 0.0f, static_cast<float>(nx - 1) - 1e-4f);
  const float gy = std::clamp((y - y0) / cell, 0.0f, static_cast<float>(ny - 1) - 1e-4f);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const float fx = gx - i, fy = gy - j;
  const float* r0 = &height[static_cast<std::size_t>(j) * nx + i];
  const float* r1 = r0 + nx;
  const float h00 = r0[0], h10 = r0[1], h01 = r1[0], h11 = r1[1];
  // Same split as the mesh: diagonal (i, j)-(i+1, j+1).
  if (fx >= fy) return h00 + fx * (h10 - h00) + fy * (h11 - h10);
  return h00 + fy * (h01 - h00) + fx * (h11 - h01);
}

float valueNoise(std::uint64_t key, float x, float y, float cell) noexcept {
  const float gx = x / cell, gy = y / cell;
  const float fx0 = std::floor(gx), fy0 = std::floor(gy);
  const auto ix = static_cast<std::int64_t>(fx0), iy = static_cast<std::int64_t>(fy0);
  // One splitmix64 per lattice point (Weyl-sequence offsets keep neighbouring points independent).
  auto v = [&](std::int64_t i, std::int64_t j) {
    const std::uint64_t h = synth::splitmix64(key + static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull +
                                              static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4Full);
    return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
  };
  float fx = gx - fx0, fy = gy - fy0;
  fx = fx * fx * (3 - 2 * fx);
  fy = fy * fy * (3 - 2 * fy);
  const float a = v(ix, iy) + fx * (v(ix + 1, iy) - v(ix, iy));
  const float b = v(ix, iy + 1) + fx * (v(ix + 1, iy + 1) - v(ix, iy + 1));
  return a + fy * (b - a);
}

float CoverLayer::field(float x, float y) const noexcept {
  return 0.7f * valueNoise(key, x, y, cell) + 0.3f * valueNoise(key ^ 0xC0E7ull, x, y, cell * 0.3f);
}

namespace {
float segmentDistance2(Vec3 p, Vec3 a, Vec3 b) {
  const float dx = b.x - a.x, dy = b.y - a.y;
  const float len2 = dx * dx + dy * dy;
  float t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0f;
  t = std::clamp(t, 0.0f, 1.0f);
  const float ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
  return ex * ex + ey * ey;
}
}  // namespace

// The polyline has uniform x spacing (built that way), so only nearby segments are checked.
float Trail::distance(float x, float y) const noexcept {
  if (points.size() < 2) return kNoHit;
  const float step = points[1].x - points[0].x;
  const int n = static_cast<int>(points.size()) - 1;
  const int k = std::clamp(static_cast<int>(std::floor((x - points[0].x) / step)), 0, n - 1);
  float best = kNoHit;
  const Vec3 p{x, y, 0};
  for (int s = std::max(0, k - 4); s <= std::min(n - 1, k + 4); ++s)
    best = std::min(best, segmentDistance2(p, points[s], points[s + 1]));
  return std::sqrt(best);
}

Vec3 Trail::centreAt(float x, float* heading) const noexcept {
  if (points.size() < 2) {
    if (heading) *heading = 0.0f;
    return {x, 0, 0};
  }
  const float step = points[1].x - points[0].x;
  const int n = static_cast<int>(points.size()) - 1;
  const float g = std::clamp((x - points[0].x) / step, 0.0f, static_cast<float>(n) - 1e-4f);
  const int k = static_cast<int>(g);
  const float f = g - k;
  const Vec3 a = points[k], b = points[k + 1];
  if (heading) *heading = std::atan2(b.y - a.y, b.x - a.x);
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), 0};
}

Vec3 SunSky::toSun() const noexcept {
  const float e = sunElevationDeg * static_cast<float>(M_PI / 180.0);
  const float a = sunAzimuthDeg * static_cast<float>(M_PI / 180.0);
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

namespace {

struct Box3 {
  Vec3 lo{kNoHit, kNoHit, kNoHit}, hi{-kNoHit, -kNoHit, -kNoHit};
  void grow(Vec3 p) { lo = vmin(lo, p); hi = vmax(hi, p); }
  void grow(const Box3& b) { lo = vmin(lo, b.lo); hi = vmax(hi, b.hi); }
  Vec3 centre() const { return (lo + hi) * 0.5f; }
};

Box3 bounds(const Primitive& p) {
  Box3 b;
  switch (p.shape) {
    case Shape::Triangle: b.grow(p.a); b.grow(p.b); b.grow(p.c); break;
    case Shape::Capsule: {
      const Vec3 r{p.radius, p.radius, p.radius};
      b.grow(p.a - r); b.grow(p.a + r); b.grow(p.b - r); b.grow(p.b + r);
      break;
    }
    case Shape::Box:
    case Shape::Ellipsoid:
    case Shape::PorousEllipsoid: {
      const float rxy = p.shape == Shape::Box ? std::sqrt(p.b.x * p.b.x + p.b.y * p.b.y) : std::max(p.b.x, p.b.y);
      b.grow(p.a - Vec3{rxy, rxy, p.b.z});
      b.grow(p.a + Vec3{rxy, rxy, p.b.z});
      break;
    }
    case Shape::Disc: b.grow(p.a - Vec3{p.b.x, p.b.y, 0.01f}); b.grow(p.a + Vec3{p.b.x, p.b.y, 0.01f}); break;
    case Shape::PorousSlab: {
      // The sheared slab (wind) reaches up to `sway` beyond its rest tile.
      const Vec3 s{p.sway.x, p.sway.y, 0.0f};
      b.grow(p.a); b.grow(p.b); b.grow(p.a + s); b.grow(p.b + s);
      break;
    }
  }
  return b;
}

// Ray interval inside an axis-aligned box (slab test); false when empty.
inline bool boxInterval(Vec3 lo, Vec3 hi, Vec3 o, Vec3 inv, float& t0, float& t1) {
  for (int k = 0; k < 3; ++k) {
    float a = (lo[k] - o[k]) * inv[k], b = (hi[k] - o[k]) * inv[k];
    if (a > b) std::swap(a, b);
    t0 = a > t0 ? a : t0;
    t1 = b < t1 ? b : t1;
    if (t0 > t1) return false;
  }
  return true;
}

inline Vec3 safeInverse(Vec3 d) {
  auto inv = [](float v) { return std::fabs(v) > 1e-12f ? 1.0f / v : (v >= 0 ? 1e12f : -1e12f); };
  return {inv(d.x), inv(d.y), inv(d.z)};
}

// Interval of a ray inside the unit sphere after mapping to the ellipsoid's local scaled frame.
// Rotations about z by -yaw / +yaw with cos, sin precomputed in p.c (Scene::build).
inline Vec3 toLocal(const Primitive& p, Vec3 v) { return {p.c.x * v.x + p.c.y * v.y, -p.c.y * v.x + p.c.x * v.y, v.z}; }
inline Vec3 toWorld(const Primitive& p, Vec3 v) { return {p.c.x * v.x - p.c.y * v.y, p.c.y * v.x + p.c.x * v.y, v.z}; }

inline bool ellipsoidInterval(const Primitive& p, const Ray& ray, float& t0, float& t1, Vec3& lo, Vec3& ld) {
  const Vec3 o = toLocal(p, ray.origin - p.a), d = toLocal(p, ray.dir);
  lo = {o.x / p.b.x, o.y / p.b.y, o.z / p.b.z};
  ld = {d.x / p.b.x, d.y / p.b.y, d.z / p.b.z};
  const float A = dot(ld, ld), B = dot(lo, ld), C = dot(lo, lo) - 1.0f;
  const float disc = B * B - A * C;
  if (disc <= 0) return false;
  const float s = std::sqrt(disc);
  t0 = (-B - s) / A;
  t1 = (-B + s) / A;
  return true;
}

inline std::uint64_t porousHash(std::uint64_t key, std::uint32_t index, std::uint32_t k) {
  return synth::splitmix64(key ^ synth::splitmix64((static_cast<std::uint64_t>(index) << 8) + k + 0xF01A6Eull));
}

inline Vec3 leafNormal(std::uint64_t key, std::uint32_t index, Vec3 dir) {
  const std::uint64_t h = porousHash(key, index, 200);
  const float z = static_cast<float>(2.0 * synth::unitFromBits(h) - 1.0);
  const float phi = static_cast<float>(2.0 * M_PI * synth::unitFromBits(synth::splitmix64(h)));
  const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  Vec3 n{r * std::cos(phi), r * std::sin(phi), z};
  if (dot(n, dir) > 0) n = -n;
  return n;
}

}  // namespace

float Scene::intersectPrimitive(const Primitive& p, std::uint32_t index, const Ray& ray, float tMin,
                                float tMax, Vec3* normal) const noexcept {
  switch (p.shape) {
    case Shape::Triangle: {  // Möller-Trumbore
      const Vec3 e1 = p.b - p.a, e2 = p.c - p.a;
      const Vec3 pv = cross(ray.dir, e2);
      const float det = dot(e1, pv);
      if (std::fabs(det) < 1e-12f) return kNoHit;
      const float inv = 1.0f / det;
      const Vec3 tv = ray.origin - p.a;
      const float u = dot(tv, pv) * inv;
      if (u < 0 || u > 1) return kNoHit;
      const Vec3 qv = cross(tv, e1);
      const float v = dot(ray.dir, qv) * inv;
      if (v < 0 || u + v > 1) return kNoHit;
      const float t = dot(e2, qv) * inv;
      if (t <= tMin || t >= tMax) return kNoHit;
      if (normal) {
        Vec3 n = normalized(cross(e1, e2));
        *normal = dot(n, ray.dir) > 0 ? -n : n;
      }
      return t;
    }
    case Shape::Capsule: {  // cylinder body + hemispherical caps (Quilez)
      const Vec3 ba = p.b - p.a, oa = ray.origin - p.a;
      const float baba = dot(ba, ba), bard = dot(ba, ray.dir), baoa = dot(ba, oa);
      const float rdoa = dot(ray.dir, oa), oaoa = dot(oa, oa);
      const float r2 = p.radius * p.radius;
      float a = baba - bard * bard, b = baba * rdoa - baoa * bard, c = baba * oaoa - baoa * baoa - r2 * baba;
      float h = b * b - a * c;
      float t = kNoHit;
      if (h >= 0 && a > 1e-12f) {
        const float tc = (-b - std::sqrt(h)) / a;
        const float y = baoa + tc * bard;
        if (y > 0 && y < baba) t = tc;
      }
      if (t == kNoHit) {  // caps
        const Vec3 oc = bard > 0 ? ray.origin - p.b : oa;
        b = dot(ray.dir, oc);
        c = dot(oc, oc) - r2;
        h = b * b - c;
        if (h > 0) t = -b - std::sqrt(h);
      }
      if (!(t > tMin && t < tMax)) return kNoHit;
      if (normal) {
        const Vec3 q = ray.origin + ray.dir * t - p.a;
        const float s = baba > 0 ? std::clamp(dot(q, ba) / baba, 0.0f, 1.0f) : 0.0f;
        Vec3 n = normalized(q - ba * s);
        *normal = dot(n, ray.dir) > 0 ? -n : n;
      }
      return t;
    }
    case Shape::Box: {
      const Vec3 o = toLocal(p, ray.origin - p.a), d = toLocal(p, ray.dir);
      const Vec3 inv = safeInverse(d);
      float t0 = -kNoHit, t1 = kNoHit;
      if (!boxInterval(-p.b, p.b, o, inv, t0, t1)) return kNoHit;
      const float t = t0 > tMin ? t0 : t1;  // from inside: the exit face
      if (!(t > tMin && t < tMax)) return kNoHit;
      if (normal) {
        const Vec3 q = o + d * t;
        int axis = 0;
        float best = -1;
        for (int k = 0; k < 3; ++k) {
          const float v = std::fabs(q[k]) / p.b[k];
          if (v > best) { best = v; axis = k; }
        }
        Vec3 n{0, 0, 0};
        n[axis] = q[axis] > 0 ? 1.0f : -1.0f;
        n = toWorld(p, n);
        *normal = dot(n, ray.dir) > 0 ? -n : n;
      }
      return t;
    }
    case Shape::Ellipsoid: {
      float t0, t1;
      Vec3 lo, ld;
      if (!ellipsoidInterval(p, ray, t0, t1, lo, ld)) return kNoHit;
      const float t = t0 > tMin ? t0 : t1;
      if (!(t > tMin && t < tMax)) return kNoHit;
      if (normal) {
        const Vec3 q = lo + ld * t;  // unit-sphere point; normal = q / radii^2 in the local frame
        Vec3 n = normalized(toWorld(p, Vec3{q.x / p.b.x, q.y / p.b.y, q.z / p.b.z}));
        *normal = dot(n, ray.dir) > 0 ? -n : n;
      }
      return t;
    }
    case Shape::Disc: {
      if (std::fabs(ray.dir.z) < 1e-9f) return kNoHit;
      const float t = (p.a.z - ray.origin.z) / ray.dir.z;
      if (!(t > tMin && t < tMax)) return kNoHit;
      const float u = (ray.origin.x + t * ray.dir.x - p.a.x) / p.b.x;
      const float v = (ray.origin.y + t * ray.dir.y - p.a.y) / p.b.y;
      if (u * u + v * v > 1) return kNoHit;
      if (normal) *normal = ray.dir.z > 0 ? Vec3{0, 0, -1} : Vec3{0, 0, 1};
      return t;
    }
    case Shape::PorousEllipsoid: {
      float t0, t1;
      Vec3 lo, ld;
      if (!ellipsoidInterval(p, ray, t0, t1, lo, ld)) return kNoHit;
      t0 = std::max(t0, tMin);
      t1 = std::min(t1, tMax);
      if (t0 >= t1) return kNoHit;
      // Free path is memoryless, so starting the draw at max(entry, tMin) is exact.
      const float t = t0 - static_cast<float>(std::log(synth::unitFromBits(porousHash(ray.key, index, 0)))) / p.density;
      if (!(t < t1) || !(t > tMin)) return kNoHit;
      if (normal) *normal = leafNormal(ray.key, index, ray.dir);
      return t;
    }
    case Shape::PorousSlab: {
      const bool swaying = p.sway.x != 0.0f || p.sway.y != 0.0f;
      Vec3 lo = p.a, hi = p.b;
      if (swaying) {
        lo.x += std::fmin(p.sway.x, 0.0f); lo.y += std::fmin(p.sway.y, 0.0f);
        hi.x += std::fmax(p.sway.x, 0.0f); hi.y += std::fmax(p.sway.y, 0.0f);
      }
      float t0 = tMin, t1 = tMax;
      if (!boxInterval(lo, hi, ray.origin, safeInverse(ray.dir), t0, t1)) return kNoHit;
      // Poisson thinning: candidates at rate density along the box interval, accepted inside the
      // slab h(x, y) <= z <= h + height: exactly Beer-Lambert in the slab. The wind shear is
      // volume preserving, so the same rate is exact for the sheared slab too.
      float t = t0;
      for (std::uint32_t k = 0; k < 64; ++k) {
        t -= static_cast<float>(std::log(synth::unitFromBits(porousHash(ray.key, index, k)))) / p.density;
        if (!(t < t1)) return kNoHit;
        const Vec3 q = ray.origin + ray.dir * t;
        Vec3 r = q;  // rest position of the leaf at q
        float h = terrain_.heightAt(q.x, q.y);
        if (swaying) {
          const float rel = std::clamp((q.z - h) / p.radius, 0.0f, 1.0f);
          r.x -= p.sway.x * rel * rel;
          r.y -= p.sway.y * rel * rel;
          if (r.x < p.a.x || r.x > p.b.x || r.y < p.a.y || r.y > p.b.y) continue;
          h = terrain_.heightAt(r.x, r.y);
        }
        // Ragged top: blade tips vary between 55% and 100% of the slab height over ~0.3 m.
        if (!(q.z >= h && q.z <= h + p.radius && t > tMin)) continue;
        const float top = p.radius * (0.55f + 0.45f * valueNoise(p.instance * 0x9E3779B97F4A7C15ull, r.x, r.y, 0.3f));
        if (q.z <= h + top && insideCover(p, r)) {
          if (normal) {
            *normal = leafNormal(ray.key, index + k * 7919u, ray.dir);
          }
          return t;
        }
      }
      return kNoHit;
    }
  }
  return kNoHit;
}

Scene::Scene(std::vector<Primitive> primitives, Terrain terrain, Trail trail, SunSky sun, synth::Material ground)
    : prims_(std::move(primitives)), terrain_(std::move(terrain)), trail_(std::move(trail)), sun_(sun), ground_(ground) {
  build();
}

void Scene::build() {
  nodes_.clear();
  if (prims_.empty()) return;
  for (Primitive& p : prims_)
    if (p.shape == Shape::Box || p.shape == Shape::Ellipsoid || p.shape == Shape::PorousEllipsoid)
      p.c = {std::cos(p.yaw), std::sin(p.yaw), 0.0f};
  std::vector<Box3> boxes(prims_.size());
  std::vector<Vec3> centres(prims_.size());
  for (std::size_t i = 0; i < prims_.size(); ++i) {
    boxes[i] = bounds(prims_[i]);
    centres[i] = boxes[i].centre();
  }
  std::vector<std::uint32_t> order(prims_.size());
  std::iota(order.begin(), order.end(), 0u);
  nodes_.reserve(2 * prims_.size());
  // Median split on the longest centroid axis (ties broken by index, so the tree is a pure
  // function of the primitives). Depth-first layout: left child = node + 1. Recursion depth is
  // log2(n).
  auto rec = [&](auto&& self, std::uint32_t first, std::uint32_t count) -> std::uint32_t {
    const std::uint32_t node = static_cast<std::uint32_t>(nodes_.size());
    nodes_.push_back({});
    Box3 b, cb;
    for (std::uint32_t i = first; i < first + count; ++i) {
      b.grow(boxes[order[i]]);
      cb.grow(centres[order[i]]);
    }
    nodes_[node].lo = b.lo;
    nodes_[node].hi = b.hi;
    if (count <= 4) {
      nodes_[node].first = first;
      nodes_[node].count = count;
      return node;
    }
    const Vec3 ext = cb.hi - cb.lo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const std::uint32_t half = count / 2;
    auto begin = order.begin() + first;
    std::nth_element(begin, begin + half, begin + count, [&](std::uint32_t l, std::uint32_t r) {
      const float a = centres[l][axis], c = centres[r][axis];
      return a < c || (a == c && l < r);
    });
    self(self, first, half);
    const std::uint32_t right = self(self, first + half, count - half);
    nodes_[node].right = right;
    return node;
  };
  rec(rec, 0, static_cast<std::uint32_t>(prims_.size()));
  std::vector<Primitive> sorted;
  sorted.reserve(prims_.size());
  for (std::uint32_t i : order) sorted.push_back(prims_[i]);
  prims_ = std::move(sorted);
}

void Scene::refit(std::vector<Primitive> displaced) {
  if (displaced.size() != prims_.size())
    throw Error("scene.refit", "expected " + std::to_string(prims_.size()) + " primitives, got " +
                                   std::to_string(displaced.size()));
  prims_ = std::move(displaced);
  // Depth-first layout: children come after their parent, so a reverse sweep sees children first.
  for (std::size_t k = nodes_.size(); k-- > 0;) {
    Node& n = nodes_[k];
    Box3 b;
    if (n.count > 0) {
      for (std::uint32_t i = n.first; i < n.first + n.count; ++i) b.grow(bounds(prims_[i]));
    } else {
      const Node& l = nodes_[k + 1];
      const Node& r = nodes_[n.right];
      b.grow(Box3{l.lo, l.hi});
      b.grow(Box3{r.lo, r.hi});
    }
    n.lo = b.lo;
    n.hi = b.hi;
  }
}

template <bool AnyHit>
Hit Scene::traverse(const Ray& ray, float tMin, float tMax) const noexcept {
  Hit best;
  if (nodes_.empty()) return best;
  const Vec3 inv = safeInverse(ray.dir);
  float tBest = tMax;
  std::uint32_t stack[128];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    const Node& n = nodes_[stack[--sp]];
    float t0 = tMin, t1 = tBest;
    if (!boxInterval(n.lo, n.hi, ray.origin, inv, t0, t1)) continue;
    if (n.count > 0) {
      for (std::uint32_t i = n.first; i < n.first + n.count; ++i) {
        Vec3 normal;
        const float t = intersectPrimitive(prims_[i], i, ray, tMin, tBest, AnyHit ? nullptr : &normal);
        if (t < tBest) {
          tBest = t;
          best.t = t;
          best.primitive = i;
          if constexpr (AnyHit) return best;
          best.normal = normal;
        }
      }
      continue;
    }
    const std::uint32_t self = static_cast<std::uint32_t>(&n - nodes_.data());
    const std::uint32_t left = self + 1, right = n.right;
    // Visit the nearer child first (push it last).
    const int axis = std::fabs(ray.dir.x) >= std::fabs(ray.dir.y) ? (std::fabs(ray.dir.x) >= std::fabs(ray.dir.z) ? 0 : 2)
                                                                  : (std::fabs(ray.dir.y) >= std::fabs(ray.dir.z) ? 1 : 2);
    const bool leftFirst = ray.dir[axis] >= 0 ? nodes_[left].lo[axis] <= nodes_[right].lo[axis]
                                              : nodes_[left].hi[axis] >= nodes_[right].hi[axis];
    if (sp + 2 > 128) continue;  // cannot happen for balanced trees of < 2^60 primitives
    if (leftFirst) { stack[sp++] = right; stack[sp++] = left; }
    else { stack[sp++] = left; stack[sp++] = right; }
  }
  return best;
}

Hit Scene::intersect(const Ray& ray, float tMin, float tMax) const noexcept { return traverse<false>(ray, tMin, tMax); }
bool Scene::occluded(const Ray& ray, float tMin, float tMax) const noexcept { return traverse<true>(ray, tMin, tMax).hit(); }

bool Scene::insideCover(const Primitive& p, Vec3 q) const noexcept {
  const int layer = static_cast<int>(p.c.x) - 1;
  if (layer >= 0 && layer < static_cast<int>(cover_.size()) && !cover_[static_cast<std::size_t>(layer)].covers(q.x, q.y))
    return false;
  if (p.c.y > 0 && trail_.halfWidth > 0 && trail_.distance(q.x, q.y) < trail_.halfWidth) return false;
  return true;
}

Scene::Surface Scene::surfaceAt(const Hit& hit, Vec3 point) const noexcept {
  const Primitive& p = prims_[hit.primitive];
  if (p.shape == Shape::Triangle && p.cls == SimClass::Soil) {
    if (trail_.halfWidth > 0 && trail_.distance(point.x, point.y) < trail_.halfWidth)
      return {SimClass::Road, trail_.material, p.instance, p.tint};
    return {SimClass::Soil, ground_, p.instance, p.tint};
  }
  return {p.cls, p.material, p.instance, p.tint};
}

}  // namespace sylva::sim
