// sylva bench depth — time stereo matching + fitting-plane correction on one pair, with the
// per-stage breakdown and OpenCV's WLS post-filter (the competing refinement) timed in the same
// run; with --truth also the quality of all six maps (raw BM / SGBM, both + WLS, both corrected).
//
//   sylva bench depth --left L --right R [--matcher bm|sgbm] [--num-disparities 64] [--threads 2]
//                     [--repeat 20] [--truth GT [--scale S] [--mask NONOCC]] [--set k=v ...] [--json]
//
// Prints ONE JSON object (with --json):
//   {"stage": "depth", "width", "height", "threads", "repeat", "matcher", "median_ms" (matcher +
//    correction), "median_cpu_ms", "matcher_ms", "correction_ms", "stages": {"segmentation",
//    "denoise_fit", "uniform", "fill"} (median ms), "facets", "reference": {"name":
//    "opencv_wls_filter", "median_ms"}, "correction_vs_wls": reference / correction,
//    "quality": {"bm": {...}, "sgbm", "bm_wls", "sgbm_wls", "bm_corrected", "sgbm_corrected"}}
// Every timed call runs once untimed first (bench_timing.hpp).
#include <opencv2/core/utility.hpp>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_timing.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "depth_support.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/depth_metrics.hpp"
#include "sylva/io/disparity_io.hpp"

namespace sylva::cli {
namespace {

struct BenchDepthOptions {
  StereoPairFiles pair;
  MatcherOptions matcher;
  std::string truth, mask, occluded, params;
  double scale = 0.0;
  std::vector<std::string> sets;
  int threads = 0;
  int repeat = 20;
  bool json = false;
};

void runBenchDepth(const BenchDepthOptions& o) {
  if (o.repeat < 1 || o.repeat > 10000) throw Error("--repeat", "must be in [1, 10000]");
  const int threads = threadCount(o.threads);
  const depth::MatcherKind kind = matcherKind(o.matcher.matcher);
  const depth::StereoMatchParams mp = matchParams(o.matcher, kind, false);
  const depth::PlaneFitCorrector corrector(correctorParams(o.params, o.sets));
  const StereoViews views = readStereoViews(o.pair);
  cv::setNumThreads(threads);

  // The timed pipeline: matcher, then the correction on its output.
  std::vector<double> matcherMs, correctionMs, totalMs, cpuMs;
  std::map<std::string, std::vector<double>> stageMs;
  depth::PlaneFitResult last;
  for (int i = -1; i < o.repeat; ++i) {  // i = -1: warm-up, not recorded
    const double c0 = processCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    const depth::StereoMatch m = matchFiles(views, o.pair, mp);
    const auto t1 = std::chrono::steady_clock::now();
    last = correctFiles(corrector, views.left, m.disparity, o.pair.left, "matcher output");
    const auto t2 = std::chrono::steady_clock::now();
    if (i < 0) continue;
    const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    matcherMs.push_back(ms(t0, t1));
    correctionMs.push_back(ms(t1, t2));
    totalMs.push_back(ms(t0, t2));
    cpuMs.push_back(processCpuMs() - c0);
    for (const StageTiming& s : last.timings.stages())
      if (s.ms) stageMs[s.name].push_back(*s.ms);
  }
  // Reference: OpenCV's WLS refinement of the same matcher (left match + right match + filter),
  // what a user would run instead of matcher + correction.
  const Timing wls = medianTiming(o.repeat, [&] { matchFiles(views, o.pair, matchParams(o.matcher, kind, true)); });
  const double matcherMedian = median(matcherMs);
  nlohmann::json stages = nlohmann::json::object();
  for (const StageTiming& s : last.timings.stages())
    if (stageMs.count(s.name)) stages[s.name] = median(stageMs[s.name]);
  nlohmann::json j = {{"stage", "depth"},
                      {"left", o.pair.left},
                      {"width", views.left.cols},
                      {"height", views.left.rows},
                      {"threads", threads},
                      {"repeat", o.repeat},
                      {"matcher", depth::matcherName(kind)},
                      {"median_ms", median(totalMs)},
                      {"median_cpu_ms", median(cpuMs)},
                      {"matcher_ms", matcherMedian},
                      {"correction_ms", median(correctionMs)},
                      {"stages", stages},
                      {"facets", last.facets.count},
                      {"parameters", corrector.params().toJson()},
                      {"reference", {{"name", "opencv_wls_filter"}, {"median_ms", wls.wallMs},
                                     {"filter_only_ms", std::max(0.0, wls.wallMs - matcherMedian)}}},
                      {"correction_vs_wls", wls.wallMs / std::max(1e-9, median(correctionMs))}};
  if (!o.truth.empty()) {
    const cv::Mat truth = io::readDisparity(o.truth, o.scale);
    if (truth.size() != views.left.size()) throw Error(o.truth, "size differs from the views'");
    const cv::Mat mask = nonOccludedMask(o.mask, o.occluded, truth.size());
    const Segmentation facets = evaluationFacets(views.left);
    nlohmann::json quality = nlohmann::json::object();
    for (const auto& [name, d] : baselineDisparities(views, o.pair, o.matcher, &corrector))
      quality[name] = eval::toJson(eval::evaluateDisparity(d, truth, mask, &facets));
    j["quality"] = quality;
  }
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("depth %dx%d, %d thread(s): %s %.1f ms + correction %.1f ms = %.1f ms (WLS refinement %.1f ms)\n",
              views.left.cols, views.left.rows, threads, depth::matcherName(kind), matcherMedian, median(correctionMs),
              median(totalMs), wls.wallMs);
  if (j.contains("quality"))
    for (const auto& [name, q] : j["quality"].items())
      std::printf("  %-15s bad1 %6.2f %%  bad2 %6.2f %%  coverage %6.2f %%\n", name.c_str(), 100 * q["bad1"].get<double>(),
                  100 * q["bad2"].get<double>(), 100 * q["coverage"].get<double>());
}

}  // namespace

void registerBenchDepthCommand(CLI::App& app, Context&) {
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "depth", "Time stereo matching + fitting-plane correction against OpenCV's WLS refinement (one pair)");
  auto o = std::make_shared<BenchDepthOptions>();
  cmd->add_option("--left", o->pair.left, "Left view of a rectified pair")->required();
  cmd->add_option("--right", o->pair.right, "Right view")->required();
  addMatcherOptions(*cmd, o->matcher, true);
  cmd->add_option("--truth", o->truth, "Ground-truth disparity: adds the quality of all six maps");
  cmd->add_option("--scale", o->scale, "Stored value per pixel of disparity in --truth (0 = format default)");
  cmd->add_option("--mask", o->mask, "Non-occluded mask for bad1_nonocc");
  cmd->add_option("--occluded", o->occluded, "Occlusion mask (255 = occluded, as the simulator's stereo_*_occlusion.png)")
      ->excludes("--mask");
  cmd->add_option("--params", o->params, "Corrector parameter file (JSON)");
  cmd->add_option("--set", o->sets, "Override a corrector parameter (repeatable)");
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "Timed repetitions (median reported)")->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->footer(
      "Examples:\n"
      "  sylva bench depth --left ../shared/data/middlebury-cones/left_rgb.tif "
      "--right ../shared/data/middlebury-cones/right_rgb.tif --threads 2 --repeat 5 "
      "--truth ../shared/data/middlebury-cones/disp_left.tif --json");
  cmd->callback([o]() { runBenchDepth(*o); });
}

}  // namespace sylva::cli
