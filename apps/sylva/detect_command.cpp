// sylva detect vegetation --method index|SPEC: run a vegetation detector (an index threshold, the
// seed rule, the spreading detector; vegetation/detector.hpp) over a dataset or files.
#include <cstdio>
#include <memory>

#include "cli_util.hpp"
#include "command.hpp"
#include "fusion_support.hpp"
#include "output_folder.hpp"
#include "sylva/io/dataset.hpp"
#include "multicam_support.hpp"
#include "vegetation_run.hpp"

namespace sylva::cli {
namespace {

struct DetectOptions {
  std::string method = "index";
  std::string index = "ndvi";
  std::string threshold = "0.3";
  bool seed = false;            // --seed-rule
  bool deprecatedSeed = false;  // --seed (flag; a number everywhere else)
  double tau = vegetation::IndexDetectorParams{}.tau;
  double eta = vegetation::IndexDetectorParams{}.eta;
  std::string dataset;
  std::string model;  // --method fusion / multicam
  std::string split = "all";
  CLI::Option* modelOpt = nullptr;
  CLI::Option* splitOpt = nullptr;
  std::vector<std::string> inputs;
  std::string layout;
  std::string out;
  bool debugImages = false;
  std::string products = "mask,score,overlay";
  bool noScores = false;
  CLI::Option* productsOpt = nullptr;
  RerunOptions rerun;
  spectral::IndexParams indexParams;
  CLI::Option* tauOpt = nullptr;
  CLI::Option* etaOpt = nullptr;
  std::vector<CLI::Option*> indexOnly;  // --index, --threshold, --seed-rule, --tau, --eta
  SpreadingOptions spreading;
  std::string groundReference;  // --method multicam
};

vegetation::IndexDetectorParams detectorParams(const DetectOptions& o) {
  vegetation::IndexDetectorParams p;
  p.indexParams = o.indexParams;
  const auto kinds = parseIndexList(o.index, "--index");
  if (kinds.size() != 1) throw Error("--index", "detect takes one index, got '" + o.index + "'");
  p.index = kinds.front();
  if (o.seed || o.deprecatedSeed) {
    p.mode = vegetation::ThresholdMode::Seed;
    p.tau = o.tau;
    p.eta = o.eta;
  } else if ((o.tauOpt && o.tauOpt->count()) || (o.etaOpt && o.etaOpt->count())) {
    throw Error(o.tauOpt->count() ? "--tau" : "--eta", "only applies with --seed-rule");
  } else if (o.threshold == "otsu" || o.threshold == "Otsu" || o.threshold == "OTSU") {
    p.mode = vegetation::ThresholdMode::Otsu;
  } else {
    p.mode = vegetation::ThresholdMode::Fixed;
    try {
      p.threshold = parseNumber(o.threshold, "--threshold");
    } catch (const Error&) {
      throw Error("--threshold", "expected a number or 'otsu', got '" + o.threshold + "'");
    }
  }
  try {
    p.validate();
  } catch (const Error& e) {
    rethrowNamingOption(e);
  }
  return p;
}

// `--method index` takes its index and threshold from --index / --threshold / --seed; any other
// method is a spec of vegetation/detector.hpp, which says everything itself.
std::unique_ptr<vegetation::Detector> makeMethod(const DetectOptions& o) {
  const bool spreading = o.method == "spreading" || o.method.rfind("spreading@", 0) == 0;
  if (o.spreading.given() && !spreading)
    throw Error(o.spreading.paramsOpt->count() ? "--params" : "--set", "only applies with --method spreading");
  if (o.method == "index") return vegetation::makeIndexDetector(detectorParams(o));
  for (const CLI::Option* opt : o.indexOnly)
    if (opt->count())
      throw Error(opt->get_name(), "only applies with --method index (the spec '" + o.method +
                                       "' sets the index and threshold itself)");
  vegetation::DetectorConfig config;
  config.indexParams = o.indexParams;
  if (spreading) config.spreading = spreadingParams(o.spreading);
  try {
    return vegetation::makeDetector(o.method, config);
  } catch (const Error& e) {
    if (e.subject() == o.method) throw Error("--method", "'" + o.method + "': " + e.problem());
    rethrowNamingOption(e);
  }
}

// --method fusion reads frames (camera + lidar + calibration) and a trained model.
void runFusionDetect(const DetectOptions& o, Context& ctx) {
  if (o.model.empty()) throw Error("--model", "--method fusion needs --model MODEL (from sylva train fusion)");
  if (o.dataset.empty()) throw Error("--dataset", "--method fusion needs --dataset sim:DIR|rellis:DIR|semantickitti:DIR");
  if (!o.inputs.empty()) throw Error("--input", "--method fusion reads frame datasets (--dataset), not image files");
  for (const CLI::Option* opt : o.indexOnly)
    if (opt->count()) throw Error(opt->get_name(), "does not apply with --method fusion");
  if (o.spreading.given()) throw Error("--set", "does not apply with --method fusion (the model holds its parameters)");
  FusionDetectRun run;
  run.dataset = o.dataset;
  run.split = o.split;
  run.model = o.model;
  run.outDir = o.out;
  run.rerun = o.rerun;
  runFusionDetection(run, ctx);
}

// `--method multicam`: the MultiCam classifier of a model file over a sim: dataset
// (multicam_detect.cpp); the index / spreading options do not apply.
void runMultiCamDetect(const DetectOptions& o, Context& ctx) {
  for (const CLI::Option* opt : o.indexOnly)
    if (opt->count()) throw Error(opt->get_name(), "does not apply to --method multicam (the model says everything)");
  if (o.spreading.given()) throw Error("--set", "does not apply to --method multicam");
  if (o.model.empty()) throw Error("--model", "required with --method multicam (sylva train multicam --out MODEL)");
  if (o.dataset.empty() || o.dataset.rfind("sim:", 0) != 0)
    throw Error("--dataset", "--method multicam reads MultiCam frames: give --dataset sim:DIR");
  if (o.noScores && o.productsOpt->count()) throw Error("--no-scores", "excludes --products (say it in --products)");
  MultiCamDetectRun run;
  run.dataset = o.dataset;
  run.model = o.model;
  run.groundReference = o.groundReference;
  run.out = o.out;
  run.rerun = o.rerun;
  run.products = parseProducts(o.noScores ? "mask,overlay" : o.products);
  runMultiCamDetection(run, ctx);
}

void runDetect(const DetectOptions& o, Context& ctx) {
  if (o.method == "fusion") return runFusionDetect(o, ctx);
  if (o.method == "multicam") return runMultiCamDetect(o, ctx);
  if (o.modelOpt->count()) throw Error("--model", "only applies with --method fusion or --method multicam");
  if (o.splitOpt->count()) throw Error("--split", "only applies with --method fusion");
  if (!o.groundReference.empty()) throw Error("--ground-reference", "only applies with --method multicam");
  if (o.deprecatedSeed)
    std::fprintf(stderr, "sylva: warning: --seed (the seed rule) is deprecated: use --seed-rule (--seed is a number "
                         "in every other command)\n");
  const std::unique_ptr<vegetation::Detector> detector = makeMethod(o);
  DetectRun run;
  run.detector = detector.get();
  run.debugImages = o.debugImages;
  if (o.noScores && o.productsOpt->count()) throw Error("--no-scores", "excludes --products (say it in --products)");
  run.products = parseProducts(o.noScores ? "mask,overlay" : o.products);
  run.outDir = o.out;
  const std::string layout = o.layout.empty() ? std::string() : canonicalLayout(o.layout);
  if (!o.dataset.empty()) {
    const io::Dataset ds = io::openDataset(o.dataset);
    run.items = ds.items;
    // --layout with a dataset overrides every item's layout (as in train spreading).
    if (!layout.empty())
      for (io::DatasetItem& item : run.items) item.layout = layout;
    run.inputs = {{"dataset", ds.spec}, {"kind", ds.kind}, {"root", ds.root.string()}};
    if (!layout.empty()) run.inputs["layout"] = layout;
  } else if (!o.inputs.empty()) {
    if (layout.empty())
      throw Error("--layout", "required with --input (known: " + knownLayouts() + ")");
    run.items = itemsFromInputs(o.inputs, layout);
    run.inputs = {{"files", o.inputs}, {"layout", layout}};
  } else {
    throw Error("--dataset", "give --dataset SPEC or --input FILE... --layout NAME");
  }
  // The folder is checked (and cleared or resumed) before any item is computed.
  const PreviousRun previous = prepareOutputFolder(o.out, o.rerun, "detect vegetation");
  run.finished = previous.finishedItems(o.out);

  const DetectOutcome res = runDetection(run, ctx);
  std::printf("sylva detect: %s: %zu of %zu item(s) written to %s", detector->name().c_str(), res.written,
              run.items.size(), o.out.c_str());
  if (res.failed) std::printf(" (%zu failed)", res.failed);
  std::printf("\n");
  if (res.truthItems > 0) std::printf("%s", res.report.formatTable(false).c_str());
  std::fflush(stdout);
}

}  // namespace

void registerDetectCommand(CLI::App& app, Context& ctx) {
  CLI::App* detect = app.add_subcommand("detect", "Detect a class of things in images (vegetation)");
  detect->require_subcommand(1);
  detect->footer(
      "Example:\n"
      "  sylva detect vegetation --dataset cwfid:../shared/data/cwfid --index ndvi --threshold 0.3 --out OUT-ndvi\n"
      "Run 'sylva detect vegetation --help' for its options and more examples.");
  CLI::App* veg = detect->add_subcommand(
      "vegetation",
      "Find vegetation: threshold a vegetation index (fixed, Otsu, or the NDVI+MNDVI seed rule of §6.4), or "
      "any method spec");
  auto opts = std::make_shared<DetectOptions>();

  veg->add_option("--method", opts->method,
                  "'index' (with --index/--threshold/--seed), 'fusion' (with --model) or a method spec: " + vegetation::detectorSpecSummary())
      ->capture_default_str();
  CLI::Option* idx =
      veg->add_option("--index", opts->index, "Vegetation index: " + knownIndices())->capture_default_str();
  CLI::Option* thr =
      veg->add_option("--threshold", opts->threshold,
                      "Fixed threshold (vegetation where index >= value; <= for cive) or 'otsu' for a "
                      "per-image Otsu threshold")
          ->capture_default_str();
  CLI::Option* seed = veg->add_flag("--seed-rule", opts->seed,
                                    "Seed rule of §6.4 step 1: NDVI >= tau AND MNDVI >= eta (ignores --index)");
  CLI::Option* oldSeed =
      veg->add_flag("--seed", opts->deprecatedSeed, "Deprecated spelling of --seed-rule")->group("Deprecated");
  oldSeed->excludes(thr);
  opts->tauOpt = veg->add_option("--tau", opts->tau, "NDVI threshold of the seed rule (tau_up, §6.4)")
                     ->capture_default_str();
  opts->etaOpt = veg->add_option("--eta", opts->eta, "MNDVI threshold of the seed rule (eta_up, §6.4)")
                     ->capture_default_str();
  seed->excludes(thr);
  opts->indexOnly = {idx, thr, seed, oldSeed, opts->tauOpt, opts->etaOpt};
  addIndexParamOptions(*veg, opts->indexParams);
  addSpreadingOptions(*veg, opts->spreading);
  veg->add_flag("--debug-images", opts->debugImages,
                "Also write the method's intermediate products (<id>_<name>.png/.tiff, <id>_score.png)");
  opts->productsOpt = veg->add_option("--products", opts->products,
                                      "Per-item files to write: mask (always), score (float TIFF), overlay")
                          ->capture_default_str();
  veg->add_flag("--no-scores", opts->noScores, "Skip the float score TIFFs (= --products mask,overlay)");
  addRerunOptions(*veg, opts->rerun, true);
  veg->add_option("--ground-reference", opts->groundReference,
                  "--method multicam: flat-ground reference .tiff (default RUN/multicam_ground_reference.tiff)");

  CLI::Option* ds = veg->add_option("--dataset", opts->dataset,
                                    "Dataset spec: cwfid:DIR, csv:FILE (or FILE.csv), synthetic:DIR");
  CLI::Option* in = veg->add_option("-i,--input", opts->inputs,
                                    "Image file(s); with a multi-file layout give the files of each "
                                    "image in slot order (e.g. a_rgb.png a_nir.png b_rgb.png b_nir.png)");
  veg->add_option("--layout", opts->layout,
                  "Band layout of --input files, or of every dataset item (overrides the dataset's): " + knownLayouts());
  ds->excludes(in);
  opts->modelOpt = veg->add_option("--model", opts->model,
                                   "--method fusion / multicam: the model file of sylva train fusion / train multicam");
  opts->splitOpt = veg->add_option("--split", opts->split, "--method fusion: items of the dataset (io split grammar)")
                       ->capture_default_str();
  veg->add_option("-o,--out", opts->out, "Output folder (new or empty; see --overwrite, --resume)")->required();

  veg->footer(
      "Outputs in OUT: <id>_mask.png (0/255, 255 = vegetation), <id>_score.tiff (float32 index, NaN\n"
      "where undefined; methods with a score only), <id>_overlay.png (vegetation tinted green),\n"
      "report.json (inputs, method, parameters, per-item thresholds, timings, version; metrics when the\n"
      "dataset has truth). --debug-images adds the intermediate products: <id>_score.png (score\n"
      "colour-mapped) and, for spreading, <id>_seed.png, <id>_vision.png, <id>_spectral.png (masks),\n"
      "<id>_texture.tiff/.png (texture confidence).\n"
      "Method specs: index:NAME (default threshold), index:NAME@T, index:NAME@otsu, index:vinorm@M/N,\n"
      "seed, seed@TAU/ETA, spreading, spreading@KEY=VALUE[/KEY=VALUE...] (docs/cli.md), or multicam with\n"
      "--model MODEL --dataset sim:DIR (ch. 5 MultiCam classifier; also writes <id>_points.ply).\n"
      "--method fusion --model MODEL --dataset sim:DIR|rellis:DIR|semantickitti:DIR (camera + lidar, ch. 4) writes\n"
      "<id>_mask.png, <id>_known.png (255 = inside the image of interest; outside it the mask is 0 and the\n"
      "score NaN: unknown, not other), <id>_score.tiff (SVM decision value), <id>_overlay.png and <id>.label (per point:\n"
      "0 vegetation, 1 other, 65535 not in the camera; the classes of the vegetation grouping).\n"
      "A bad item prints one 'sylva: error: <file>: <problem>' line and is skipped; the exit code is\n"
      "then 2 (1 when every item failed). OUT must be new or empty: --overwrite replaces an earlier run's\n"
      "files, --resume finishes an interrupted run. Ctrl-C stops after the current item (exit 130).\n\n"
      "Examples (after `sylva demo --out demo-out`):\n"
      "  sylva detect vegetation --dataset cwfid:../shared/data/cwfid --method index --index ndvi \\\n"
      "      --threshold 0.3 --out OUT\n"
      "  sylva detect vegetation --dataset cwfid:../shared/data/cwfid --threshold otsu --no-scores --out OUT-otsu\n"
      "  sylva detect vegetation --dataset synthetic:demo-out/sun/scenes --seed-rule --tau 0.429 --eta 0.961 \\\n"
      "      --out OUT-seed\n"
      "  sylva detect vegetation --dataset synthetic:demo-out/led/scenes --method index:mndvi@otsu --out OUT-mndvi\n"
      "  sylva detect vegetation --dataset synthetic:demo-out/sun/scenes --method spreading --params synthetic \\\n"
      "      --debug-images --set spreading.spreadScale=1.8 --out OUT-spreading\n"
      "  sylva detect vegetation --method fusion --model fusion.json --dataset sim:sims --out OUT-fusion\n"
      "  sylva detect vegetation --input demo-out/sun/scenes/good_001_rgb.png demo-out/sun/scenes/good_001_nir.png \\\n"
      "      --layout rgb+nir --index savi --out OUT-savi");
  veg->callback([opts, &ctx] { runDetect(*opts, ctx); });
}

}  // namespace sylva::cli
