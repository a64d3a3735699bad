// sylva detect vegetation --method index|SPEC: run a vegetation detector (an index threshold, the
// seed rule, the spreading detector; vegetation/detector.hpp) over a dataset or files.
#include <cstdio>
#include <memory>

#include "cli_util.hpp"
#include "command.hpp"
#include "sylva/io/dataset.hpp"
#include "vegetation_run.hpp"

namespace sylva::cli {
namespace {

struct DetectOptions {
  std::string method = "index";
  std::string index = "ndvi";
  std::string threshold = "0.3";
  bool seed = false;
  double tau = vegetation::IndexDetectorParams{}.tau;
  double eta = vegetation::IndexDetectorParams{}.eta;
  std::string dataset;
  std::vector<std::string> inputs;
  std::string layout;
  std::string out;
  bool debugImages = false;
  spectral::IndexParams indexParams;
  CLI::Option* tauOpt = nullptr;
  CLI::Option* etaOpt = nullptr;
  std::vector<CLI::Option*> indexOnly;  // --index, --threshold, --seed, --tau, --eta
  SpreadingOptions spreading;
};

vegetation::IndexDetectorParams detectorParams(const DetectOptions& o) {
  vegetation::IndexDetectorParams p;
  p.indexParams = o.indexParams;
  const auto kinds = parseIndexList(o.index, "--index");
  if (kinds.size() != 1) throw Error("--index", "detect takes one index, got '" + o.index + "'");
  p.index = kinds.front();
  if (o.seed) {
    p.mode = vegetation::ThresholdMode::Seed;
    p.tau = o.tau;
    p.eta = o.eta;
  } else if ((o.tauOpt && o.tauOpt->count()) || (o.etaOpt && o.etaOpt->count())) {
    throw Error(o.tauOpt->count() ? "--tau" : "--eta", "only applies with --seed");
  } else if (o.threshold == "otsu" || o.threshold == "Otsu") {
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

void runDetect(const DetectOptions& o, Context& ctx) {
  const std::unique_ptr<vegetation::Detector> detector = makeMethod(o);
  DetectRun run;
  run.detector = detector.get();
  run.debugImages = o.debugImages;
  run.outDir = o.out;
  if (!o.dataset.empty()) {
    const io::Dataset ds = io::openDataset(o.dataset);
    run.items = ds.items;
    run.inputs = {{"dataset", ds.spec}, {"kind", ds.kind}, {"root", ds.root.string()}};
  } else if (!o.inputs.empty()) {
    if (o.layout.empty())
      throw Error("--layout", "required with --input (known: " + knownLayouts() + ")");
    run.items = itemsFromInputs(o.inputs, o.layout);
    run.inputs = {{"files", o.inputs}, {"layout", o.layout}};
  } else {
    throw Error("--dataset", "give --dataset SPEC or --input FILE... --layout NAME");
  }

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
  CLI::App* veg = detect->add_subcommand(
      "vegetation",
      "Find vegetation: threshold a vegetation index (fixed, Otsu, or the NDVI+MNDVI seed rule of §6.4), or "
      "any method spec");
  auto opts = std::make_shared<DetectOptions>();

  veg->add_option("--method", opts->method,
                  "'index' (with --index/--threshold/--seed) or a method spec: " + vegetation::detectorSpecSummary())
      ->capture_default_str();
  CLI::Option* idx =
      veg->add_option("--index", opts->index, "Vegetation index: " + knownIndices())->capture_default_str();
  CLI::Option* thr =
      veg->add_option("--threshold", opts->threshold,
                      "Fixed threshold (vegetation where index >= value; <= for cive) or 'otsu' for a "
                      "per-image Otsu threshold")
          ->capture_default_str();
  CLI::Option* seed = veg->add_flag("--seed", opts->seed,
                                    "Seed rule of §6.4 step 1: NDVI >= tau AND MNDVI >= eta (ignores --index)");
  opts->tauOpt = veg->add_option("--tau", opts->tau, "NDVI threshold of the seed rule (tau_up, §6.4)")
                     ->capture_default_str();
  opts->etaOpt = veg->add_option("--eta", opts->eta, "MNDVI threshold of the seed rule (eta_up, §6.4)")
                     ->capture_default_str();
  seed->excludes(thr);
  opts->indexOnly = {idx, thr, seed, opts->tauOpt, opts->etaOpt};
  addIndexParamOptions(*veg, opts->indexParams);
  addSpreadingOptions(*veg, opts->spreading);
  veg->add_flag("--debug-images", opts->debugImages,
                "Also write the method's intermediate products (<id>_<name>.png/.tiff, <id>_score.png)");

  CLI::Option* ds = veg->add_option("--dataset", opts->dataset,
                                    "Dataset spec: cwfid:DIR, csv:FILE (or FILE.csv), synthetic:DIR");
  CLI::Option* in = veg->add_option("--input", opts->inputs,
                                    "Image file(s); with a multi-file layout give the files of each "
                                    "image in slot order (e.g. a_rgb.png a_nir.png b_rgb.png b_nir.png)");
  veg->add_option("--layout", opts->layout, "Band layout of --input files: " + knownLayouts());
  ds->excludes(in);
  veg->add_option("--out", opts->out, "Output folder")->required();

  veg->footer(
      "Outputs in OUT: <id>_mask.png (0/255, 255 = vegetation), <id>_score.tiff (float32 index, NaN\n"
      "where undefined; methods with a score only), <id>_overlay.png (vegetation tinted green),\n"
      "report.json (inputs, method, parameters, per-item thresholds, timings, version; metrics when the\n"
      "dataset has truth). --debug-images adds the intermediate products: <id>_score.png (score\n"
      "colour-mapped) and, for spreading, <id>_seed.png, <id>_vision.png, <id>_spectral.png (masks),\n"
      "<id>_texture.tiff/.png (texture confidence).\n"
      "Method specs: index:NAME (default threshold), index:NAME@T, index:NAME@otsu, index:vinorm@M/N,\n"
      "seed, seed@TAU/ETA, spreading, spreading@KEY=VALUE[/KEY=VALUE...] (docs/cli.md).\n"
      "A bad item prints one 'sylva: error: <file>: <problem>' line and is skipped; the exit code is\n"
      "then 2.\n\n"
      "Examples:\n"
      "  sylva detect vegetation --dataset cwfid:../shared/data/cwfid --method index --index ndvi \\\n"
      "      --threshold 0.3 --out OUT\n"
      "  sylva detect vegetation --dataset cwfid:../shared/data/cwfid --threshold otsu --out OUT-otsu\n"
      "  sylva detect vegetation --dataset synthetic:scenes --seed --tau 0.429 --eta 0.961 --out OUT\n"
      "  sylva detect vegetation --dataset synthetic:scenes --method index:mndvi@otsu --out OUT\n"
      "  sylva detect vegetation --dataset cwfid:../shared/data/cwfid --method spreading --debug-images \\\n"
      "      --set spreading.spreadScale=1.8 --out OUT\n"
      "  sylva detect vegetation --input a_rgb.png a_nir.png --layout rgb+nir --index savi --out OUT");
  veg->callback([opts, &ctx] { runDetect(*opts, ctx); });
}

}  // namespace sylva::cli
