// Wind motion, camera vibration and motion truth (sim/motion.hpp) on hand-built scenes.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "sim_test_util.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/sim/frames.hpp"
#include "sylva/sim/motion.hpp"

namespace sylva::sim {
namespace {

using test::addGround;
using test::box;
using test::forwardCamera;
using test::makeScene;
using test::porousEllipsoid;

MotionParams windOn(int startFrame = 5) {
  MotionParams m;
  m.wind.enabled = true;
  m.wind.startFrame = startFrame;
  return m;
}

Primitive bushAt(float x, float y, float r, std::uint32_t inst) {
  return porousEllipsoid({x, y, 1.2f * r}, {r, r, 1.2f * r}, 8.0f, SimClass::Bush, synth::Material::Bush, inst);
}

Primitive capsule(Vec3 a, Vec3 b, float r, SimClass c, std::uint32_t inst) {
  return test::capsule(a, b, r, c, c == SimClass::TreeTrunk ? synth::Material::Bark : synth::Material::GreenGrass, inst);
}

// Ground, a wall 8 m ahead, two bushes in the jet, a tree (rigid trunk, canopy) to the side.
Scene testScene() {
  std::vector<Primitive> prims;
  addGround(prims);
  prims.push_back(box({8, 0, 2}, {0.2f, 6, 2}, SimClass::Building, synth::Material::Concrete, 2));
  prims.push_back(bushAt(2.6f, 0.5f, 0.5f, 3));
  prims.push_back(bushAt(3.2f, -0.6f, 0.45f, 4));
  prims.push_back(capsule({4, 2.5f, 0}, {4, 2.5f, 3}, 0.15f, SimClass::TreeTrunk, 5));
  prims.push_back(porousEllipsoid({4, 2.5f, 3.2f}, {1.0f, 1.0f, 0.9f}, 3.0f, SimClass::TreeCanopy,
                                  synth::Material::GreenLeaves, 5));
  return makeScene(std::move(prims));
}

CameraModel testCamera() {
  CameraModel c = CameraModel::fromFov(160, 120, 70);
  c.pose = forwardCamera({0.3f, 0, 1.2f});
  return c;
}

TEST(Motion, OscillatorIsStillBeforeTheBlowAndRingsDownAfterIt) {
  PlantOscillator o;
  o.omega = 2 * M_PI * 1.5;
  o.zeta = 0.1;
  o.flutterOmega = 2 * M_PI * 5;
  o.flutterPhase = 0.7;
  const double t0 = 1.0, t1 = 21.0;
  for (double t : {0.0, 0.5, 0.99, 1.0}) EXPECT_EQ(o.response(t, t0, t1), 0.0) << t;
  // While blowing the plant settles around the steady bend u = 1 (flutter averages out).
  double mean = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) mean += o.response(11.0 + 10.0 * i / n, t0, t1);
  EXPECT_NEAR(mean / n, 1.0, 0.03);
  // Ten time constants after the blower stops the free oscillation has died down.
  const double tau = 1.0 / (o.zeta * o.omega);
  EXPECT_LT(std::fabs(o.response(t1 + 10 * tau, t0, t1)), 1e-3);
  // Just after switching on, the response is a damped step: it overshoots the steady bend.
  double peak = 0;
  for (int i = 0; i < 2000; ++i) peak = std::max(peak, o.response(t0 + i * 1e-3, t0, t1));
  EXPECT_GT(peak, 1.2);
}

TEST(Motion, AmplitudeFallsWithDistanceFromTheBlower) {
  std::vector<Primitive> prims;
  addGround(prims);
  std::uint32_t inst = 10;
  for (float x : {2.0f, 3.0f, 5.0f, 9.0f, 17.0f}) prims.push_back(bushAt(x, 0, 0.4f, inst++));
  prims.push_back(bushAt(-3.0f, 0, 0.4f, inst++));  // behind the robot
  const Scene scene = makeScene(std::move(prims));
  const WindAnimator anim(scene, windOn(), Pose{}, 7);
  ASSERT_EQ(anim.plants().size(), 6u);
  std::vector<std::pair<float, float>> byX;
  for (const PlantMotion& p : anim.plants()) byX.push_back({p.base.x, p.amplitude});
  std::sort(byX.begin(), byX.end());
  EXPECT_EQ(byX[0].second, 0.0f);  // x = -3: no wind behind the outlets
  for (std::size_t k = 1; k + 1 < byX.size(); ++k) EXPECT_GT(byX[k].second, byX[k + 1].second) << byX[k].first;
  EXPECT_GT(byX[1].second, 0.02f);
  // The jet: zero behind the outlet plane, weaker off axis.
  const Pose b = anim.blowerPose();
  EXPECT_EQ(anim.jetFactor(b.apply({-0.5f, 0, 0})), 0.0);
  EXPECT_NEAR(anim.jetFactor(b.apply({0.0f, 0, 0})), 1.0, 1e-9);
  EXPECT_GT(anim.jetFactor(b.apply({2, 0, 0})), anim.jetFactor(b.apply({2, 2.5f, 0})));
  EXPECT_GT(anim.jetFactor(b.apply({2, 0, 0})), anim.jetFactor(b.apply({4, 0, 0})));
}

TEST(Motion, OnlyVegetationMovesAndTheTruthMatchesTheGeometry) {
  const Scene scene = testScene();
  const MotionParams m = windOn(5);
  const WindAnimator anim(scene, m, Pose{}, 3);
  const auto& prims = scene.primitives();
  const double t = m.timeOfFrame(8), t2 = m.timeOfFrame(9);
  const Scene a = anim.sceneAt(t), b = anim.sceneAt(t2);
  int movable = 0;
  for (std::uint32_t i = 0; i < prims.size(); ++i) {
    const Primitive& p = prims[i];
    const bool veg = isVegetationClass(p.cls);
    EXPECT_EQ(anim.plantOf(i) >= 0, veg) << i;
    const Vec3 da = a.primitives()[i].a - p.a;
    if (!veg) {
      EXPECT_EQ(norm(da), 0.0f) << "rigid primitive moved, class " << static_cast<int>(p.cls);
      EXPECT_EQ(norm(anim.pointAt(i, p.a, t, t2) - p.a), 0.0f);
      continue;
    }
    ++movable;
    // Bushes in the jet bend by centimetres; the high crown, mostly outside the jet, barely.
    EXPECT_GT(norm(da), p.cls == SimClass::Bush ? 1e-3f : 0.0f);
    // The truth's material-point motion equals the displacement of the primitive's geometry.
    const Vec3 q = a.primitives()[i].a + Vec3{0.1f, 0.05f, 0.02f};
    const Vec3 moved = anim.pointAt(i, q, t, t2) - q;
    const Vec3 geom = b.primitives()[i].a - a.primitives()[i].a;
    EXPECT_NEAR(moved.x, geom.x, 1e-5f);
    EXPECT_NEAR(moved.y, geom.y, 1e-5f);
    EXPECT_NEAR(moved.z, 0.0f, 1e-6f);  // horizontal bending
    EXPECT_NEAR(norm(anim.restPoint(i, q, t) - (q - da)), 0.0f, 1e-5f);
  }
  EXPECT_EQ(movable, 3);
  // Before the blow the scene is the rest scene.
  const Scene before = anim.sceneAt(m.timeOfFrame(4));
  for (std::uint32_t i = 0; i < prims.size(); ++i) EXPECT_EQ(norm(before.primitives()[i].a - prims[i].a), 0.0f);
}

TEST(Motion, StalkPivotsAboutItsBase) {
  std::vector<Primitive> prims;
  addGround(prims);
  prims.push_back(capsule({2.5f, 0, 0}, {2.5f, 0, 2.0f}, 0.02f, SimClass::Grass, 9));
  const Scene scene = makeScene(std::move(prims));
  const MotionParams m = windOn(0);
  const WindAnimator anim(scene, m, Pose{}, 1);
  std::uint32_t stalk = 0;
  for (std::uint32_t i = 0; i < scene.primitives().size(); ++i)
    if (scene.primitives()[i].shape == Shape::Capsule) stalk = i;
  const double t = 0.2;
  const Scene blown = anim.sceneAt(t);  // keep the scene alive: p refers into it
  const Primitive& p = blown.primitives()[stalk];
  EXPECT_EQ(norm(p.a - scene.primitives()[stalk].a), 0.0f);  // the root stays
  const float tip = norm(p.b - scene.primitives()[stalk].b);
  EXPECT_GT(tip, 0.01f);
  // Blown forward (+x), away from the robot.
  EXPECT_GT(p.b.x, scene.primitives()[stalk].b.x);
  // A point half way up moves by half the tip's displacement (straight stalk).
  const Vec3 mid = (p.a + p.b) * 0.5f;
  EXPECT_NEAR(norm(anim.restPoint(stalk, mid, t) - mid), 0.5f * tip, 1e-4f);
}

TEST(Motion, SlabShearMovesGrassTopsOnly) {
  std::vector<Primitive> prims;
  addGround(prims);
  Primitive slab;
  slab.shape = Shape::PorousSlab;
  slab.cls = SimClass::Grass;
  slab.material = synth::Material::DryGrass;
  slab.instance = 20;
  slab.a = {2, -1, 0};
  slab.b = {4, 1, 1.2f};
  slab.radius = 1.2f;
  slab.density = 50.0f;  // free path 2 cm: the 64 candidates span the slab's height
  prims.push_back(slab);
  Scene rest = makeScene(prims);
  // A vertical ray just beyond the tile's far edge.
  std::vector<Primitive> swayed = rest.primitives();
  for (Primitive& p : swayed)
    if (p.shape == Shape::PorousSlab) p.sway = {0.5f, 0, 0};
  Scene moved = rest;
  moved.refit(swayed);
  Ray ray;
  ray.origin = {4.1f, 0, 3};
  ray.dir = {0, 0, -1};
  ray.key = 12345;
  const Hit h0 = rest.intersect(ray, 1e-3f, 100);
  ASSERT_TRUE(h0.hit());
  EXPECT_EQ(rest.primitives()[h0.primitive].shape, Shape::Triangle);  // ground: no grass there at rest
  const Hit h1 = moved.intersect(ray, 1e-3f, 100);
  ASSERT_TRUE(h1.hit());
  ASSERT_EQ(moved.primitives()[h1.primitive].shape, Shape::PorousSlab);
  // Rest x = 4.1 - 0.5 r^2 <= 4 needs r >= sqrt(0.2): only upper leaves reach that far.
  const float z = 3 - h1.t;
  EXPECT_GE(z, std::sqrt(0.2f) * 1.2f - 1e-3f);
  EXPECT_LE(z, 1.2f + 1e-3f);
  EXPECT_THROW(moved.refit({}), Error);
}

TEST(Motion, VegetationPixelsMoveAfterTheBlowAndRigidOnesDoNot) {
  const Scene scene = testScene();
  const MotionParams m = windOn(5);
  const WindAnimator anim(scene, m, Pose{}, 3);
  const CameraModel cam = testCamera();
  CameraParams cp;
  cp.leafFrame = 0;
  const synth::BandTable& table = synth::bakedBandTable();
  for (int frame : {2, 8}) {
    const Scene s = anim.sceneAt(m.timeOfFrame(frame));
    const CameraFrame cf = renderCamera(s, cam, cp, table, 3, static_cast<std::uint64_t>(frame));
    const MotionTruth mt = renderMotionTruth(s, anim, m, cam, cam, cp, 3, frame);
    int veg = 0, vegMoved = 0, rigid = 0;
    double maxRigidFlow = 0, maxFlowBefore = 0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const auto c = static_cast<SimClass>(cf.classIds.at<std::uint8_t>(y, x));
        const cv::Vec2f f = mt.flow.at<cv::Vec2f>(y, x);
        const double mag = std::hypot(f[0], f[1]);
        const bool moved = mt.moved.at<std::uint8_t>(y, x) == 255;
        if (frame == 2) {
          maxFlowBefore = std::max(maxFlowBefore, mag);
          EXPECT_FALSE(moved);
          continue;
        }
        if (c == SimClass::Bush) {
          ++veg;
          vegMoved += moved ? 1 : 0;
        } else if (c == SimClass::Building || c == SimClass::TreeTrunk || c == SimClass::Soil) {
          ++rigid;
          EXPECT_FALSE(moved);
          EXPECT_EQ(mt.windStep.at<float>(y, x), 0.0f);
          maxRigidFlow = std::max(maxRigidFlow, mag);
        }
      }
    if (frame == 2) {
      EXPECT_LT(maxFlowBefore, 1e-3) << "still air and no vibration: no flow anywhere";
      continue;
    }
    ASSERT_GT(veg, 200);
    ASSERT_GT(rigid, 2000);
    EXPECT_GT(vegMoved, 0.9 * veg);
    EXPECT_LT(maxRigidFlow, 1e-3);
  }
}

TEST(Motion, VibrationMovesTheCameraButNoSurface) {
  const Scene scene = testScene();
  MotionParams m;
  m.vibration.enabled = true;
  const WindAnimator anim(scene, m, Pose{}, 3);
  EXPECT_TRUE(anim.plants().empty());
  CameraModel cam = testCamera(), next = testCamera();
  const Pose base = cam.pose;
  cam.pose = vibrationOffset(m.vibration, 3, 4) * base;
  next.pose = vibrationOffset(m.vibration, 3, 5) * base;
  // Deterministic per (seed, frame), different between frames, identity when disabled.
  EXPECT_EQ(norm(vibrationOffset(m.vibration, 3, 4).t - vibrationOffset(m.vibration, 3, 4).t), 0.0f);
  EXPECT_GT(norm(vibrationOffset(m.vibration, 3, 4).t - vibrationOffset(m.vibration, 3, 5).t), 0.0f);
  EXPECT_EQ(norm(vibrationOffset(VibrationParams{}, 3, 4).t), 0.0f);
  CameraParams cp;
  const MotionTruth mt = renderMotionTruth(scene, anim, m, cam, next, cp, 3, 4);
  EXPECT_EQ(cv::countNonZero(mt.moved), 0);
  EXPECT_EQ(cv::countNonZero(mt.windStep), 0);
  // Flow of about a pixel everywhere (1 mrad at fx = 114 px is ~0.1 px, so a few tenths).
  std::vector<cv::Mat> ch;
  cv::split(mt.flow, ch);
  cv::Mat mag;
  cv::magnitude(ch[0], ch[1], mag);
  const double mean = cv::mean(mag)[0];
  EXPECT_GT(mean, 0.02);
  EXPECT_LT(mean, 2.0);
}

TEST(Motion, IdenticalForOneAndTwoThreadsAndDeterministicPerSeed) {
  const Scene scene = testScene();
  MotionParams m = windOn(2);
  m.vibration.enabled = true;
  const CameraModel cam = testCamera();
  CameraParams cp;
  cp.leafFrame = 0;
  auto run = [&](int threads, std::uint64_t seed) {
    const int saved = cv::getNumThreads();
    cv::setNumThreads(threads);
    const WindAnimator anim(scene, m, Pose{}, seed);
    const Scene s = anim.sceneAt(m.timeOfFrame(6));
    MotionTruth mt = renderMotionTruth(s, anim, m, cam, cam, cp, seed, 6);
    CameraFrame cf = renderCamera(s, cam, cp, synth::bakedBandTable(), seed, 6);
    cv::setNumThreads(saved);
    return std::make_pair(mt, cf);
  };
  const auto [a, ca] = run(1, 5);
  const auto [b, cb] = run(2, 5);
  EXPECT_EQ(cv::norm(a.flow, b.flow, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.windOffset, b.windOffset, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(a.moved != b.moved), 0);
  for (int band = 0; band < kBandCount; ++band)
    EXPECT_EQ(cv::norm(ca.image.band(static_cast<Band>(band)), cb.image.band(static_cast<Band>(band)), cv::NORM_INF), 0.0);
  // Another seed gives other plant frequencies and phases, so other flow on the bushes.
  const auto [c, cc] = run(2, 6);
  EXPECT_GT(cv::norm(a.flow, c.flow, cv::NORM_INF), 0.0);
}

TEST(Motion, StaticFoliageRendersTheSameLeavesWithAFixedLeafFrame) {
  const Scene scene = testScene();
  const CameraModel cam = testCamera();
  CameraParams cp;
  cp.leafFrame = 0;
  const CameraFrame a = renderCamera(scene, cam, cp, synth::bakedBandTable(), 3, 1);
  const CameraFrame b = renderCamera(scene, cam, cp, synth::bakedBandTable(), 3, 2);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);  // same leaf hits
  EXPECT_GT(cv::norm(a.image.band(Band::Red), b.image.band(Band::Red), cv::NORM_INF), 0.0);  // fresh sensor noise
  cp.leafFrame = -1;  // default: a fresh turbid-medium sample per frame
  const CameraFrame c = renderCamera(scene, cam, cp, synth::bakedBandTable(), 3, 1);
  const CameraFrame d = renderCamera(scene, cam, cp, synth::bakedBandTable(), 3, 2);
  EXPECT_GT(cv::countNonZero(c.instanceIds != d.instanceIds) + cv::countNonZero(cv::abs(c.depth - d.depth) > 1e-3f), 0);
}

TEST(Motion, WriteFramesWritesMotionTruthAndAReadableManifest) {
  const auto dir = std::filesystem::temp_directory_path() / ("sylva_motion_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  SimulationParams p;
  p.preset = "off-road-tall-grass";
  p.seed = 4;
  p.frames = 3;
  p.frameStepM = 0;
  p.width = 96;
  p.height = 72;
  p.lidar = false;
  p.motion.wind.enabled = true;
  p.motion.wind.startFrame = 1;
  p.motion.vibration.enabled = true;
  int hooks = 0;
  const SimulationResult r = writeFrames(p, dir, [&](const FrameContext& c) { EXPECT_EQ(c.frame, hooks++); });
  EXPECT_EQ(hooks, 3);
  for (const char* f : {"camera_0000_flow.flo", "camera_0002_moved.png", "camera_0001_displacement.tiff", "motion.yaml"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // .flo layout: magic, width, height, then 2 floats per pixel.
  EXPECT_EQ(std::filesystem::file_size(dir / "camera_0000_flow.flo"), 12u + 96u * 72u * 8u);
  std::ifstream flo(dir / "camera_0000_flow.flo", std::ios::binary);
  float magic = 0;
  flo.read(reinterpret_cast<char*>(&magic), 4);
  EXPECT_EQ(magic, 202021.25f);
  // On a preset: every pixel the wind moved shows vegetation; rigid classes never move.
  const cv::Mat moved = cv::imread((dir / "camera_0002_moved.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat cls = cv::imread((dir / "camera_0002_class.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(moved.size(), cv::Size(96, 72));
  ASSERT_EQ(cls.size(), moved.size());
  int movedVeg = 0, veg = 0;
  for (int y = 0; y < cls.rows; ++y)
    for (int x = 0; x < cls.cols; ++x) {
      const bool isVeg = isVegetationClass(static_cast<SimClass>(cls.at<std::uint8_t>(y, x)));
      veg += isVeg ? 1 : 0;
      if (moved.at<std::uint8_t>(y, x) == 0) continue;
      EXPECT_TRUE(isVeg) << "moved pixel of class " << int(cls.at<std::uint8_t>(y, x)) << " at " << x << "," << y;
      ++movedVeg;
    }
  EXPECT_GT(movedVeg, veg / 20) << "the blower moves little of the visible vegetation";
  const cv::Mat movedBefore = cv::imread((dir / "camera_0000_moved.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(movedBefore), 0);  // frame 0 -> 1: the blower starts at frame 1
  const io::Dataset ds = io::openDataset("synthetic:" + dir.string());
  EXPECT_EQ(ds.items.size(), 3u);
  // The robot must halt while blowing.
  p.frameStepM = 1.0;
  EXPECT_THROW(p.validate(), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sylva::sim
