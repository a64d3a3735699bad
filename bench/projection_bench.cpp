// Projection throughput: calibration::projectCloud (transform, plumb_bob distortion, bounds,
// z-buffer, per-point pixel) on the 131072-point RELLIS-3D Ouster scan with its own rig
// (transforms.yaml inverted, camera_info.txt, 1920 x 1200), against cv::projectPoints on the same
// points in the same process (transform + distortion only: no bounds, no z-buffer, so the
// reference does less work). Budget (issue 14): <= 2 ms per scan. A second pair adds a plumb_bob
// distortion so the distorted path is timed too.
//
// Data: ../shared/data/rellis3d-example; without it the benchmark reports an error and skips.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>

#include <cstdlib>
#include <filesystem>

#include "sylva/calibration/projection.hpp"
#include "sylva/io/calibration_file.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace {

namespace fs = std::filesystem;

fs::path dataDir() {
  if (const char* env = std::getenv("SYLVA_DATA_DIR"); env && *env) return env;
  return SYLVA_DEFAULT_DATA_DIR;
}

struct Scene {
  sylva::PointCloud cloud;
  sylva::calibration::Rig rig;
  bool ok = false;
};

const Scene& rellis() {
  static const Scene s = [] {
    Scene out;
    const fs::path dir = dataDir() / "rellis3d-example";
    if (!fs::exists(dir / "000104.bin")) return out;
    out.cloud = sylva::io::readPointCloud(dir / "000104.bin");
    const sylva::CalibrationTable info = sylva::io::readCalibrationFile(dir / "camera_info.txt");
    const sylva::CalibrationTable tf = sylva::io::readCalibrationFile(dir / "transforms.yaml");
    out.rig = sylva::calibration::rigFromTables({&info, &tf}, {1920, 1200});
    out.ok = true;
    return out;
  }();
  return s;
}

sylva::calibration::Rig withDistortion(sylva::calibration::Rig rig, bool distorted) {
  if (distorted) {
    rig.camera.k1 = -0.12;
    rig.camera.k2 = 0.03;
    rig.camera.p1 = 0.0005;
    rig.camera.p2 = -0.0003;
  }
  return rig;
}

void BM_ProjectCloud(benchmark::State& state) {
  const Scene& s = rellis();
  if (!s.ok) {
    state.SkipWithError("rellis3d-example missing");
    return;
  }
  const sylva::calibration::Rig rig = withDistortion(s.rig, state.range(0) != 0);
  for (auto _ : state) {
    sylva::calibration::CloudProjection p = sylva::calibration::projectCloud(s.cloud, rig);
    benchmark::DoNotOptimize(p.landed);
  }
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(s.cloud.size()),
                                                  benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ProjectCloud)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_CvProjectPoints(benchmark::State& state) {
  const Scene& s = rellis();
  if (!s.ok) {
    state.SkipWithError("rellis3d-example missing");
    return;
  }
  const sylva::calibration::Rig rig = withDistortion(s.rig, state.range(0) != 0);
  std::vector<cv::Point3f> pts;
  for (std::size_t i = 0; i < s.cloud.size(); ++i)
    pts.emplace_back(s.cloud.x[i], s.cloud.y[i], s.cloud.z[i]);
  cv::Matx33d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = rig.lidarToCamera.R(r, c);
  cv::Vec3d rvec;
  cv::Rodrigues(R, rvec);
  const cv::Vec3d tvec(rig.lidarToCamera.t.x(), rig.lidarToCamera.t.y(), rig.lidarToCamera.t.z());
  std::vector<cv::Point2f> out;
  for (auto _ : state) {
    cv::projectPoints(pts, rvec, tvec, cv::Mat(rig.camera.matrix()),
                      rig.camera.distortionCoefficients(), out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(s.cloud.size()),
                                                  benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_CvProjectPoints)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
