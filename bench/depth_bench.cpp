// Fitting-plane depth correction (§2.5.1) on Middlebury Cones at 450x375, 2 threads: the correction
// alone, StereoBM alone, BM + correction, and OpenCV's WLS refinement of BM (left + right match +
// filter, the competing post-processing) as the same-process reference.
//
// Budget (issue 18): correction <= 30 ms, BM + correction <= 40 ms. Compare BM_Correction with
// BM_WlsRefinement - BM_StereoBM (what the WLS filter adds to BM) for the ratio.
//
// Run: build/bin/depth_bench [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "sylva/depth/plane_fit_corrector.hpp"
#include "sylva/depth/stereo_matching.hpp"
#include "sylva/io/band_layout.hpp"

namespace {

namespace fs = std::filesystem;
namespace depth = sylva::depth;

struct ConesPair {
  cv::Mat left, right, guide, bmDisparity;
  bool ok = false;
};

const ConesPair& cones() {
  static const ConesPair pair = [] {
    ConesPair p;
    const char* env = std::getenv("SYLVA_DATA_DIR");
    const fs::path dir = fs::path(env && *env ? env : SYLVA_DEFAULT_DATA_DIR) / "middlebury-cones";
    if (!fs::exists(dir / "left_rgb.tif")) return p;
    p.left = sylva::io::readImageFile(dir / "left_rgb.tif");
    p.right = sylva::io::readImageFile(dir / "right_rgb.tif");
    p.guide = depth::toGuideColour(p.left);
    p.bmDisparity = depth::matchStereo(p.left, p.right, depth::StereoMatchParams{}).disparity;
    p.ok = true;
    return p;
  }();
  return pair;
}

bool ready(benchmark::State& state) {
  cv::setNumThreads(2);
  if (cones().ok) return true;
  state.SkipWithError("../shared/data/middlebury-cones missing (set SYLVA_DATA_DIR)");
  return false;
}

void BM_Correction(benchmark::State& state) {
  if (!ready(state)) return;
  const depth::PlaneFitCorrector corrector;
  for (auto _ : state) benchmark::DoNotOptimize(corrector.correct(cones().guide, cones().bmDisparity));
}
BENCHMARK(BM_Correction)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StereoBM(benchmark::State& state) {
  if (!ready(state)) return;
  for (auto _ : state) benchmark::DoNotOptimize(depth::matchStereo(cones().left, cones().right, {}));
}
BENCHMARK(BM_StereoBM)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StereoBMPlusCorrection(benchmark::State& state) {
  if (!ready(state)) return;
  const depth::PlaneFitCorrector corrector;
  for (auto _ : state) {
    const depth::StereoMatch m = depth::matchStereo(cones().left, cones().right, {});
    benchmark::DoNotOptimize(corrector.correct(depth::toGuideColour(cones().left), m.disparity));
  }
}
BENCHMARK(BM_StereoBMPlusCorrection)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WlsRefinement(benchmark::State& state) {
  if (!ready(state)) return;
  depth::StereoMatchParams p;
  p.wls = true;
  for (auto _ : state) benchmark::DoNotOptimize(depth::matchStereo(cones().left, cones().right, p));
}
BENCHMARK(BM_WlsRefinement)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
