// sylva depth correct — fitting-plane depth correction (§2.5.1) of a stereo pair's disparity or of a
// given disparity image.
//
//   sylva depth correct --left L --right R [--matcher bm|sgbm] [--num-disparities 64] [--scale S]
//                       [--block-size 0] [--params P.json] [--set key=value ...] [--threads 0] --out OUT
//   sylva depth correct --image IMG --disparity D [--scale S] [--invalid V] [...] --out OUT
//   sylva depth correct --image IMG --depth Z [--scale S] [--invalid V] [...] --out OUT
//
// With a stereo pair, --scale S (0 < S <= 1) matches and corrects the pair resized by S (area
// averaging; a full-size Middlebury pair at 0.25 is about the 450 x 375 quarter size) and hands every
// output back on the input grid in input pixels (depth::resampleDisparity); --num-disparities stays
// in input pixels (the matcher searches it x S, rounded up to a multiple of 16).
//
// With --depth the map is a depth image (PMD, lidar DIoI): converted to disparity FB / Z (--fb, or
// the constant that puts the median depth at 32 px: planes are planar in 1/Z, and the corrector's
// thresholds are in disparity pixels), corrected, and written back as OUT/depth.tiff /
// raw_depth.tiff in the file's unit / --scale.
//
// Writes OUT/disparity.tiff (float32 corrected disparity, px, NaN = unknown), OUT/raw_disparity.tiff
// (the input disparity as read or matched, NaN = unknown), OUT/depth_colour.png (corrected
// disparity, viridis, with a colour bar), OUT/regions.png (facets: textured / uniform / rejected),
// OUT/before_after.png (input | corrected on one colour scale) and OUT/report.json (inputs, parameters, counts, timings). Bad input (views of different sizes,
// a disparity image of the wrong type or size, nothing valid) prints one error line naming the
// file and writes nothing.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "depth_support.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/depth/disparity_resample.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/disparity_io.hpp"

namespace sylva::cli {
namespace {

namespace fs = std::filesystem;

struct DepthCorrectOptions {
  StereoPairFiles pair;
  MatcherOptions matcher;
  std::string image, disparity, depthMap;
  double scale = 0.0;
  double focalBaseline = 0.0;
  std::string invalid;
  std::string params;
  std::vector<std::string> sets;
  int threads = 0;
  std::string out;
  RerunOptions rerun;
};

// k / v where v is finite and > 0, NaN elsewhere: depth <-> disparity with k = fx * baseline.
cv::Mat reciprocalTimes(const cv::Mat& m, double k) {
  cv::Mat out(m.size(), CV_32FC1);
  for (int y = 0; y < m.rows; ++y) {
    const float* in = m.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x)
      o[x] = std::isfinite(in[x]) && in[x] > 0 ? static_cast<float>(k / in[x]) : std::numeric_limits<float>::quiet_NaN();
  }
  return out;
}

double finiteMaxDisparity(const cv::Mat& d) {
  double hi = 0;
  for (int y = 0; y < d.rows; ++y) {
    const float* p = d.ptr<float>(y);
    for (int x = 0; x < d.cols; ++x)
      if (std::isfinite(p[x])) hi = std::max(hi, double(p[x]));
  }
  return hi;
}

void runDepthCorrect(const DepthCorrectOptions& o, Context& ctx) {
  const bool stereo = !o.pair.left.empty() || !o.pair.right.empty();
  // --depth D is the --disparity form for depth maps (PMD, lidar DIoI): corrected as inverse depth.
  const bool isDepth = !o.depthMap.empty();
  const std::string mapFile = isDepth ? o.depthMap : o.disparity;
  const bool given = !o.image.empty() || !mapFile.empty();
  if (stereo == given) throw Error("--left", "give either --left and --right (a stereo pair) or --image and --disparity");
  if (stereo && (o.pair.left.empty() || o.pair.right.empty()))
    throw Error(o.pair.left.empty() ? "--left" : "--right", "a stereo pair needs both --left and --right");
  if (given && (o.image.empty() || mapFile.empty()))
    throw Error(o.image.empty() ? "--image" : "--disparity", "a given map needs --image and --disparity (or --depth)");
  if (stereo && !o.invalid.empty()) throw Error("--invalid", "--invalid describes a --disparity / --depth file");
  if (stereo && (o.scale < 0 || o.scale > 1 || !std::isfinite(o.scale)))
    throw Error("--scale", "with a stereo pair it is the processing size, 0 < S <= 1 (0 = full size)");
  const std::optional<double> invalid =
      o.invalid.empty() ? std::nullopt : std::optional<double>(parseNumber(o.invalid, "--invalid"));
  if (o.scale < 0 || !std::isfinite(o.scale)) throw Error("--scale", "must be >= 0 (0 = the format's default)");
  if (o.focalBaseline < 0 || !std::isfinite(o.focalBaseline)) throw Error("--fb", "must be > 0 (or 0 = automatic)");
  if (o.focalBaseline > 0 && !isDepth) throw Error("--fb", "converts a --depth map; a disparity needs none");
  const int threads = threadCount(o.threads);
  const depth::PlaneFitParams params = correctorParams(o.params, o.sets);
  const depth::MatcherKind kind = matcherKind(o.matcher.matcher);
  // The processing grid of a stereo pair: S x the input, with the search range scaled alike.
  const double processingScale = stereo && o.scale > 0 ? o.scale : 1.0;
  MatcherOptions scaledMatcher = o.matcher;
  if (processingScale < 1.0)
    scaledMatcher.numDisparities =
        16 * std::max(1, static_cast<int>(std::ceil(o.matcher.numDisparities * processingScale / 16.0)));
  const depth::StereoMatchParams mp = matchParams(scaledMatcher, kind, false);
  const fs::path out(o.out);
  prepareOutputFolder(out, o.rerun, "depth correct");
  cv::setNumThreads(threads);

  const auto t0 = std::chrono::steady_clock::now();
  cv::Mat image, raw;
  double fb = 0;  // fx * baseline of a --depth map's conversion
  StageTimings timings;
  std::string imageFile, disparityFile;
  cv::Size inputSize;
  if (stereo) {
    StereoViews views = readStereoViews(o.pair);
    inputSize = views.left.size();
    if (processingScale < 1.0) views = resizedViews(views, processingScale, o.pair);
    image = views.left;
    imageFile = o.pair.left;
    disparityFile = o.pair.left;
    const depth::StereoMatch m = matchFiles(views, o.pair, mp);
    raw = m.disparity;
    timings.append(m.timings);
  } else {
    image = io::readImageFile(o.image);
    inputSize = image.size();
    imageFile = o.image;
    disparityFile = mapFile;
    raw = io::readDisparity(mapFile, o.scale, invalid);
    if (isDepth) {
      // The corrector's thresholds are in disparity pixels: convert with fx * B when given, else
      // with the constant that puts the median depth at 32 px (planes are planar either way).
      std::vector<float> valid;
      for (int y = 0; y < raw.rows; ++y)
        for (int x = 0; x < raw.cols; ++x)
          if (const float z = raw.at<float>(y, x); std::isfinite(z)) valid.push_back(z);
      if (valid.empty()) throw Error(mapFile, "no valid depth (every pixel is unknown)");
      std::nth_element(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(valid.size() / 2), valid.end());
      fb = o.focalBaseline > 0 ? o.focalBaseline : 32.0 * valid[valid.size() / 2];
      raw = reciprocalTimes(raw, fb);
    }
    if (raw.size() != image.size())
      throw Error(mapFile, "size " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
                                   " differs from the image's " + std::to_string(image.cols) + "x" +
                                   std::to_string(image.rows) + " (" + o.image + ")");
  }
  const depth::PlaneFitCorrector corrector(params);
  const depth::PlaneFitResult r = correctFiles(corrector, image, raw, imageFile, disparityFile);
  timings.append(r.timings);
  throwIfInterrupted();

  // Outputs on the input grid in input pixels (a no-op at full size).
  const bool resampled = inputSize != image.size();
  const cv::Mat corrected = resampled ? depth::resampleDisparity(r.disparity, inputSize) : r.disparity;
  const cv::Mat rawOut = resampled ? depth::resampleDisparity(raw, inputSize) : raw;
  cv::Mat facetPicture = facetKindPicture(image, r);
  if (resampled) cv::resize(facetPicture, facetPicture, inputSize, 0, 0, cv::INTER_NEAREST);
  const double hi = std::max(finiteMaxDisparity(corrected), finiteMaxDisparity(rawOut));
  const std::string stem = isDepth ? "depth" : "disparity";
  const fs::path disparityPath = out / (stem + ".tiff"), rawPath = out / ("raw_" + stem + ".tiff");
  const fs::path colourPath = out / "depth_colour.png", regionsPath = out / "regions.png";
  const fs::path beforeAfterPath = out / "before_after.png";
  const std::string unit = isDepth ? "fx B / depth, px" : "disparity px";
  writeAllOrNothing({imageProduct(disparityPath, isDepth ? reciprocalTimes(corrected, fb) : corrected),
                     imageProduct(rawPath, isDepth ? reciprocalTimes(rawOut, fb) : rawOut),
                     imageProduct(colourPath, disparityPicture(corrected, hi, unit)),
                     imageProduct(regionsPath, facetPicture),
                     imageProduct(beforeAfterPath, beforeAfterPicture(rawOut, corrected, hi, unit))});
  RunReport report("depth correct", out);
  report.parameters() = {{"depth", params.toJson()}};
  if (stereo)
    report.parameters()["stereo"] = {{"matcher", depth::matcherName(kind)},
                                     {"numDisparities", mp.numDisparities},
                                     {"blockSize", mp.effectiveBlockSize()},
                                     {"scale", processingScale},
                                     {"processingWidth", image.cols},
                                     {"processingHeight", image.rows}};
  report.parameters()["threads"] = threads;
  if (isDepth) report.parameters()["focalBaseline"] = fb;
  report.setPlanned(1);
  nlohmann::json inputs = stereo ? nlohmann::json{{"left", o.pair.left}, {"right", o.pair.right}}
                                 : nlohmann::json{{"image", o.image}, {isDepth ? "depth" : "disparity", mapFile}};
  const std::string id = inputId(stereo ? o.pair.left : o.image);
  report.addItem(id,
                 {{"inputs", inputs},
                  {"width", inputSize.width},
                  {"height", inputSize.height},
                  {"correction", r.summary()},
                  {"timings", timings.toJson()}},
                 {{stem, disparityPath},
                  {"raw_" + stem, rawPath},
                  {"depth_colour", colourPath},
                  {"regions", regionsPath},
                  {"before_after", beforeAfterPath}});
  for (const StageTiming& s : timings.stages()) report.addStage(s.name, s.ms);
  report.addStage("total", millisecondsSince(t0));
  report.write();
  finishBatch(ctx, report);
  if (!ctx.quiet)
    std::fprintf(stderr, "%s: %d facets (%d textured, %d uniform, %d rejected), %d pixels filled, %d replaced, %.1f ms\n",
                 id.c_str(), r.facets.count, r.textured, r.uniform, r.rejected, r.filledPixels, r.replacedPixels,
                 r.timings.totalMs());
}

}  // namespace

void registerDepthCommand(CLI::App& app, Context& ctx) {
  CLI::App* group = app.add_subcommand("depth", "Stereo depth: fitting-plane correction (§2.5.1)");
  group->require_subcommand(1);
  group->footer(
      "Examples:\n"
      "  sylva depth correct --left ../shared/data/middlebury-cones/left_rgb.tif "
      "--right ../shared/data/middlebury-cones/right_rgb.tif --matcher sgbm --out depth-cones");
  auto o = std::make_shared<DepthCorrectOptions>();
  CLI::App* cmd = group->add_subcommand(
      "correct", "Fill and repair a disparity map from superpixel planes: disparity.tiff, pictures, report.json");
  cmd->add_option("--left", o->pair.left, "Left (reference) view of a rectified stereo pair");
  cmd->add_option("--right", o->pair.right, "Right view");
  addMatcherOptions(*cmd, o->matcher, true);
  cmd->add_option("--image", o->image, "Colour image the --disparity belongs to");
  cmd->add_option("--disparity", o->disparity,
                  "Disparity image to correct (float TIFF, PFM, 16-bit PNG / 256, 8-bit PNG with --scale)");
  cmd->add_option("--depth", o->depthMap,
                  "Depth map to correct instead of --disparity (PMD, lidar; same formats): corrected as inverse "
                  "depth, written as depth.tiff in the file's unit / --scale")
      ->excludes("--disparity");
  cmd->add_option("--fb", o->focalBaseline,
                  "With --depth: fx * baseline (px x depth unit), disparity = FB / depth "
                  "(default: the value that puts the median depth at 32 px)");
  cmd->add_option("--scale", o->scale,
                  "With --disparity / --depth: stored value per pixel of disparity (0 = the format's default). "
                  "With --left / --right: match and correct the pair resized by S, 0 < S <= 1 (0 = full size); "
                  "outputs come back on the input grid in input pixels");
  cmd->add_option("--invalid", o->invalid, "Stored value of --disparity that means unknown (besides <= 0 and NaN)");
  cmd->add_option("--params", o->params, "Corrector parameter file (JSON object of depth parameters)");
  cmd->add_option("--set", o->sets, "Override a parameter, e.g. --set depth.segmentationK=300 (repeatable)");
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_option("-o,--out", o->out, "Output folder (new or empty; see --overwrite)")->required();
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer(
      "Parameters (--set depth.KEY=VALUE):\n" + depth::PlaneFitParams::table().helpText("depth") +
      "\nExamples:\n"
      "  sylva depth correct --left ../shared/data/middlebury-cones/left_rgb.tif "
      "--right ../shared/data/middlebury-cones/right_rgb.tif --matcher sgbm --out depth-cones\n"
      "  sylva depth correct --left ../shared/data/middlebury-cones/left_rgb.tif "
      "--right ../shared/data/middlebury-cones/right_rgb.tif --scale 0.5 --out depth-cones-half\n"
      "  sylva depth correct --image ../shared/data/middlebury-cones/left_rgb.tif "
      "--disparity ../shared/data/middlebury-cones/disp_left.tif --out depth-truth");
  cmd->callback([o, &ctx]() { runDepthCorrect(*o, ctx); });
}

}  // namespace sylva::cli
