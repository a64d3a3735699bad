// sylva bench multicam — time the MultiCam classifier of a model file per frame (median over
// frames x repeats, per stage), with a reference measured in the same run: OpenCV's cv::pyrDown of
// the colour image followed by cv::cvtColor to HSV (the cheapest pre-processing any colour
// classifier of the frame does), so the ratio stays meaningful on a loaded machine.
//
//   sylva bench multicam --dataset sim:DIR --model MODEL [--repeat N] [--threads 2] [--json]
//
// Prints ONE JSON object (with --json):
//   {"stage": "multicam", "method", "features", "frames", "threads", "repeat", "median_ms",
//    "median_cpu_ms", "stages": {"pmd", "segmentation", "colour", "spatial", "texture", "classify"}
//    (median ms), "reference": {"name": "opencv_pyrdown_hsv", "median_ms"}, "ratio_to_reference"}
// Frames are loaded (with their flat-ground reference) before timing; each frame runs once untimed.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "bench_timing.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "multicam_support.hpp"
#include "sylva/core/error.hpp"

namespace sylva::cli {
namespace {

struct BenchMultiCamOptions {
  std::string dataset, model, groundReference;
  int repeat = 5;
  int threads = 0;
  bool json = false;
};

void runBenchMultiCam(const BenchMultiCamOptions& o) {
  if (o.repeat < 1 || o.repeat > 10000) throw Error("--repeat", "must be in [1, 10000]");
  const int threads = threadCount(o.threads);
  const vegetation::MultiCamClassifier model = readMultiCamModel(o.model);
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  const vegetation::MultiCamParams& p = model.params();
  const bool reference = p.method == vegetation::MultiCamMethod::Regions &&
                         p.extraction.geometry == vegetation::MultiCamGeometry::FlatGround;
  std::vector<vegetation::MultiCamView> views;
  for (const io::FrameItem& item : multiCamItems(ds)) views.push_back(loadMultiCamView(ds, item, o.groundReference, reference));
  cv::setNumThreads(threads);
  std::vector<double> wall, cpu, refMs;
  std::map<std::string, std::vector<double>> stages;
  std::vector<std::string> order;
  for (const vegetation::MultiCamView& v : views) {
    (void)model.classify(v);  // warm-up
    for (int r = 0; r < o.repeat; ++r) {
      const double c0 = processCpuMs();
      const auto t0 = std::chrono::steady_clock::now();
      const vegetation::MultiCamResult res = model.classify(v);
      wall.push_back(millisecondsSince(t0));
      cpu.push_back(processCpuMs() - c0);
      for (const StageTiming& s : res.timings.stages()) {
        if (!s.ms) continue;
        if (!stages.count(s.name)) order.push_back(s.name);
        stages[s.name].push_back(*s.ms);
      }
    }
    const cv::Mat bgr = cv::Mat(v.colour.size(), CV_8UC3);
    std::vector<cv::Mat> planes = {v.colour.band(Band::Blue), v.colour.band(Band::Green), v.colour.band(Band::Red)};
    cv::Mat merged;
    cv::merge(planes, merged);
    merged.convertTo(bgr, CV_8UC3, 255.0 / v.colour.sourceMax());
    refMs.push_back(medianTiming(o.repeat, [&] {
                      cv::Mat small, hsv;
                      cv::pyrDown(bgr, small);
                      cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
                    }).wallMs);
  }
  nlohmann::json st = nlohmann::json::object();
  for (const std::string& name : order) st[name] = median(stages[name]);
  const double med = median(wall), ref = median(refMs);
  const nlohmann::json j = {{"stage", "multicam"},
                            {"method", vegetation::multiCamMethodName(p.method)},
                            {"features", p.method == vegetation::MultiCamMethod::Regions ? p.features.toString() : ""},
                            {"frames", views.size()},
                            {"threads", threads},
                            {"repeat", o.repeat},
                            {"median_ms", med},
                            {"median_cpu_ms", median(cpu)},
                            {"stages", st},
                            {"reference", {{"name", "opencv_pyrdown_hsv"}, {"median_ms", ref}}},
                            {"ratio_to_reference", med / std::max(1e-9, ref)}};
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("multicam %s [%s], %zu frame(s), %d thread(s): %.1f ms per frame (cpu %.1f ms; reference %.2f ms)\n",
              vegetation::multiCamMethodName(p.method), p.features.toString().c_str(), views.size(), threads, med,
              median(cpu), ref);
  for (const std::string& name : order) std::printf("  %-14s %8.2f ms\n", name.c_str(), median(stages[name]));
}

}  // namespace

void registerBenchMultiCamCommand(CLI::App& app, Context&) {
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "multicam", "Time the MultiCam vegetation classifier per frame (stages, against a pyrDown+HSV reference)");
  auto o = std::make_shared<BenchMultiCamOptions>();
  cmd->add_option("--dataset", o->dataset, "sim:DIR with MultiCam frames")->required();
  cmd->add_option("--model", o->model, "Model file of sylva train multicam")->required();
  cmd->add_option("--ground-reference", o->groundReference, "Flat-ground reference .tiff for every frame");
  cmd->add_option("--repeat", o->repeat, "Timed repetitions per frame")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->footer("Example (after those of sylva train multicam --help):\n  sylva bench multicam --dataset sim:mc-train --model mc.json --repeat 3 --threads 2 --json");
  cmd->callback([o]() { runBenchMultiCam(*o); });
}

}  // namespace sylva::cli
