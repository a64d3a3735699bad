// sylva train multicam: learn the ch. 5 MultiCam vegetation classifier (region RBF SVM over NDVI,
// brightness, S_smooth, P_noise, uTexf, HI / HQ; vegetation/multicam_classifier.hpp) or one of the
// ch. 3 baselines on the same data (per-pixel SVM, NDVI / MNDVI thresholds) from a sim: dataset.
#include <opencv2/core/utility.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_util.hpp"
#include "command.hpp"
#include "multicam_support.hpp"
#include "sylva/core/error.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
namespace {

struct TrainMultiCamOptions {
  std::string dataset;
  std::string method = "regions";
  std::string features;
  std::string preset;
  std::string groundReference;
  std::vector<std::string> sets;
  std::string out;
  bool overwrite = false;
  int threads = 0;
};

// Everything the user typed, checked before any frame is read.
vegetation::MultiCamParams paramsOf(const TrainMultiCamOptions& o) {
  vegetation::MultiCamParams p;
  try {
    p.method = vegetation::parseMultiCamMethod(o.method);
  } catch (const Error& e) {
    throw Error("--method", e.problem());
  }
  if (!o.features.empty() && !o.preset.empty()) throw Error("--preset", "excludes --features");
  try {
    if (!o.features.empty()) p.features = vegetation::MultiCamFeatureSet::parse(o.features);
    if (!o.preset.empty()) p.features = vegetation::MultiCamFeatureSet::preset(o.preset);
  } catch (const Error& e) {
    throw Error(o.preset.empty() ? "--features" : "--preset", e.problem());
  }
  applySetEntries(p, vegetation::MultiCamParams::table(), "multicam", o.sets);
  p.validate();
  return p;
}

void runTrain(const TrainMultiCamOptions& o, Context& ctx) {
  const vegetation::MultiCamParams params = paramsOf(o);
  const fs::path out(o.out);
  if (fs::is_directory(out)) throw Error(o.out, "is a folder; --out takes the model file to write");
  if (fs::exists(out) && !o.overwrite) throw Error(o.out, "exists; give --overwrite to replace it");
  cv::setNumThreads(threadCount(o.threads));
  const io::FrameDataset ds = io::openFrameDataset(o.dataset);
  const std::vector<io::FrameItem> items = multiCamItems(ds);
  const bool regions = params.method == vegetation::MultiCamMethod::Regions;
  const bool reference =
      regions && params.extraction.geometry == vegetation::MultiCamGeometry::FlatGround;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<vegetation::MultiCamView> views;
  Progress progress(items.size(), ctx, "frames");
  for (const io::FrameItem& item : items) {
    views.push_back(loadMultiCamView(ds, item, o.groundReference, reference));
    if (views.back().vegetationTruth.empty()) throw Error(item.id, "training frame has no MultiCam vegetation truth");
    progress.step(item.id);
  }
  const double readMs = millisecondsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  const vegetation::MultiCamClassifier model = vegetation::MultiCamClassifier::train(views, params);
  writeMultiCamModel(out, model);
  std::printf("sylva train multicam: %s", vegetation::multiCamMethodName(params.method));
  if (regions) std::printf(" [%s]", params.features.toString().c_str());
  std::printf(" on %zu frame(s) (%zu samples", views.size(), model.trainingSamples());
  if (model.params().method == vegetation::MultiCamMethod::Regions ||
      model.params().method == vegetation::MultiCamMethod::PixelSvm)
    std::printf(", C %g, gamma %g, CV balanced accuracy %.3f", model.gridSearch().bestC, model.gridSearch().bestGamma,
                model.gridSearch().bestScore);
  else
    std::printf(", threshold %.4f", model.threshold());
  std::printf(") read %.1f s + trained %.1f s, written to %s\n", readMs / 1000.0, millisecondsSince(t1) / 1000.0,
              o.out.c_str());
  std::fflush(stdout);
}

}  // namespace

void registerTrainMultiCamCommand(CLI::App& app, Context& ctx) {
  CLI::App* cmd = trainGroup(app)->add_subcommand(
      "multicam", "MultiCam vegetation classifier (ch. 5 region SVM, Table 5.1 feature sets) or the ch. 3 baselines "
                  "(per-pixel SVM on NIR/red/luminance, NDVI / MNDVI thresholds)");
  auto o = std::make_shared<TrainMultiCamOptions>();
  cmd->add_option("--dataset", o->dataset, "sim:DIR with MultiCam frames and truth (sylva synth scene --sensors multicam)")
      ->required();
  cmd->add_option("--method", o->method, "regions (ch. 5) | pixel-svm | ndvi | mndvi (ch. 3 baselines)")
      ->capture_default_str();
  cmd->add_option("--features", o->features,
                  "Region features: comma list of ndvi, brightness, ssmooth, pnoise, utexf, hi, hq "
                  "(default ndvi,brightness,ssmooth,pnoise,utexf,hi)");
  cmd->add_option("--preset", o->preset,
                  "Table 5.1 row: spatial | spatial-utexf | spatial-utexf-hq | spatial-utexf-hi");
  cmd->add_option("--ground-reference", o->groundReference,
                  "Flat-ground reference .tiff for every frame (default: RUN/multicam_ground_reference.tiff)");
  cmd->add_option("--set", o->sets, "Parameter override KEY=VALUE (repeatable), e.g. extraction.geometry=intrinsics");
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->add_option("-o,--out", o->out, "Model file to write (JSON)")->required();
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing model file");
  cmd->footer(
      "The model is one JSON document (docs/formats.md \"MultiCam model files\"). Parameters: "
      "docs/cli.md.\n\nExamples:\n"
      "  sylva synth scene --preset forest-trail --sensors multicam --setup look-down --ground-reference 8 \\\n"
      "      --frames 4 --out mc-train\n"
      "  sylva train multicam --dataset sim:mc-train --preset spatial-utexf-hi --out mc.json\n"
      "  sylva train multicam --dataset sim:mc-train --method pixel-svm --out mc-pixel.json");
  cmd->callback([o, &ctx] { runTrain(*o, ctx); });
}

}  // namespace sylva::cli
