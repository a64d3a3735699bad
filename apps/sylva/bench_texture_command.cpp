// sylva bench texture: time the ch. 6 Gabor bank + T_R map on one image against the direct
// cv::filter2D bank with the same kernels, in the same run; print one JSON object.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_timing.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::cli {
namespace {

struct BenchOptions {
  std::vector<std::string> inputs;
  std::string layout = "rgb";
  int repeat = 10;
  int threads = 0;  // 0: OpenCV's current setting
  int cell = 16;
  bool json = false;
};

template <class F>
double medianMs(int repeat, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  return median(std::move(t));
}

void runBench(const BenchOptions& o) {
  if (o.repeat < 1) throw Error("--repeat", "must be >= 1");
  const int wanted = threadCount(o.threads);
  if (o.cell < 1) throw Error("--cell", "must be >= 1");
  const std::vector<std::filesystem::path> files(o.inputs.begin(), o.inputs.end());
  const MultispectralImage img = io::readImage(o.layout, files);
  const cv::Mat gray = features::textureGray(img);
  const Segmentation regions = features::blockSegmentation(gray.size(), o.cell);
  const features::UnstructuredTextureParams params;
  const features::UnstructuredTextureEstimator est(params);
  const int saved = cv::getNumThreads();
  cv::setNumThreads(wanted);
  const int threads = cv::getNumThreads();
  features::UnstructuredTexture out;  // reused across runs, as a per-frame loop would
  est.compute(gray, regions, out);    // warm-up (allocations, ifunc resolution)
  const double ours = medianMs(o.repeat, [&] { est.compute(gray, regions, out); });
  const double ref = medianMs(std::max(1, std::min(o.repeat, 5)),
                              [&] { (void)features::directGaborEnergy(gray, params.bank); });
  cv::setNumThreads(saved);
  const nlohmann::json j = {
      {"stage", "texture"},
      {"width", gray.cols},
      {"height", gray.rows},
      {"threads", threads},
      {"median_ms", ours},
      {"repeat", o.repeat},
      {"what", "Gabor bank 6 orientations x 5 scales, 11x11 (eq. 6.5) + T_d + T_R over " +
                   std::to_string(o.cell) + "x" + std::to_string(o.cell) + " blocks"},
      {"reference", {{"name", "opencv_filter2d_gabor_bank"}, {"median_ms", ref}}}};
  if (o.json)
    std::printf("%s\n", j.dump().c_str());
  else
    std::printf("texture %dx%d, %d threads: %.2f ms (reference filter2D bank %.2f ms, %.1fx)\n",
                gray.cols, gray.rows, threads, ours, ref, ref / ours);
  std::fflush(stdout);
}

}  // namespace

void registerBenchTextureCommand(CLI::App& app, Context& /*ctx*/) {
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "texture", "Time the Gabor bank + T_R map against cv::filter2D with the same kernels");
  auto o = std::make_shared<BenchOptions>();
  cmd->add_option("--input", o->inputs, "The image's file(s), in the layout's slot order")->required();
  cmd->add_option("--layout", o->layout, "Band layout")->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "Timed runs (median reported)")->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenCV threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--cell", o->cell, "Region block size in pixels")->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->footer(
      "Example (after `sylva demo --out demo-out`):\n"
      "  sylva bench texture --input demo-out/sun/scenes/good_001_rgb.png --repeat 3 --threads 2 --json");
  cmd->callback([o] { runBench(*o); });
}

}  // namespace sylva::cli
