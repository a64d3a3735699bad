// sylva eval depth — score a disparity map against ground truth (Middlebury / KITTI conventions),
// optionally next to the four OpenCV baselines computed from the same pair.
//
//   sylva eval depth --pred OUT/disparity.tiff --truth GT [--scale S] [--mask NONOCC] [--image IMG]
//                    [--baselines --left L --right R [--num-disparities 64]] [--out DIR]
//
// Prints one line per method and writes DIR/eval.json (default: the folder of --pred), the shared
// report schema plus {"metrics": {"bad1", "bad2", "bad1_nonocc", "mae", "facets_within_tolerance",
// "coverage", ...}, "baselines": {"bm", "sgbm", "bm_wls", "sgbm_wls"} (with --baselines),
// "facet_tolerance_px": 1}. Shares are fractions; eval/depth_metrics.hpp defines every key.
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "depth_support.hpp"
#include "output_folder.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/depth_metrics.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/disparity_io.hpp"

namespace sylva::cli {
namespace {

namespace fs = std::filesystem;

struct EvalDepthOptions {
  std::string pred, truth, mask, occluded, image, out;
  double scale = 0.0;
  double predScale = 0.0;
  bool baselines = false;
  StereoPairFiles pair;
  MatcherOptions matcher;
  int threads = 0;
  RerunOptions rerun;
};

void printDepthRow(const std::string& name, const eval::DepthMetrics& m) {
  const auto pct = [](double v) { return std::isfinite(v) ? 100.0 * v : std::nan(""); };
  std::printf("%-16s %7.2f %7.2f %11.2f %7.3f %8.2f %9.2f\n", name.c_str(), pct(m.bad1), pct(m.bad2), pct(m.bad1NonOcc),
              m.mae, pct(m.facetsWithinTolerance), pct(m.coverage));
}

void runEvalDepth(const EvalDepthOptions& o, Context& ctx) {
  if (o.baselines && (o.pair.left.empty() || o.pair.right.empty()))
    throw Error("--baselines", "needs the pair: --left L --right R");
  if (!o.baselines && (!o.pair.left.empty() || !o.pair.right.empty()))
    throw Error("--left", "--left / --right are the pair of --baselines");
  const int threads = threadCount(o.threads);
  if (o.baselines) matchParams(o.matcher, depth::MatcherKind::Bm, false);  // option errors before work
  const std::string outArg = o.out.empty() ? fs::path(o.pred).parent_path().string() : o.out;
  fs::path reportPath;
  if (deprecatedFileOut(outArg, "eval depth", "eval.json")) {
    reportPath = outArg;
    if (fs::exists(reportPath) && !o.rerun.overwrite) throw Error(outArg, "exists; give --overwrite to replace it");
  } else {
    prepareOutputFolder(outArg.empty() ? "." : outArg, o.rerun, "eval depth", "eval.json", /*exclusive=*/false);
    reportPath = fs::path(outArg.empty() ? "." : outArg) / "eval.json";
  }
  cv::setNumThreads(threads);

  const cv::Mat truth = io::readDisparity(o.truth, o.scale);
  const cv::Mat pred = io::readDisparity(o.pred, o.predScale);
  if (pred.size() != truth.size())
    throw Error(o.pred, "size " + std::to_string(pred.cols) + "x" + std::to_string(pred.rows) + " differs from the truth's " +
                            std::to_string(truth.cols) + "x" + std::to_string(truth.rows) + " (" + o.truth + ")");
  const cv::Mat mask = nonOccludedMask(o.mask, o.occluded, truth.size());
  const std::string imageFile = !o.image.empty() ? o.image : o.pair.left;
  Segmentation facets;
  if (!imageFile.empty()) {
    const cv::Mat image = io::readImageFile(imageFile);
    if (image.size() != truth.size()) throw Error(imageFile, "image size differs from the truth's");
    facets = evaluationFacets(image);
  }
  const Segmentation* facetsPtr = imageFile.empty() ? nullptr : &facets;
  const eval::DepthEvalParams ep;
  const eval::DepthMetrics m = eval::evaluateDisparity(pred, truth, mask, facetsPtr, ep);

  RunReport report("eval depth", reportPath.parent_path());
  report.parameters() = {{"pred", o.pred},           {"truth", o.truth},   {"scale", o.scale},
                         {"mask", o.mask},           {"occluded", o.occluded}, {"image", imageFile}, {"facetTolerance", ep.facetTolerance},
                         {"facetMinTruthPixels", ep.facetMinTruthPixels}};
  report.setPlanned(1);
  report.addItem(inputId(o.pred), {{"metrics", eval::toJson(m)}});
  report.extra()["metrics"] = eval::toJson(m);
  report.extra()["facet_tolerance_px"] = ep.facetTolerance;
  std::printf("%-16s %7s %7s %11s %7s %8s %9s\n", "method", "bad1 %", "bad2 %", "bad1_nonocc", "mae px", "facets %",
              "coverage");
  printDepthRow("prediction", m);
  if (o.baselines) {
    const StereoViews views = readStereoViews(o.pair);
    if (views.left.size() != truth.size()) throw Error(o.pair.left, "view size differs from the truth's");
    nlohmann::json baselines = nlohmann::json::object();
    for (const auto& [name, disparity] : baselineDisparities(views, o.pair, o.matcher, nullptr)) {
      const eval::DepthMetrics b = eval::evaluateDisparity(disparity, truth, mask, facetsPtr, ep);
      baselines[name] = eval::toJson(b);
      printDepthRow(name, b);
    }
    report.extra()["baselines"] = baselines;
    report.parameters()["left"] = o.pair.left;
    report.parameters()["right"] = o.pair.right;
    report.parameters()["numDisparities"] = o.matcher.numDisparities;
  }
  report.write(reportPath.filename().string());
  finishBatch(ctx, report);
}

}  // namespace

void registerEvalDepthCommand(CLI::App& app, Context& ctx) {
  CLI::App* evalCmd = app.get_subcommand("eval");  // registered by eval_command.cpp (main.cpp order)
  CLI::App* cmd = evalCmd->add_subcommand(
      "depth", "Bad-pixel rates (holes bad), MAE, facet measure and coverage of a disparity map");
  auto o = std::make_shared<EvalDepthOptions>();
  cmd->add_option("--pred", o->pred, "Disparity to score (float TIFF such as depth correct's disparity.tiff)")->required();
  cmd->add_option("--pred-scale", o->predScale, "Stored value per pixel of disparity in --pred (0 = format default)");
  cmd->add_option("--truth", o->truth, "Ground-truth disparity (Middlebury PNG/BMP with --scale, PFM, KITTI 16-bit PNG, float TIFF)")
      ->required();
  cmd->add_option("--scale", o->scale, "Stored value per pixel of disparity in --truth (Middlebury s; 0 = format default)");
  cmd->add_option("--mask", o->mask, "Non-occluded mask (255 = non-occluded) for bad1_nonocc");
  cmd->add_option("--occluded", o->occluded, "Occlusion mask (255 = occluded, as the simulator's stereo_*_occlusion.png)")
      ->excludes("--mask");
  cmd->add_option("--image", o->image, "Left colour image: its superpixels are the facets (default --left)");
  cmd->add_flag("--baselines", o->baselines, "Also score StereoBM, StereoSGBM and both with the WLS filter on --left/--right");
  cmd->add_option("--left", o->pair.left, "Left view (with --baselines)");
  cmd->add_option("--right", o->pair.right, "Right view (with --baselines)");
  addMatcherOptions(*cmd, o->matcher, false);
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_option("-o,--out", o->out, "Folder for eval.json (default: the folder of --pred)");
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer(
      "Examples (the first after the first example of sylva depth correct --help):\n"
      "  sylva eval depth --pred depth-cones/disparity.tiff --truth ../shared/data/middlebury-cones/disp_left.tif "
      "--mask ../shared/data/middlebury-cones/occlusion.png --baselines --left "
      "../shared/data/middlebury-cones/left_rgb.tif --right ../shared/data/middlebury-cones/right_rgb.tif --overwrite\n"
      "  sylva eval depth --pred ../shared/data/middlebury-stereo/teddy/groundtruth.png --pred-scale 4 "
      "--truth ../shared/data/middlebury-stereo/teddy/groundtruth.png --scale 4 --out eval-teddy");
  cmd->callback([o, &ctx]() { runEvalDepth(*o, ctx); });
}

}  // namespace sylva::cli
