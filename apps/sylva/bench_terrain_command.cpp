// sylva bench terrain — time the ch. 9 terrain classifier end to end on one frame (camera image +
// scan + calibration, or the image alone for a 2D-only model), with its per-stage breakdown.
//
//   sylva bench terrain --dataset SPEC --model MODEL [--item ID] [--threads 2] [--repeat 10] [--json]
//
// Prints ONE JSON object (with --json):
//   {"stage": "terrain", "learner", "item", "width", "height", "points", "threads", "repeat",
//    "median_ms", "median_cpu_ms", "stages": {name: median ms}, "regions", "lidar_regions",
//    "reference": {"name", "median_ms", "median_cpu_ms"}, "total_vs_reference"}
// The reference in the same run: the fusion classifier's region step alone on the same frame
// (vegetation/camera_lidar_regions.hpp with the model's segmentation parameters; for a 2D-only
// model, the image-only FH segmentation is not separable and the reference is the HSV binning of
// the image), so the terrain cost is read as a multiple of the ch. 4 pipeline's first stage.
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
#include "sylva/core/error.hpp"
#include "sylva/features/color.hpp"
#include "sylva/vegetation/camera_lidar_regions.hpp"
#include "fusion_support.hpp"
#include "terrain_support.hpp"

namespace sylva::cli {
namespace {

struct BenchTerrainOptions {
  std::string dataset, model, item;
  int threads = 2;
  int repeat = 10;
  bool json = false;
};

void runBenchTerrain(const BenchTerrainOptions& o) {
  if (o.repeat < 1 || o.repeat > 10000) throw Error("--repeat", "must be in [1, 10000]");
  const int threads = threadCount(o.threads);
  const terrain::TerrainClassifier model = readTerrainModel(o.model);
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  const io::FrameItem* item = &benchFrameItem(ds, o.item);
  const Frame frame = loadTerrainFrame(ds, *item, model.uses3d(), false);
  if (model.uses3d() && frame.scan() == nullptr) throw Error(item->id, "the model uses 3D features and the item has no scan");
  cv::setNumThreads(threads);
  std::map<std::string, std::vector<double>> stageMs;
  int regions = 0, lidarRegions = 0;
  bool warmUp = true;
  const Timing total = medianTiming(o.repeat, [&] {
    const terrain::TerrainResult r = model.classify(frame);
    regions = r.regions;
    lidarRegions = r.lidarRegions;
    if (warmUp) {
      warmUp = false;
      return;
    }
    for (const StageTiming& s : r.timings.stages())
      if (s.ms) stageMs[s.name].push_back(*s.ms);
  });
  const terrain::TerrainParams& tp = model.params();
  const vegetation::CameraLidarRegionParams rp{tp.segmentationSigma, tp.segmentationK, tp.minSizeFraction,
                                               tp.segmentationPyramid, tp.colourWeight};
  const bool lidarReference = model.uses3d();
  const Timing reference = medianTiming(o.repeat, [&] {
    if (lidarReference) {
      StageTimings ignored;
      (void)vegetation::cameraLidarRegions(frame, rp, ignored);
    } else {
      (void)features::hsvBins(frame.camera()->image, features::HsvHistogramParams{});
    }
  });
  nlohmann::json stages = nlohmann::json::object();
  for (auto& [name, v] : stageMs) stages[name] = median(v);
  const cv::Size size = frame.camera()->image.size();
  const std::size_t points = frame.scan() ? frame.scan()->cloud.size() : 0;
  const nlohmann::json j = {{"stage", "terrain"},
                            {"learner", terrain::toString(model.params().learner)},
                            {"item", item->id},
                            {"width", size.width},
                            {"height", size.height},
                            {"points", points},
                            {"threads", threads},
                            {"repeat", o.repeat},
                            {"median_ms", total.wallMs},
                            {"median_cpu_ms", total.cpuMs},
                            {"stages", stages},
                            {"regions", regions},
                            {"lidar_regions", lidarRegions},
                            {"reference",
                             {{"name", lidarReference ? "camera_lidar_regions" : "hsv_bins"},
                              {"median_ms", reference.wallMs},
                              {"median_cpu_ms", reference.cpuMs}}},
                            {"total_vs_reference", reference.cpuMs > 0 ? total.cpuMs / reference.cpuMs : 0.0}};
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("terrain (%s) %dx%d + %zu points, %d thread(s): %.1f ms median (CPU %.1f ms), %d regions (%d lidar)\n",
                terrain::toString(model.params().learner), size.width, size.height, points, threads, total.wallMs,
                total.cpuMs, regions, lidarRegions);
    for (auto& [name, v] : stages.items()) std::printf("  %-13s %8.2f ms\n", name.c_str(), v.get<double>());
    std::printf("  reference: %s %.2f ms (CPU %.2f ms)\n", lidarReference ? "camera + lidar regions" : "HSV bins",
                reference.wallMs, reference.cpuMs);
  }
  std::fflush(stdout);
}

}  // namespace

void registerBenchTerrainCommand(CLI::App& app, Context&) {
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "terrain", "Time the ch. 9 terrain classifier on one frame (camera + scan), per stage");
  auto o = std::make_shared<BenchTerrainOptions>();
  cmd->add_option("--dataset", o->dataset, "Frame dataset: sim:DIR, rellis:DIR, semantickitti:DIR, camvid:DIR")->required();
  cmd->add_option("--model", o->model, "Model file from sylva train terrain")->required();
  cmd->add_option("--item", o->item, "Item id (default: the first)");
  cmd->add_option("--threads", o->threads, "Worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_flag("--json", o->json, "One JSON object on stdout");
  cmd->footer(
      "Example:\n"
      "  sylva bench terrain --dataset sim:terrain-sims --model terrain-ova.json --repeat 3 --json");
  cmd->callback([o] { runBenchTerrain(*o); });
}

}  // namespace sylva::cli
