// sylva bench fusion — time the camera + lidar fusion classifier end to end on one frame (camera
// image + scan + calibration), with its per-stage breakdown, and in the same run the reference of
// its region step: the depth-only FH segmentation of §4.3 on the same dense depth image.
//
//   sylva bench fusion --dataset SPEC --model MODEL [--item ID] [--threads 2] [--repeat 10] [--json]
//
// Prints ONE JSON object (with --json):
//   {"stage": "fusion", "item", "width", "height", "points", "threads", "repeat", "median_ms",
//    "median_cpu_ms", "stages": {"projection", "segmentation", "colour", "structure", "classify"}
//    (median ms), "regions", "reference": {"name": "depth_only_segmentation", "median_ms"},
//    "segmentation_vs_depth_only": segmentation / reference}
// Every timed call runs once untimed first (bench_timing.hpp). Reading the frame is not timed.
#include <opencv2/core/utility.hpp>

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_timing.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "fusion_support.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/core/error.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::cli {
namespace {

struct BenchFusionOptions {
  std::string dataset, model, item;
  int threads = 2;
  int repeat = 10;
  bool json = false;
};

void runBenchFusion(const BenchFusionOptions& o) {
  if (o.repeat < 1 || o.repeat > 10000) throw Error("--repeat", "must be in [1, 10000]");
  const int threads = threadCount(o.threads);
  const vegetation::FusionClassifier model = readFusionModel(o.model);
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  const io::FrameItem* item = &benchFrameItem(ds, o.item);
  const Frame frame = loadFusionFrame(ds, *item, false);
  cv::setNumThreads(threads);

  std::map<std::string, std::vector<double>> stageMs;
  std::vector<double> totalMs;
  int regions = 0;
  bool warmUp = true;  // medianTiming's first, untimed call
  const Timing total = medianTiming(o.repeat, [&] {
    const vegetation::FusionResult r = model.classify(frame);
    regions = r.regions;
    if (warmUp) {
      warmUp = false;
      return;
    }
    for (const StageTiming& s : r.timings.stages())
      if (s.ms) stageMs[s.name].push_back(*s.ms);
  });
  // The reference: §4.3's depth-only FH segmentation of the same dense depth image.
  const vegetation::FusionParams& p = model.params();
  const calibration::CloudProjection proj = calibration::projectCloud(frame.scan()->cloud, *frame.calibration.rig);
  const cv::Mat dense = calibration::densifyDepth(proj.depthImage());
  const cv::Mat ioi = calibration::imageOfInterest(dense);
  segmentation::ImageParams sp;
  sp.sigma = p.segmentationSigma;
  sp.k = p.segmentationK;
  sp.minSize = std::max(1, static_cast<int>(p.minSizeFraction * cv::countNonZero(ioi)));
  sp.pyramidLevels = p.segmentationPyramid;
  const Timing reference = medianTiming(o.repeat, [&] { (void)segmentation::segmentDepth(dense, ioi, sp); });

  nlohmann::json stages = nlohmann::json::object();
  for (auto& [name, v] : stageMs) stages[name] = median(v);
  const double seg = stages.contains("segmentation") ? stages["segmentation"].get<double>() : 0.0;
  const cv::Size size = frame.camera()->image.size();
  const nlohmann::json j = {{"stage", "fusion"},
                            {"item", item->id},
                            {"width", size.width},
                            {"height", size.height},
                            {"points", frame.scan()->cloud.size()},
                            {"threads", threads},
                            {"repeat", o.repeat},
                            {"median_ms", total.wallMs},
                            {"median_cpu_ms", total.cpuMs},
                            {"stages", stages},
                            {"regions", regions},
                            {"reference", {{"name", "depth_only_segmentation"}, {"median_ms", reference.wallMs}}},
                            {"segmentation_vs_depth_only", reference.wallMs > 0 ? seg / reference.wallMs : 0.0}};
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("fusion %dx%d + %zu points, %d thread(s): %.1f ms median (CPU %.1f ms), %d regions\n", size.width,
                size.height, frame.scan()->cloud.size(), threads, total.wallMs, total.cpuMs, regions);
    for (auto& [name, v] : stages.items()) std::printf("  %-13s %8.2f ms\n", name.c_str(), v.get<double>());
    std::printf("  reference: depth-only segmentation %.2f ms\n", reference.wallMs);
  }
  std::fflush(stdout);
}

}  // namespace

void registerBenchFusionCommand(CLI::App& app, Context&) {
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "fusion", "Time the camera + lidar fusion classifier on one frame, per stage, against the depth-only region step");
  auto o = std::make_shared<BenchFusionOptions>();
  cmd->add_option("--dataset", o->dataset, "Camera + lidar frames: sim:DIR, rellis:DIR, ...")->required();
  cmd->add_option("--model", o->model, "Fusion model file (sylva train fusion)")->required();
  cmd->add_option("--item", o->item, "Item id (default: the first)");
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "Timed repetitions (median reported)")->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->footer(
      "Example (after the examples of sylva train fusion --help):\n"
      "  sylva bench fusion --dataset sim:sims --model fusion.json --repeat 3 --json");
  cmd->callback([o] { runBenchFusion(*o); });
}

}  // namespace sylva::cli
