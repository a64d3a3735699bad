// sylva bench structure — time the whole structure classification of one cloud (what
// `sylva classify cloud --method structure` runs: organise, features, forest prediction) with a
// per-stage breakdown, and time OpenCV's own RTrees::getVotes on the same features and trees in
// the same run as the reference for the forest stage (checking both give the same votes).
//
//   sylva bench structure --input CLOUD --model MODEL [--organise ouster] [--threads 0] [--repeat 10] [--json]
//
// Prints ONE JSON object with --json:
//   {"stage": "structure", "input", "model", "points", "usable_points", "threads", "repeat",
//    "median_ms", "median_cpu_ms", "stage_ms": {stage: median ms}, "features": D, "trees": T,
//    "forest": {"sylva_ms", "sylva_cpu_ms", "opencv_ms", "opencv_cpu_ms", "speedup",
//               "vote_mismatches"}}
// Wall times are medians over --repeat timed runs after one untimed warm-up; CPU time is process
// CPU (all threads). Threads: tbb::global_control and cv::setNumThreads, for both sides.
#include <tbb/global_control.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/ml.hpp>

#include "bench_timing.hpp"
#include "cli_util.hpp"
#include "cloud_support.hpp"
#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva/io/range_image.hpp"
#include "sylva/terrain/structure_classifier.hpp"

namespace sylva::cli {
namespace {

struct BenchStructureOptions {
  std::string input;
  std::string model;
  bool ouster = false;  // deprecated --ouster
  std::string organise = "none";
  int threads = 0;
  int repeat = 10;
  bool json = false;
};

void runBenchStructure(const BenchStructureOptions& given) {
  BenchStructureOptions o = given;
  o.threads = threadCount(given.threads);
  o.ouster = organiseOuster(given.organise, given.ouster);
  o.model = modelFile(given.model).string();
  if (o.repeat < 1 || o.repeat > 10000) throw Error("--repeat", "must be in [1, 10000]");
  reuseFreedMemory();  // steady state of a scan-after-scan process (cloud_support.hpp)
  const PointCloud cloud = io::readPointCloud(o.input);
  const io::CloudLayout layout = o.ouster ? io::CloudLayout::Ouster64 : io::CloudLayout::Unorganised;
  const std::unique_ptr<terrain::CloudClassifier> model = loadCloudModel(o.model, "structure");
  const auto& sc = static_cast<const terrain::StructureClassifier&>(*model);  // method checked above
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(o.threads));
  const int oldCv = cv::getNumThreads();
  cv::setNumThreads(o.threads);

  // Whole classification, stage by stage.
  std::vector<StageTimings> stageRuns;
  std::size_t usable = 0;
  const Timing whole = medianTiming(o.repeat, [&] {
    const terrain::CloudClassification c = classifyCloud(*model, cloud, layout);
    stageRuns.push_back(c.timings);
    usable = 0;
    for (int k : c.classOfPoint) usable += k >= 0;
  });

  // Forest stage alone: sylva's flat forest vs OpenCV's getVotes on the same scaled features.
  const PointCloud work = o.ouster ? io::ousterRangeImage(cloud).organised : cloud;
  const terrain::StructureFeatures f = terrain::computeStructureFeatures(work, sc.params().features);
  cv::Mat rows(0, f.matrix.cols, CV_32F);
  for (int i = 0; i < f.matrix.rows; ++i)
    if (f.usable[static_cast<std::size_t>(i)]) rows.push_back(f.matrix.row(i));
  const ml::Classifier& clf = sc.model();
  if (std::string(clf.kind()) != "forest") throw Error(o.model, "bench structure needs a forest model");
  cv::Mat scaled;
  clf.scaler().transform(rows).convertTo(scaled, CV_32F);
  const std::filesystem::path classifierPath = o.model + ".classifier";
  cv::FileStorage fs(classifierPath.string(), cv::FileStorage::READ);
  auto rt = cv::ml::RTrees::create();
  rt->read(fs["forest"]);
  cv::Mat ours;
  const Timing sylvaForest = medianTiming(o.repeat, [&] { ours = clf.predictScores(rows); });
  cv::Mat votes;
  const Timing cvForest = medianTiming(o.repeat, [&] { rt->getVotes(scaled, votes, 0); });
  cv::setNumThreads(oldCv);
  const int trees = static_cast<int>(rt->getRoots().size());
  long long mismatches = 0;
  for (int r = 0; r < ours.rows; ++r)
    for (int c = 0; c < votes.cols; ++c) {
      const int cls = votes.at<int>(0, c);
      mismatches += std::lround(ours.at<float>(r, cls) * static_cast<float>(trees)) != votes.at<int>(r + 1, c);
    }

  nlohmann::json stages = nlohmann::json::object();
  const StageTimings stageMedians = StageTimings::median(stageRuns);
  for (const auto& s : stageMedians.stages()) stages[s.name] = s.ms.value_or(0.0);
  const nlohmann::json out = {
      {"stage", "structure"},
      {"input", o.input},
      {"model", o.model},
      {"points", cloud.size()},
      {"usable_points", usable},
      {"threads", o.threads},
      {"repeat", o.repeat},
      {"median_ms", whole.wallMs},
      {"median_cpu_ms", whole.cpuMs},
      {"stage_ms", stages},
      {"features", f.matrix.cols},
      {"trees", trees},
      {"forest",
       {{"sylva_ms", sylvaForest.wallMs},
        {"sylva_cpu_ms", sylvaForest.cpuMs},
        {"opencv_ms", cvForest.wallMs},
        {"opencv_cpu_ms", cvForest.cpuMs},
        {"speedup", cvForest.wallMs / sylvaForest.wallMs},
        {"vote_mismatches", mismatches}}}};
  if (o.json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("structure classification of %s (%zu points, %zu usable), %d threads: median %.1f ms wall, %.1f ms CPU\n",
                o.input.c_str(), cloud.size(), usable, o.threads, whole.wallMs, whole.cpuMs);
    for (const auto& s : stageMedians.stages()) std::printf("  %-18s %8.2f ms\n", s.name.c_str(), s.ms.value_or(0.0));
    std::printf("forest (%d trees, %d features): sylva %.1f ms, OpenCV getVotes %.1f ms (%.2fx), %lld vote mismatches\n",
                trees, f.matrix.cols, sylvaForest.wallMs, cvForest.wallMs, cvForest.wallMs / sylvaForest.wallMs,
                mismatches);
  }
  std::fflush(stdout);
}

}  // namespace

void registerBenchStructureCommand(CLI::App& app, Context& ctx) {
  (void)ctx;
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "structure", "Time the whole structure classification of a cloud per stage, forest vs OpenCV RTrees");
  auto o = std::make_shared<BenchStructureOptions>();
  cmd->add_option("--input", o->input, "Point cloud (KITTI / RELLIS .bin, Oakland, PLY, PCD)")->required();
  cmd->add_option("--model", o->model, "Structure model (from 'sylva train structure', forest)")->required();
  addOrganiseOption(*cmd, o->organise, o->ouster);
  cmd->add_option("--threads", o->threads, "TBB and OpenCV threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--repeat", o->repeat, "Timed runs (median reported)")->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->footer(
      "Example (after the examples of sylva train structure --help):\n"
      "  sylva bench structure --input ../shared/data/rellis3d-example/000104.bin --organise ouster --model rellis_grid "
      "--repeat 3 --json");
  cmd->callback([o] { runBenchStructure(*o); });
}

}  // namespace sylva::cli
