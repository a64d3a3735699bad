// sylva segment — Felzenszwalb–Huttenlocher superpixels of one or more images.
//
//   sylva segment --input IMG [--input IMG2 ...] [--layout L] [--bands red,nir] [--sigma 0.5]
//                 [--k 300] [--min-size 100] [--connectivity 4|8] [--pyramid-levels 0] --out OUT
//
// Without --layout every input is one image, segmented on all its decoded channels (1..4, in
// OpenCV's order). With --layout the inputs are taken layout-slot-count files at a time (e.g. two
// per image for rgb+nir) and segmented on the layout's bands (or --bands). Per image, named by the
// first file's stem: OUT/<stem>_labels.png (a deterministic pseudo-random colour per region, black
// for invalid pixels) and OUT/<stem>_boundaries.png (region borders in red over the first input
// file); OUT/report.json (run_report.hpp) lists every image with its segment count, the parameters
// and timings. A bad image prints one "sylva: error: <file>: ..." line and is skipped; the exit
// code is 1 when nothing could be segmented, 2 when some images were skipped.
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "run_report.hpp"
#include "segment_support.hpp"
#include "sylva/core/error.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::cli {

namespace {

namespace fs = std::filesystem;

struct SegmentOptions {
  std::vector<std::string> inputs;
  std::string layout;
  std::string bands;
  segmentation::ImageParams params;
  std::string out;
  RerunOptions rerun;
};

// Deterministic, well-spread colours: a 32-bit integer hash of the region id.
cv::Vec3b regionColour(int id) {
  std::uint32_t h = static_cast<std::uint32_t>(id) * 0x9E3779B1u + 0x7F4A7C15u;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  // Keep every channel >= 40 so no region is confused with the black of invalid pixels.
  return cv::Vec3b(static_cast<uchar>(40 + (h & 0xFF) % 216), static_cast<uchar>(40 + ((h >> 8) & 0xFF) % 216),
                   static_cast<uchar>(40 + ((h >> 16) & 0xFF) % 216));
}

cv::Mat colourLabels(const cv::Mat& labels, int count) {
  std::vector<cv::Vec3b> palette(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) palette[static_cast<std::size_t>(i)] = regionColour(i);
  cv::Mat out(labels.size(), CV_8UC3, cv::Scalar::all(0));
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (l[x] >= 0) o[x] = palette[static_cast<std::size_t>(l[x])];
  }
  return out;
}

// The first input file as an 8-bit BGR picture, with region borders (a pixel whose right or lower
// neighbour has another label) painted red.
cv::Mat boundaryOverlay(const cv::Mat& decoded, const cv::Mat& labels) {
  cv::Mat view;
  if (decoded.depth() == CV_8U) {
    view = decoded.clone();
  } else if (decoded.depth() == CV_16U) {
    decoded.convertTo(view, CV_8U, 1.0 / 257.0);
  } else {
    double lo = 0.0, hi = 0.0;
    cv::minMaxLoc(decoded.reshape(1), &lo, &hi);
    decoded.convertTo(view, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  }
  if (view.channels() == 1) cv::cvtColor(view, view, cv::COLOR_GRAY2BGR);
  if (view.channels() == 4) cv::cvtColor(view, view, cv::COLOR_BGRA2BGR);
  if (view.channels() != 3 || view.size() != labels.size()) return colourLabels(labels, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* d = y + 1 < labels.rows ? labels.ptr<int>(y + 1) : nullptr;
    cv::Vec3b* o = view.ptr<cv::Vec3b>(y);
    for (int x = 0; x < labels.cols; ++x)
      if ((x + 1 < labels.cols && l[x + 1] != l[x]) || (d && d[x] != l[x])) o[x] = cv::Vec3b(0, 0, 255);
  }
  return view;
}

void runSegment(const SegmentOptions& opt, Context& ctx) {
  validateSegmentParams(opt.params);
  const std::vector<SegmentInput> items = segmentInputs(opt.inputs, opt.layout, opt.bands);
  const fs::path out(opt.out);
  const std::map<std::string, nlohmann::json> finished =
      prepareOutputFolder(out, opt.rerun, "segment").finishedItems(out);
  const segmentation::ImageParams& p = opt.params;
  RunReport report("segment", out);
  report.parameters() = {{"method", "felzenszwalb-huttenlocher"},
                         {"layout", opt.layout.empty() ? "none" : opt.layout},
                         {"bands", opt.bands},
                         {"segmentation",
                          {{"sigma", p.sigma},
                           {"k", p.k},
                           {"minSize", p.minSize},
                           {"connectivity", p.connectivity},
                           {"pyramidLevels", p.pyramidLevels}}}};
  report.setPlanned(items.size());
  segmentation::Workspace ws;
  for (const SegmentInput& item : items) {
    if (interruptRequested()) {
      report.markInterrupted();
      break;
    }
    if (const auto done = finished.find(item.id); done != finished.end()) {
      report.addResumedItem(done->second);
      continue;
    }
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const LoadedImage img = loadSegmentInput(item);
      const auto t1 = std::chrono::steady_clock::now();
      const Segmentation seg = segmentation::segmentImage(img.planes, opt.params, img.valid, &ws);
      const auto t2 = std::chrono::steady_clock::now();
      const fs::path labelsPath = out / (item.id + "_labels.png");
      const fs::path boundariesPath = out / (item.id + "_boundaries.png");
      writeAllOrNothing({{labelsPath, colourLabels(seg.labels, seg.count)},
                         {boundariesPath, boundaryOverlay(img.display, seg.labels)}});
      const auto t3 = std::chrono::steady_clock::now();
      auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
      nlohmann::json files = nlohmann::json::array();
      for (const fs::path& f : item.files) files.push_back(f.string());
      StageTimings itemStages;
      itemStages.record("read", ms(t0, t1));
      itemStages.record("segment", ms(t1, t2));
      itemStages.record("write", ms(t2, t3));
      report.addStages(itemStages);
      report.addItem(item.id,
                     {{"inputs", files},
                      {"channels", img.channelNames},
                      {"width", seg.labels.cols},
                      {"height", seg.labels.rows},
                      {"segments", seg.count},
                      {"invalid_pixels", cv::countNonZero(seg.labels < 0)},
                      {"timings", timingsJson(ms(t0, t3), itemStages)}},
                     {{"labels", labelsPath}, {"boundaries", boundariesPath}});
      if (!ctx.quiet)
        std::fprintf(stderr, "%s: %d segments in %.1f ms\n", item.id.c_str(), seg.count, ms(t1, t2));
    } catch (const std::exception& e) {
      // A parameter error is about the item's first file (the library does not name it).
      const Error* err = dynamic_cast<const Error*>(&e);
      const std::string message =
          err && err->subject().rfind("segmentation.", 0) == 0
              ? reportItemError(ctx, item.files, Error(err->what()))
              : reportItemError(ctx, item.files, e);
      report.addFailedItem(item.id, message);
    }
  }
  if (report.written() == 0 && !report.interrupted()) {
    ctx.exitCode = kExitFailure;
    return;  // nothing segmented: no report either
  }
  report.write();
  finishBatch(ctx, report);
  if (report.interrupted())
    throw Interrupted(std::to_string(report.written() + report.failed()) + " of " + std::to_string(items.size()) +
                      " image(s) done; " + (out / "report.json").string() + " lists them (rerun with --resume)");
}

}  // namespace

void registerSegmentCommand(CLI::App& app, Context& ctx) {
  auto opt = std::make_shared<SegmentOptions>();
  CLI::App* cmd = app.add_subcommand(
      "segment", "Felzenszwalb-Huttenlocher superpixels: label image, boundary overlay, report.json");
  cmd->add_option("-i,--input", opt->inputs, "Image file(s); with --layout, the layout's files per image")
      ->required();
  cmd->add_option("--layout", opt->layout,
                  "Band layout of the inputs (" + knownLayoutList() +
                      "); default: each file alone, all its channels");
  cmd->add_option("--bands", opt->bands, "Bands to segment on, e.g. red,nir (with --layout; default all)");
  addSegmentParamOptions(*cmd, opt->params);
  cmd->add_option("-o,--out", opt->out, "Output folder (new or empty; see --overwrite, --resume)")->required();
  addRerunOptions(*cmd, opt->rerun, true);
  cmd->footer(
      "Writes OUT/<id>_labels.png, OUT/<id>_boundaries.png and OUT/report.json (<id>: the file name\n"
      "without extension and _image/_rgb/_nir suffix).\n\n"
      "Examples (the first after `sylva demo --out demo-out`):\n"
      "  sylva segment --input demo-out/sun/scenes/good_001_rgb.png --out seg\n"
      "  sylva segment --input ../shared/data/cwfid/images/002_image.png --layout cwfid "
      "--bands red,nir --k 300 --out seg-cwfid");
  cmd->callback([opt, &ctx]() { runSegment(*opt, ctx); });
}

}  // namespace sylva::cli
