// Geometry feature throughput: sylva's multi-scale voxel-grid eigen-features against the
// straightforward nanoflann + Eigen reference of sylva/features/geometry_reference.hpp (one
// KD-tree radius search per point and scale, two-pass Eigen covariance, iterative
// SelfAdjointEigenSolver) and against a less naive variant that shares one search at the largest
// radius between the scales, measured in the same process at 1 and 2 TBB threads; plus
// organised-grid window features on a 64 x 2048 Ouster scan against a per-window Eigen reference.
//
// Data: ../shared/data/oakland/oakland_part3_an.xyz_label_conf (100k points) and
// ../shared/data/rellis3d-example/000104.bin; synthetic stand-ins when missing (the source is
// printed). Times are wall clock (the work is multi-threaded); points/s counters are per call.
#include <benchmark/benchmark.h>
#include <nanoflann.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sylva/core/point_cloud.hpp"
#include "sylva/features/geometry.hpp"
#include "sylva/features/geometry_reference.hpp"
#include "sylva/features/geometry_region.hpp"

namespace {

namespace fs = std::filesystem;
const std::vector<float> kRadii = {0.3f, 0.5f, 0.8f};

fs::path dataDir() {
  if (const char* env = std::getenv("SYLVA_DATA_DIR"); env && *env) return env;
  return SYLVA_DEFAULT_DATA_DIR;
}

struct Named {
  sylva::PointCloud cloud;
  std::string source;
};

// Synthetic urban-like cloud: ground plane, a wall, poles, wires and foliage blobs at ~Oakland
// density (a few hundred points per 0.8 m sphere on surfaces).
sylva::PointCloud syntheticCloud(std::size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 1.0f);
  sylva::PointCloud c;
  c.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float t = u(rng);
    if (t < 0.5f) c.push(40 * u(rng), 40 * u(rng), 0.01f * g(rng));
    else if (t < 0.7f) c.push(40 * u(rng), 20.0f + 0.01f * g(rng), 8 * u(rng));
    else if (t < 0.75f) c.push(10.0f + 0.03f * g(rng), 5.0f + 0.03f * g(rng), 6 * u(rng));
    else if (t < 0.8f) c.push(40 * u(rng), 10.0f + 0.01f * g(rng), 7.0f + 0.01f * g(rng));
    else c.push(25.0f + 1.5f * g(rng), 8.0f + 1.5f * g(rng), 4.0f + 1.5f * g(rng));
  }
  return c;
}

const Named& oakland() {
  static const Named n = [] {
    Named r;
    const fs::path p = dataDir() / "oakland" / "oakland_part3_an.xyz_label_conf";
    std::ifstream in(p);
    std::string line;
    while (in && std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ss(line);
      float x, y, z;
      if (ss >> x >> y >> z) r.cloud.push(x, y, z);
    }
    if (r.cloud.empty()) {
      r.cloud = syntheticCloud(100000);
      r.source = "synthetic 100000-point stand-in (Oakland file missing)";
    } else {
      r.source = p.filename().string() + " (" + std::to_string(r.cloud.size()) + " points)";
    }
    return r;
  }();
  return n;
}

// RELLIS Ouster file order is column-major (point i = ring i % 64 of column i / 64); the grid
// wants ring-major rows, so transpose. All-zero points are missing returns.
const Named& ouster() {
  static const Named n = [] {
    Named r;
    const fs::path p = dataDir() / "rellis3d-example" / "000104.bin";
    std::ifstream in(p, std::ios::binary);
    std::vector<float> raw(131072 * 4);
    if (in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 4))) {
      const int rows = 64, cols = 2048;
      r.cloud.x.resize(131072);
      r.cloud.y.resize(131072);
      r.cloud.z.resize(131072);
      r.cloud.valid.resize(131072);
      for (int i = 0; i < rows * cols; ++i) {
        const int ring = i % rows, col = i / rows;
        const std::size_t d = static_cast<std::size_t>(ring) * cols + col;
        const float* q = &raw[static_cast<std::size_t>(i) * 4];
        const bool ok = q[0] != 0.0f || q[1] != 0.0f || q[2] != 0.0f;
        r.cloud.x[d] = ok ? q[0] : NAN;
        r.cloud.y[d] = ok ? q[1] : NAN;
        r.cloud.z[d] = ok ? q[2] : NAN;
        r.cloud.valid[d] = ok;
      }
      r.cloud.grid = {rows, cols};
      r.source = "RELLIS-3D 000104.bin (64 x 2048 Ouster, 41% missing)";
    } else {
      // Synthetic 64 x 2048 scan of flat ground 1.8 m below the sensor plus a cylinder wall.
      const int rows = 64, cols = 2048;
      for (int ring = 0; ring < rows; ++ring)
        for (int col = 0; col < cols; ++col) {
          const double el = (17.0 - 33.0 * ring / 63.0) * M_PI / 180.0;
          const double az = 2.0 * M_PI * col / cols;
          double range = el < -0.02 ? 1.8 / std::sin(-el) : 20.0;
          range = std::min(range, 20.0 / std::cos(el));
          r.cloud.push(static_cast<float>(range * std::cos(el) * std::cos(az)),
                       static_cast<float>(range * std::cos(el) * std::sin(az)),
                       static_cast<float>(range * std::sin(el)));
        }
      r.cloud.valid.assign(r.cloud.size(), 1);
      r.cloud.grid = {rows, cols};
      r.source = "synthetic 64 x 2048 scan (RELLIS file missing)";
    }
    return r;
  }();
  return n;
}

// ---- the straightforward reference -----------------------------------------------------------
struct CloudAdaptor {
  const sylva::PointCloud* c;
  std::size_t kdtree_get_point_count() const { return c->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return d == 0 ? c->x[i] : (d == 1 ? c->y[i] : c->z[i]); }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3,
                                                 std::uint32_t>;

// The shared-query variant: per point one radius search at the largest radius (sorted by
// distance), then for every scale the covariance of the neighbours inside that radius and an
// iterative Eigen solve. Output: the three eigenvalues per point and scale (enough to keep the work
// from being optimised away).
std::vector<float> sharedQueryFeatures(const sylva::PointCloud& cloud, const std::vector<float>& radii) {
  CloudAdaptor ad{&cloud};
  Tree tree(3, ad, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  const std::size_t n = cloud.size(), s = radii.size();
  std::vector<float> out(n * s * 3);
  const float rmax = radii.back();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const auto& range) {
    std::vector<std::pair<std::uint32_t, float>> hits;
    nanoflann::SearchParams params;
    params.sorted = true;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const float q[3] = {cloud.x[i], cloud.y[i], cloud.z[i]};
      tree.radiusSearch(q, rmax * rmax, hits, params);
      for (std::size_t k = 0; k < s; ++k) {
        const float r2 = radii[k] * radii[k];
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        std::size_t m = 0;
        for (; m < hits.size() && hits[m].second <= r2; ++m)
          mean += Eigen::Vector3d(cloud.x[hits[m].first], cloud.y[hits[m].first], cloud.z[hits[m].first]);
        float* o = &out[(i * s + k) * 3];
        if (m < 3) {
          o[0] = o[1] = o[2] = NAN;
          continue;
        }
        mean /= double(m);
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::size_t a = 0; a < m; ++a) {
          const Eigen::Vector3d d =
              Eigen::Vector3d(cloud.x[hits[a].first], cloud.y[hits[a].first], cloud.z[hits[a].first]) - mean;
          cov += d * d.transpose();
        }
        cov /= double(m);
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
        for (int e = 0; e < 3; ++e) o[e] = static_cast<float>(es.eigenvalues()[2 - e]);
      }
    }
  });
  return out;
}

// ---- benchmarks ------------------------------------------------------------------------------
void BM_Radius3Scale_Sylva(benchmark::State& state) {
  const auto& c = oakland().cloud;
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    arena.execute([&] {
      auto r = sylva::features::computeEigenFeaturesMultiScale(c, kRadii, 3, {false});
      benchmark::DoNotOptimize(r.data());
    });
  }
  state.counters["Mpoints/s"] = benchmark::Counter(double(c.size()) * state.iterations() / 1e6,
                                                   benchmark::Counter::kIsRate);
}

void BM_Radius3Scale_NanoflannEigen(benchmark::State& state) {
  const auto& c = oakland().cloud;
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    arena.execute([&] {
      auto r = sylva::features::computeEigenFeaturesReference(c, kRadii, 3, {false});
      benchmark::DoNotOptimize(r.data());
    });
  }
  state.counters["Mpoints/s"] = benchmark::Counter(double(c.size()) * state.iterations() / 1e6,
                                                   benchmark::Counter::kIsRate);
}

void BM_Radius3Scale_NanoflannEigenSharedQuery(benchmark::State& state) {
  const auto& c = oakland().cloud;
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    arena.execute([&] {
      auto r = sharedQueryFeatures(c, kRadii);
      benchmark::DoNotOptimize(r.data());
    });
  }
  state.counters["Mpoints/s"] = benchmark::Counter(double(c.size()) * state.iterations() / 1e6,
                                                   benchmark::Counter::kIsRate);
}

void gridCase(benchmark::State& state, const sylva::features::GridWindow& w) {
  const auto& c = ouster().cloud;
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    arena.execute([&] {
      auto r = sylva::features::computeEigenFeatures(c, w, {false});
      benchmark::DoNotOptimize(r.lambda0.data());
    });
  }
  state.counters["Mpoints/s"] = benchmark::Counter(double(c.size()) * state.iterations() / 1e6,
                                                   benchmark::Counter::kIsRate);
}
void BM_GridWindow3x5_RunningSums(benchmark::State& state) { gridCase(state, {1, 2, 0.0f, true}); }
void BM_GridWindow3x5_EigenReference(benchmark::State& state) {
  const auto& c = ouster().cloud;
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state)
    arena.execute([&] {
      auto r = sylva::features::computeGridFeaturesReference(c, {1, 2, 0.0f, true}, {false});
      benchmark::DoNotOptimize(r.lambda0.data());
    });
  state.counters["Mpoints/s"] = benchmark::Counter(double(c.size()) * state.iterations() / 1e6,
                                                   benchmark::Counter::kIsRate);
}
void BM_GridWindow3x5_MaxDistance(benchmark::State& state) { gridCase(state, {1, 2, 0.5f, true}); }

// Block "segments" of 8 rings x 32 columns stand in for a graph segmentation (the segmentation
// module is separate); what is timed is the per-segment feature work of ch. 8 on a full scan.
std::vector<std::int32_t> blockSegments(const sylva::PointCloud& c, int& count) {
  const int bc = c.grid.cols / 32;
  count = (c.grid.rows / 8) * bc;
  std::vector<std::int32_t> seg(c.size());
  for (int r = 0; r < c.grid.rows; ++r)
    for (int k = 0; k < c.grid.cols; ++k) seg[static_cast<std::size_t>(r) * c.grid.cols + k] = (r / 8) * bc + k / 32;
  return seg;
}
void BM_GridWindow3x5_SameSegment(benchmark::State& state) {
  const auto& c = ouster().cloud;
  int count = 0;
  sylva::features::SameSegment same;
  same.segmentOfPoint = blockSegments(c, count);
  same.base = sylva::features::GridWindow{1, 2, 0.0f, true};
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state)
    arena.execute([&] { benchmark::DoNotOptimize(sylva::features::computeEigenFeatures(c, same, {false}).lambda0.data()); });
  state.counters["Mpoints/s"] = benchmark::Counter(double(c.size()) * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}
void BM_NdvierAndPlaneFits(benchmark::State& state) {
  const auto& c = ouster().cloud;
  int count = 0;
  const auto seg = blockSegments(c, count);
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state)
    arena.execute([&] {
      benchmark::DoNotOptimize(sylva::features::computeNdvier(c, seg, count).perPoint.data());
      benchmark::DoNotOptimize(sylva::features::fitRegionPlanes(c, seg, count).regions.data());
    });
  state.counters["Mpoints/s"] = benchmark::Counter(double(c.size()) * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}

// Wall time is what a robot sees; process CPU time (all threads) is what survives a loaded
// machine — both are reported, and the closing table gives points/s for each.
BENCHMARK(BM_Radius3Scale_Sylva)->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Radius3Scale_NanoflannEigen)->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Radius3Scale_NanoflannEigenSharedQuery)->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridWindow3x5_RunningSums)->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridWindow3x5_EigenReference)->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridWindow3x5_MaxDistance)->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridWindow3x5_SameSegment)->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NdvierAndPlaneFits)->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

// Console output plus a closing table: points/s per variant and sylva's ratio to the reference
// at the same thread count (median aggregate when --benchmark_repetitions is given).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const std::string name = r.benchmark_name();
      const std::string base = name.substr(0, name.find("/process_time"));
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        seconds_[base] = r.GetAdjustedRealTime();
        cpu_[base] = r.GetAdjustedCPUTime();
        fromMedian_.insert(base);
      } else if (r.run_type == Run::RT_Iteration && !fromMedian_.count(base)) {
        seconds_[base] = r.GetAdjustedRealTime();
        cpu_[base] = r.GetAdjustedCPUTime();
      }
    }
  }
  void printRatios() const {
    std::printf("\n3-scale radius (0.3/0.5/0.8 m) eigen-features, %s:\n", oakland().source.c_str());
    for (const char* t : {"1", "2"}) {
      const std::string ours = std::string("BM_Radius3Scale_Sylva/") + t;
      const double n = double(oakland().cloud.size());
      const auto a = find(seconds_, ours), ac = find(cpu_, ours);
      if (a <= 0) continue;
      std::printf("  threads %s: sylva wall %.3f M points/s, per CPU-second %.3f M points\n", t, n / a / 1e3,
                  n / ac / 1e3);
      for (const char* ref : {"BM_Radius3Scale_NanoflannEigen/", "BM_Radius3Scale_NanoflannEigenSharedQuery/"}) {
        const auto b = find(seconds_, std::string(ref) + t), bc = find(cpu_, std::string(ref) + t);
        if (b > 0)
          std::printf("    vs %s: wall %.3f M points/s (ratio %.2fx), per CPU-second %.3f M points (ratio %.2fx)\n",
                      ref, n / b / 1e3, b / a, n / bc / 1e3, bc / ac);
      }
    }
    std::printf("grid-window features, %s:\n", ouster().source.c_str());
    for (const char* v : {"BM_GridWindow3x5_RunningSums", "BM_GridWindow3x5_EigenReference", "BM_GridWindow3x5_MaxDistance", "BM_GridWindow3x5_SameSegment",
                          "BM_NdvierAndPlaneFits"})
      for (const char* t : {"1", "2"}) {
        const auto a = find(seconds_, std::string(v) + "/" + t), ac = find(cpu_, std::string(v) + "/" + t);
        if (a > 0)
          std::printf("  %s threads %s: wall %.2f M points/s, per CPU-second %.2f M points\n", v, t,
                      double(ouster().cloud.size()) / a / 1e3, double(ouster().cloud.size()) / ac / 1e3);
      }
  }

 private:
  static double find(const std::map<std::string, double>& m, const std::string& k) {
    const auto it = m.find(k);
    return it == m.end() ? -1.0 : it->second;  // milliseconds (the benchmarks' unit)
  }
  std::map<std::string, double> seconds_, cpu_;
  std::set<std::string> fromMedian_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::printf("unorganised: %s\norganised: %s\n", oakland().source.c_str(), ouster().source.c_str());
  {
    // Density context for the numbers: mean neighbours (query included) per radius.
    const auto f = sylva::features::computeEigenFeaturesMultiScale(oakland().cloud, kRadii, 3, {false});
    for (std::size_t s = 0; s < kRadii.size(); ++s) {
      double sum = 0;
      for (int v : f[s].neighbours) sum += v;
      std::printf("  r = %.1f m: mean %.1f neighbours, %zu points with < 3\n", kRadii[s],
                  sum / double(f[s].size()), f[s].insufficient);
    }
    // Accuracy against the reference on the same cloud (eigenvalues relative to lambda0).
    const auto ref = sylva::features::computeEigenFeaturesReference(oakland().cloud, kRadii, 3, {false});
    for (std::size_t s = 0; s < kRadii.size(); ++s) {
      const auto a = sylva::features::compareFeatures(f[s], ref[s]);
      std::printf("  r = %.1f m vs reference: max |dl|/l0 %.2e, max |dl|/l %.2e, normalised %.2e, "
                  "count mismatches %zu, NaN mismatches %zu\n",
                  kRadii[s], a.maxEigenDiffOfLambda0, a.maxEigenRelative, a.maxNormalisedDiff, a.countMismatch,
                  a.nanMismatch);
    }
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.printRatios();
  benchmark::Shutdown();
  return 0;
}
