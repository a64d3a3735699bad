// sylva bench — time one stage of sylva against a reference implementation in the same process.
//
//   sylva bench segment --input IMG [--layout L] [--bands ...] [--resize 640x480] [--threads 0]
//                       [--repeat 10] [--json]
//
// Prints ONE JSON object (with --json; a readable line otherwise):
//   {"stage": "segment", "width": W, "height": H, "threads": T, "repeat": N, "median_ms": ...,
//    "segments": ..., "parameters": {...},
//    "reference": {"name": "opencv_ximgproc_graphsegmentation", "median_ms": ..., "segments": ...},
//    "speedup": reference median / our median}
// median_ms is wall time; median_cpu_ms (process CPU time, both) is added because on a shared
// machine wall time also counts the time other jobs hold the cores.
// Both run on the same planes with the same sigma, k and min_size, after one untimed warm-up run
// each; cv::setNumThreads(threads) applies to both. OpenCV's segmenter knows no connectivity or
// pyramid option: the reference is always 4-connected at full size. benchGroup() lets other files add stages.
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_timing.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "segment_support.hpp"
#include "sylva/core/error.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::cli {

namespace {

struct BenchSegmentOptions {
  std::vector<std::string> inputs;
  std::string layout;
  std::string bands;
  std::string resize;
  int threads = 0;
  int repeat = 10;
  bool json = false;
  segmentation::ImageParams params;
};

cv::Size parseResize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 1 || h < 1)
    throw Error("--resize", "expected WIDTHxHEIGHT such as 640x480, got '" + text + "'");
  return {w, h};
}

void runBenchSegment(const BenchSegmentOptions& given) {
  BenchSegmentOptions opt = given;
  opt.threads = threadCount(given.threads);
  validateSegmentParams(opt.params);
  if (opt.repeat < 1 || opt.repeat > 10000) throw Error("--repeat", "must be in [1, 10000]");
  const std::vector<SegmentInput> items = segmentInputs(opt.inputs, opt.layout, opt.bands);
  if (items.size() != 1) throw Error("--input", "bench takes one image");
  LoadedImage img = loadSegmentInput(items.front());
  if (!opt.resize.empty()) {
    const cv::Size size = parseResize(opt.resize);
    cv::resize(img.planes, img.planes, size, 0, 0, cv::INTER_AREA);
    if (!img.valid.empty()) cv::resize(img.valid, img.valid, size, 0, 0, cv::INTER_NEAREST);
  }
  cv::setNumThreads(opt.threads);

  segmentation::Workspace ws;
  Segmentation ours;
  const Timing oursT = medianTiming(opt.repeat, [&] {
    ours = segmentation::segmentImage(img.planes, opt.params, img.valid, &ws);
  });
  auto reference = cv::ximgproc::segmentation::createGraphSegmentation(
      opt.params.sigma, static_cast<float>(opt.params.k), opt.params.minSize);
  cv::Mat theirs;
  const Timing refT = medianTiming(opt.repeat, [&] { reference->processImage(img.planes, theirs); });
  const double oursMs = oursT.wallMs, refMs = refT.wallMs;
  double lo = 0.0, hi = -1.0;
  cv::minMaxLoc(theirs, &lo, &hi);

  const nlohmann::json out = {
      {"stage", "segment"},
      {"width", img.planes.cols},
      {"height", img.planes.rows},
      {"channels", img.planes.channels()},
      {"threads", opt.threads},
      {"repeat", opt.repeat},
      {"median_ms", oursMs},
      {"median_cpu_ms", oursT.cpuMs},
      {"segments", ours.count},
      {"parameters",
       {{"sigma", opt.params.sigma},
        {"k", opt.params.k},
        {"minSize", opt.params.minSize},
        {"connectivity", opt.params.connectivity},
        {"pyramidLevels", opt.params.pyramidLevels}}},
      {"reference",
       {{"name", "opencv_ximgproc_graphsegmentation"},
        {"median_ms", refMs},
        {"median_cpu_ms", refT.cpuMs},
        {"segments", static_cast<int>(hi) + 1}}},
      {"speedup", oursMs > 0.0 ? refMs / oursMs : 0.0}};
  if (opt.json) {
    std::printf("%s\n", out.dump().c_str());
  } else {
    std::printf("segment %dx%d, %d thread(s): sylva %.2f ms (%d segments), opencv %.2f ms (%d "
                "segments), %.1fx\n",
                img.planes.cols, img.planes.rows, opt.threads, oursMs, ours.count, refMs,
                static_cast<int>(hi) + 1, oursMs > 0.0 ? refMs / oursMs : 0.0);
  }
}

}  // namespace

CLI::App* benchGroup(CLI::App& app) {
  const std::vector<CLI::App*> found =
      app.get_subcommands([](CLI::App* s) { return s->get_name() == "bench"; });
  if (!found.empty()) return found.front();
  CLI::App* bench = app.add_subcommand(
      "bench", "Time a sylva stage against a reference implementation measured in the same run");
  bench->require_subcommand(1);
  bench->footer(
      "Examples:\n"
      "  sylva bench segment --input ../shared/data/middlebury-cones/left_rgb.tif --resize 640x480 --repeat 3 --json\n"
      "  sylva bench features --input ../shared/data/rellis3d-example/000104.bin --organise ouster --repeat 3 --json\n"
      "Each prints one measurement (median wall and CPU ms against a reference run in the same process);\n"
      "run 'sylva bench <stage> --help' for its options.");
  return bench;
}

void registerBenchCommand(CLI::App& app, Context& /*ctx*/) {
  CLI::App* bench = benchGroup(app);
  auto opt = std::make_shared<BenchSegmentOptions>();
  CLI::App* cmd = bench->add_subcommand(
      "segment", "Felzenszwalb-Huttenlocher: sylva vs OpenCV ximgproc GraphSegmentation");
  cmd->add_option("--input", opt->inputs, "Image file (with --layout: the layout's files)")->required();
  cmd->add_option("--layout", opt->layout, "Band layout (" + knownLayoutList() + "); default: file as is");
  cmd->add_option("--bands", opt->bands, "Bands to segment on, e.g. red,nir (with --layout)");
  cmd->add_option("--resize", opt->resize, "Resize the planes first (INTER_AREA), e.g. 640x480");
  cmd->add_option("--threads", opt->threads, "cv::setNumThreads for both implementations (0 = all cores)")
      ->capture_default_str();
  cmd->add_option("--repeat", opt->repeat, "Timed runs per implementation (median reported)")
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "Print one JSON object");
  addSegmentParamOptions(*cmd, opt->params);
  cmd->footer(
      "Example:\n"
      "  sylva bench segment --input ../shared/data/middlebury-cones/left_rgb.tif --resize 640x480 "
      "--repeat 3 --json");
  cmd->callback([opt]() { runBenchSegment(*opt); });
}

}  // namespace sylva::cli
