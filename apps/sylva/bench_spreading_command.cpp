// sylva bench spreading — time the whole spreading detector (segmentation + texture + spreading)
// on one image, with the per-stage breakdown, against the seed step alone (IndexDetector, the
// NDVI/MNDVI rule of §6.4 step 1; ExG + Otsu for RGB-only images) measured in the same run.
//
//   sylva bench spreading --input IMG... --layout L [--resize 640x480] [--threads 2] [--repeat 10]
//                         [--params P.json] [--set key=value ...] [--json]
//
// Prints ONE JSON object (with --json):
//   {"stage": "spreading", "width", "height", "threads", "repeat", "median_ms", "median_cpu_ms",
//    "stages": {"segmentation", "texture", "seeds", "vision_spreading", "spectral_spreading",
//               "total"} (median ms each), "iterations", "superpixels",
//    "reference": {"name", "median_ms"}}
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_timing.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/vegetation/index_detector.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::cli {
namespace {

struct BenchSpreadingOptions {
  std::vector<std::string> inputs;
  std::string layout;
  std::string resize;
  std::string params;
  std::vector<std::string> sets;
  int threads = 0;
  int repeat = 10;
  bool json = false;
};

MultispectralImage resized(const MultispectralImage& img, cv::Size size) {
  MultispectralImage out(size, img.sourceMax());
  for (Band b : img.bands()) {
    cv::Mat r;
    cv::resize(img.band(b), r, size, 0, 0, cv::INTER_AREA);
    out.setBand(b, r);
  }
  if (!img.validMask().empty()) {
    cv::Mat v;
    cv::resize(img.validMask(), v, size, 0, 0, cv::INTER_NEAREST);
    out.setValidMask(v);
  }
  return out;
}

void runBenchSpreading(const BenchSpreadingOptions& o) {
  if (o.repeat < 1 || o.repeat > 10000) throw Error("--repeat", "must be in [1, 10000]");
  const int threads = threadCount(o.threads);
  if (o.layout.empty()) throw Error("--layout", "required (known: " + knownLayouts() + ")");
  vegetation::SpreadingParams p;
  if (!o.params.empty()) p = vegetation::loadSpreadingParams(o.params, p);
  applySetEntries(p, vegetation::SpreadingParams::table(), "spreading", o.sets);
  p.validate();
  const std::vector<std::filesystem::path> files(o.inputs.begin(), o.inputs.end());
  MultispectralImage img = io::readImage(o.layout, files);
  if (!o.resize.empty()) img = resized(img, parseSize(o.resize, "--resize"));

  const int saved = cv::getNumThreads();
  cv::setNumThreads(threads);
  const vegetation::SpreadingDetector det(p);
  vegetation::SpreadingResult r = det.detect(img);  // warm-up: lazy initialisation, first touch
  std::vector<double> wall, cpu;
  std::vector<StageTimings> runs;
  for (int i = 0; i < o.repeat; ++i) {
    const auto a = std::chrono::steady_clock::now();
    const double c = processCpuMs();
    r = det.detect(img);
    cpu.push_back(processCpuMs() - c);
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    runs.push_back(r.ms);
  }
  const StageTimings stages = StageTimings::median(runs);
  const auto stageMs = [&stages](const char* name) { return stages.ms(name).value_or(0.0); };
  // Reference: the seed step alone, as IndexDetector does it.
  vegetation::IndexDetectorParams ip;
  std::string refName = "index_detector_seed_ndvi_mndvi";
  if (r.rgbOnly) {
    ip.index = p.rgbIndex;
    ip.mode = vegetation::ThresholdMode::Otsu;
    refName = "index_detector_otsu_" + std::string(spectral::indexName(p.rgbIndex));
  } else {
    ip.mode = vegetation::ThresholdMode::Seed;
    ip.tau = p.tauUp;
    ip.eta = p.etaUp;
  }
  const vegetation::IndexDetector ref(ip);
  (void)ref.detect(img);
  std::vector<double> refWall;
  for (int i = 0; i < o.repeat; ++i) {
    const auto a = std::chrono::steady_clock::now();
    (void)ref.detect(img);
    refWall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  cv::setNumThreads(saved);

  const nlohmann::json out = {
      {"stage", "spreading"},
      {"width", img.cols()},
      {"height", img.rows()},
      {"threads", threads},
      {"repeat", o.repeat},
      {"median_ms", median(wall)},
      {"median_cpu_ms", median(cpu)},
      {"stages", stages.toMsObject()},
      {"iterations", r.iterations},
      {"superpixels", r.superpixels.count},
      {"rgb_only", r.rgbOnly},
      {"reference", {{"name", refName}, {"median_ms", median(refWall)}}}};
  if (o.json) {
    std::printf("%s\n", out.dump().c_str());
  } else {
    std::printf("spreading %dx%d, %d thread(s): %.2f ms (segmentation %.2f, texture %.2f, seeds %.2f, "
                "vision %.2f, spectral %.2f; %d iterations); seed step alone %.2f ms\n",
                img.cols(), img.rows(), threads, median(wall), stageMs("segmentation"), stageMs("texture"),
                stageMs("seeds"), stageMs("vision_spreading"), stageMs("spectral_spreading"), r.iterations,
                median(refWall));
  }
  std::fflush(stdout);
}

}  // namespace

void registerBenchSpreadingCommand(CLI::App& app, Context& /*ctx*/) {
  auto o = std::make_shared<BenchSpreadingOptions>();
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "spreading", "Time the spreading detector end to end with a per-stage breakdown");
  cmd->add_option("--input", o->inputs, "The image's file(s), in the layout's slot order")->required();
  cmd->add_option("--layout", o->layout, "Band layout (" + knownLayouts() + ")")->required();
  cmd->add_option("--resize", o->resize, "Resize every band first (INTER_AREA), e.g. 640x480");
  cmd->add_option("--threads", o->threads, "cv::setNumThreads for the run (0 = all cores)")->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "Timed runs (median reported)")->capture_default_str();
  cmd->add_option("--params", o->params, "Spreading parameter file (JSON)");
  cmd->add_option("--set", o->sets, "Override a parameter, e.g. --set spreading.spreadScale=1.8 (repeatable)");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->footer(
      "Example (after `sylva demo --out demo-out`):\n"
      "  sylva bench spreading --input demo-out/sun/scenes/good_001_rgb.png demo-out/sun/scenes/good_001_nir.png \\\n"
      "      --layout rgb+nir --threads 2 --repeat 3 --json");
  cmd->callback([o] { runBenchSpreading(*o); });
}

}  // namespace sylva::cli
