// 3D simulator speed (issue 6 budget: one 640x480 camera frame plus one 64-ring lidar scan of a
// default preset <= 1 s on 2 threads). Scene: forest-trail, seed 1, the rig of sim/frames.hpp at
// frame 0; lidar Velodyne HDL-64E (64 x 2083 beams). Reference in the same run: synth v1's 2D
// 640x480 scene (synth::generateScene), the per-frame cost the 3D renderer replaces.
//
// The camera, lidar and wind benchmarks also report `cpu_ms`: process CPU time per iteration summed over all threads
// (std::clock), next to Google Benchmark's wall ("Time", UseRealTime) and main-thread CPU.
// BM_WindFrame: one 640x480 frame of a wind sequence (off-road-tall-grass, blower on): displace
// the vegetation and refit the BVH (sceneAt), render the camera, render the motion truth.
// MultiCam (640x480 colour + 64x48 PMD, 4x4 sub-rays) and stereo pair (2 x 640x480) sit at the rig
// camera's pose; their reference in the same run is BM_Camera640x480.
//
//   build/bin/sim_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <ctime>

#include "sylva/sim/frames.hpp"
#include "sylva/sim/motion.hpp"
#include "sylva/sim/multicam.hpp"
#include "sylva/sim/stereo.hpp"
#include "sylva/synth/scene.hpp"

namespace {

using namespace sylva;

struct Fixture {
  sim::SimulationParams params;
  sim::Scene scene;
  sim::CameraModel camera;
  sim::LidarModel lidar;
  sim::MultiCamModel multicam = sim::MultiCamModel::standard();
  sim::StereoModel stereo = sim::StereoModel::standard();
  Fixture() : scene(sim::buildScene(sim::presetDescription("forest-trail"), 1)) {
    const sim::RigPoses rp = sim::rigPoses(scene, params, 0);
    camera = sim::rigCamera(params);
    camera.pose = multicam.colour.pose = stereo.left.pose = rp.camera;
    lidar = sim::LidarModel::velodyneHdl64e();
    lidar.pose = rp.lidar;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

class Threads {
 public:
  explicit Threads(int n) : saved_(cv::getNumThreads()) { cv::setNumThreads(n); }
  ~Threads() { cv::setNumThreads(saved_); }

 private:
  int saved_;
};

// Process CPU time (all threads) per iteration, as a counter.
class CpuClock {
 public:
  CpuClock() : start_(std::clock()) {}
  void report(benchmark::State& state) const {
    const double ms = 1000.0 * static_cast<double>(std::clock() - start_) / CLOCKS_PER_SEC;
    state.counters["cpu_ms"] = benchmark::Counter(ms / static_cast<double>(state.iterations()));
  }

 private:
  std::clock_t start_;
};

void BM_SceneBuildForestTrail(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(sim::buildScene(sim::presetDescription("forest-trail"), 1));
}

void BM_Camera640x480(benchmark::State& state) {
  const Fixture& f = fixture();
  Threads t(static_cast<int>(state.range(0)));
  std::uint64_t frame = 0;
  const CpuClock cpu;
  for (auto _ : state)
    benchmark::DoNotOptimize(sim::renderCamera(f.scene, f.camera, f.params.cameraParams, synth::bakedBandTable(), 1, frame++));
  cpu.report(state);
}

void BM_LidarHdl64e(benchmark::State& state) {
  const Fixture& f = fixture();
  Threads t(static_cast<int>(state.range(0)));
  std::uint64_t frame = 0;
  const CpuClock cpu;
  for (auto _ : state) benchmark::DoNotOptimize(sim::renderLidar(f.scene, f.lidar, synth::bakedBandTable(), 1, frame++));
  cpu.report(state);
}

// The budgeted quantity: camera frame + lidar scan (scene built once, outside the loop).
void BM_CameraPlusLidar(benchmark::State& state) {
  const Fixture& f = fixture();
  Threads t(static_cast<int>(state.range(0)));
  std::uint64_t frame = 0;
  const CpuClock cpu;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sim::renderCamera(f.scene, f.camera, f.params.cameraParams, synth::bakedBandTable(), 1, frame));
    benchmark::DoNotOptimize(sim::renderLidar(f.scene, f.lidar, synth::bakedBandTable(), 1, frame));
    ++frame;
  }
  cpu.report(state);
}

void BM_WindFrame(benchmark::State& state) {
  Threads t(static_cast<int>(state.range(0)));
  sim::SimulationParams p;
  p.frameStepM = 0;
  p.motion.wind.enabled = true;
  p.motion.wind.startFrame = 0;
  p.motion.vibration.enabled = true;
  p.cameraParams.leafFrame = 0;
  const sim::Scene scene = sim::buildScene(sim::presetDescription("off-road-tall-grass"), 1);
  const sim::RigPoses rp = sim::rigPoses(scene, p, 0);
  const sim::WindAnimator anim(scene, p.motion, rp.robot, 1);
  sim::CameraModel cam = sim::rigCamera(p);
  cam.pose = rp.camera;
  int frame = 5;
  const CpuClock cpu;
  for (auto _ : state) {
    const sim::Scene s = anim.sceneAt(p.motion.timeOfFrame(frame));
    benchmark::DoNotOptimize(sim::renderCamera(s, cam, p.cameraParams, synth::bakedBandTable(), 1, static_cast<std::uint64_t>(frame)));
    benchmark::DoNotOptimize(sim::renderMotionTruth(s, anim, p.motion, cam, cam, p.cameraParams, 1, frame));
    ++frame;
  }
  cpu.report(state);
}

void BM_MultiCamFrame(benchmark::State& state) {
  const Fixture& f = fixture();
  Threads t(static_cast<int>(state.range(0)));
  std::uint64_t frame = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(sim::renderMultiCam(f.scene, f.multicam, sim::MultiCamParams{}, synth::bakedBandTable(), 1, frame++));
}

void BM_StereoPair(benchmark::State& state) {
  const Fixture& f = fixture();
  Threads t(static_cast<int>(state.range(0)));
  std::uint64_t frame = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(sim::renderStereo(f.scene, f.stereo, sim::CameraParams{}, synth::bakedBandTable(), 1, frame++));
}

void BM_ReferenceSynthV1Scene640x480(benchmark::State& state) {
  Threads t(static_cast<int>(state.range(0)));
  synth::SceneParams p;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    p.seed = seed++;
    benchmark::DoNotOptimize(synth::generateScene(p));
  }
}

BENCHMARK(BM_SceneBuildForestTrail)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Camera640x480)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LidarHdl64e)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CameraPlusLidar)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WindFrame)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MultiCamFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StereoPair)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReferenceSynthV1Scene640x480)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
