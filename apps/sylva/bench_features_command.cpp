// sylva bench features — time the geometry eigen-features of one point cloud against the
// straightforward nanoflann + Eigen reference (sylva/features/geometry_reference.hpp), in the same
// run, and check that both agree.
//
//   sylva bench features --input CLOUD [--radii 0.3,0.5,0.8] [--min-points 3] [--organise ouster]
//                        [--window 1x2] [--threads 2] [--repeat 5] [--reference-repeat N] [--json]
//
// Unorganised clouds (Oakland .xyz_label_conf, KITTI .bin, PLY, PCD): multi-scale radius features
// (computeEigenFeaturesMultiScale) vs computeEigenFeaturesReference (one KD-tree search per point
// and radius). Organised clouds (PCD with HEIGHT > 1, or an Ouster .bin with --ouster): grid-window
// features (GridWindow, running sums) vs computeGridFeaturesReference (explicit window scan).
// Prints ONE JSON object with --json:
//   {"stage": "features", "neighbourhood": "radius"|"grid_window", "points": N,
//    ["width": cols, "height": rows,] "threads": T, "repeat": R, "median_ms", "median_cpu_ms",
//    "points_per_s", "points_per_cpu_s", "radii"|"window",
//    "reference": {"name", "median_ms", "median_cpu_ms", "points_per_s", "repeat"},
//    "speedup": reference median_ms / ours, "agreement": [{per scale: max eigenvalue differences,
//    count and NaN mismatches}]}
// Wall time is the median over --repeat timed runs after one untimed warm-up; CPU time is process
// CPU time (all threads), the robust figure on a shared machine. Threads: tbb::global_control for
// both implementations. Features are computed without eigenvectors stored (GeometryOptions
// withVectors = false) on both sides.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_timing.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/features/geometry.hpp"
#include "sylva/features/geometry_reference.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva/io/range_image.hpp"

namespace sylva::cli {
namespace {

struct BenchFeaturesOptions {
  std::string input;
  std::string radii = "0.3,0.5,0.8";
  int minPoints = 3;
  bool ouster = false;  // deprecated --ouster
  std::string organise = "none";
  std::string window = "1x2";
  bool wrap = true;
  int threads = 0;
  int repeat = 5;
  int referenceRepeat = 0;  // 0: same as repeat
  bool json = false;
};

std::vector<float> parseRadii(const std::string& text) {
  std::vector<float> r;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    std::size_t used = 0;
    float v = 0.0f;
    try {
      v = std::stof(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !(v > 0.0f))
      throw Error("--radii", "expected positive radii in metres separated by commas, got '" + text + "'");
    r.push_back(v);
  }
  if (r.empty() || r.size() > 16) throw Error("--radii", "give 1 to 16 radii");
  return r;
}

features::GridWindow parseWindow(const std::string& text, bool wrap) {
  int hr = -1, hc = -1;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &hr, &x, &hc, &extra) != 3 || x != 'x' || hr < 0 || hc < 0)
    throw Error("--window", "expected HALFROWSxHALFCOLS such as 1x2 (a 3 x 5 window), got '" + text + "'");
  return {hr, hc, 0.0f, wrap};
}

nlohmann::json agreementJson(const features::EigenFeatureSet& ours, const features::EigenFeatureSet& ref) {
  const features::FeatureAgreement a = features::compareFeatures(ours, ref);
  return {{"compared", a.compared},
          {"max_eigen_diff_of_lambda0", a.maxEigenDiffOfLambda0},
          {"max_eigen_relative", a.maxEigenRelative},
          {"max_normalised_diff", a.maxNormalisedDiff},
          {"count_mismatches", a.countMismatch},
          {"nan_mismatches", a.nanMismatch},
          {"counters_equal", a.countersEqual},
          {"insufficient", ours.insufficient},
          {"invalid", ours.invalid}};
}

void runBenchFeatures(const BenchFeaturesOptions& given) {
  BenchFeaturesOptions o = given;
  o.threads = threadCount(given.threads);
  o.ouster = organiseOuster(given.organise, given.ouster);
  if (o.repeat < 1 || o.repeat > 1000) throw Error("--repeat", "must be in [1, 1000]");
  if (o.referenceRepeat < 0 || o.referenceRepeat > 1000) throw Error("--reference-repeat", "must be in [0, 1000]");
  if (o.minPoints < 1) throw Error("--min-points", "must be >= 1");
  const std::vector<float> radii = parseRadii(o.radii);
  const features::GridWindow window = parseWindow(o.window, o.wrap);
  PointCloud cloud = io::readPointCloud(o.input);
  if (o.ouster) cloud = io::ousterRangeImage(cloud).organised;
  if (cloud.empty()) throw Error(o.input, "the cloud has no points");
  const int refRepeat = o.referenceRepeat > 0 ? o.referenceRepeat : o.repeat;
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(o.threads));
  const features::GeometryOptions opt{false};
  const double n = static_cast<double>(cloud.size());

  nlohmann::json out = {{"stage", "features"}, {"input", o.input}, {"points", cloud.size()},
                        {"threads", o.threads}, {"repeat", o.repeat}};
  Timing ours{}, ref{};
  std::string refName;
  if (cloud.grid.organised()) {
    features::EigenFeatureSet a, b;
    ours = medianTiming(o.repeat, [&] { a = features::computeEigenFeatures(cloud, window, opt); });
    ref = medianTiming(refRepeat, [&] { b = features::computeGridFeaturesReference(cloud, window, opt); });
    refName = "eigen_window_scan_selfadjoint_solver";
    out["neighbourhood"] = "grid_window";
    out["width"] = cloud.grid.cols;
    out["height"] = cloud.grid.rows;
    out["window"] = {{"halfRows", window.halfRows}, {"halfCols", window.halfCols}, {"wrapCols", window.wrapCols}};
    out["agreement"] = nlohmann::json::array({agreementJson(a, b)});
  } else {
    std::vector<features::EigenFeatureSet> a, b;
    ours = medianTiming(o.repeat, [&] { a = features::computeEigenFeaturesMultiScale(cloud, radii, o.minPoints, opt); });
    ref = medianTiming(refRepeat, [&] { b = features::computeEigenFeaturesReference(cloud, radii, o.minPoints, opt); });
    refName = "nanoflann_radius_per_scale_eigen_selfadjoint_solver";
    out["neighbourhood"] = "radius";
    out["radii"] = radii;
    out["min_points"] = o.minPoints;
    nlohmann::json agree = nlohmann::json::array();
    for (std::size_t s = 0; s < radii.size(); ++s) {
      nlohmann::json j = agreementJson(a[s], b[s]);
      j["radius"] = radii[s];
      agree.push_back(j);
    }
    out["agreement"] = agree;
  }
  out["median_ms"] = ours.wallMs;
  out["median_cpu_ms"] = ours.cpuMs;
  out["points_per_s"] = ours.wallMs > 0 ? n / (ours.wallMs * 1e-3) : 0.0;
  out["points_per_cpu_s"] = ours.cpuMs > 0 ? n / (ours.cpuMs * 1e-3) : 0.0;
  out["reference"] = {{"name", refName},
                      {"median_ms", ref.wallMs},
                      {"median_cpu_ms", ref.cpuMs},
                      {"points_per_s", ref.wallMs > 0 ? n / (ref.wallMs * 1e-3) : 0.0},
                      {"points_per_cpu_s", ref.cpuMs > 0 ? n / (ref.cpuMs * 1e-3) : 0.0},
                      {"repeat", refRepeat}};
  out["speedup"] = ours.wallMs > 0 ? ref.wallMs / ours.wallMs : 0.0;
  out["speedup_cpu"] = ours.cpuMs > 0 ? ref.cpuMs / ours.cpuMs : 0.0;
  if (o.json) {
    std::printf("%s\n", out.dump().c_str());
  } else {
    std::printf("features (%s) %zu points, %d thread(s): sylva %.1f ms (%.3f M points/s; CPU %.1f ms), "
                "reference %.1f ms (%.3f M points/s; CPU %.1f ms), %.1fx\n",
                out["neighbourhood"].get<std::string>().c_str(), cloud.size(), o.threads, ours.wallMs,
                out["points_per_s"].get<double>() / 1e6, ours.cpuMs, ref.wallMs,
                out["reference"]["points_per_s"].get<double>() / 1e6, ref.cpuMs, out["speedup"].get<double>());
  }
  std::fflush(stdout);
}

}  // namespace

void registerBenchFeaturesCommand(CLI::App& app, Context& /*ctx*/) {
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "features", "Geometry eigen-features: sylva vs a nanoflann + Eigen reference, same run");
  auto o = std::make_shared<BenchFeaturesOptions>();
  cmd->add_option("--input", o->input, "Point cloud (.xyz_label_conf, .bin, .ply, .pcd)")->required();
  cmd->add_option("--radii", o->radii, "Radii in metres for unorganised clouds")->capture_default_str();
  cmd->add_option("--min-points", o->minPoints, "Fewer neighbours give NaN (at least 3 always)")
      ->capture_default_str();
  addOrganiseOption(*cmd, o->organise, o->ouster);
  cmd->add_option("--window", o->window, "Grid window half-size HALFROWSxHALFCOLS (organised clouds)")
      ->capture_default_str();
  cmd->add_option("--wrap", o->wrap, "Grid windows wrap the last column to the first (360-degree scans)")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "TBB threads for both implementations (0 = all cores)")->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "Timed runs of sylva (median reported)")->capture_default_str();
  cmd->add_option("--reference-repeat", o->referenceRepeat, "Timed runs of the reference (0: --repeat)")
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->footer(
      "Examples:\n"
      "  sylva bench features --input ../shared/data/oakland/oakland_part3_an.xyz_label_conf --radii 0.5 --repeat 2 --json\n"
      "  sylva bench features --input ../shared/data/rellis3d-example/000104.bin --organise ouster --repeat 3 --json");
  cmd->callback([o] { runBenchFeatures(*o); });
}

}  // namespace sylva::cli
