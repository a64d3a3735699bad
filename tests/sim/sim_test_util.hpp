// Hand-built scenes for the simulator tests: known geometry, so expected values are analytic.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "sylva/sim/camera.hpp"
#include "sylva/sim/lidar.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::sim::test {

inline Primitive box(Vec3 centre, Vec3 half, SimClass cls, synth::Material m, std::uint32_t inst) {
  Primitive p;
  p.shape = Shape::Box;
  p.a = centre;
  p.b = half;
  p.cls = cls;
  p.material = m;
  p.instance = inst;
  return p;
}

inline Primitive porousEllipsoid(Vec3 centre, Vec3 radii, float density, SimClass cls, synth::Material m,
                                 std::uint32_t inst) {
  Primitive p = box(centre, radii, cls, m, inst);
  p.shape = Shape::PorousEllipsoid;
  p.density = density;
  return p;
}

inline Primitive capsule(Vec3 a, Vec3 b, float r, SimClass cls, synth::Material m, std::uint32_t inst) {
  Primitive p = box(a, b, cls, m, inst);
  p.shape = Shape::Capsule;
  p.radius = r;
  return p;
}

// Flat ground z = 0 as two big triangles over [-100, 100]^2 (class Soil, instance 1).
inline void addGround(std::vector<Primitive>& prims) {
  Primitive t;
  t.shape = Shape::Triangle;
  t.cls = SimClass::Soil;
  t.material = synth::Material::DrySoil;
  t.instance = 1;
  t.a = {-100, -100, 0}; t.b = {100, -100, 0}; t.c = {100, 100, 0};
  prims.push_back(t);
  t.b = {100, 100, 0}; t.c = {-100, 100, 0};
  prims.push_back(t);
}

inline Scene makeScene(std::vector<Primitive> prims) {
  return Scene(std::move(prims), Terrain{}, Trail{}, SunSky{}, synth::Material::DrySoil);
}

// OpenCV camera axes looking along world +x from `position`, level.
inline Pose forwardCamera(Vec3 position) {
  Pose p;
  p.R.m[0][0] = 0; p.R.m[0][1] = 0; p.R.m[0][2] = 1;
  p.R.m[1][0] = -1; p.R.m[1][1] = 0; p.R.m[1][2] = 0;
  p.R.m[2][0] = 0; p.R.m[2][1] = -1; p.R.m[2][2] = 0;
  p.t = position;
  return p;
}

// render() run with `threads` OpenCV threads (restored afterwards).
template <class Render>
auto withThreads(int threads, Render render) {
  const int saved = cv::getNumThreads();
  cv::setNumThreads(threads);
  auto result = render();
  cv::setNumThreads(saved);
  return result;
}

// Bit-identical images (NaN and inf compare equal to themselves, unlike cv::norm).
inline bool sameBits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

}  // namespace sylva::sim::test
