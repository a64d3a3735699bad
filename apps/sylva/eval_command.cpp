// sylva eval vegetation: score predicted masks (<id>_mask.png, --pred) or run several methods side
// by side (--methods) against a dataset's truth, per pixel or per superpixel (§6.5, Table 6.1).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <memory>

#include "cli_util.hpp"
#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/io/file_set.hpp"
#include "interrupt.hpp"
#include "fusion_support.hpp"
#include "output_folder.hpp"
#include "multicam_support.hpp"
#include "vegetation_run.hpp"

namespace sylva::cli {
namespace {

struct EvalOptions {
  std::string dataset;
  std::string pred;
  std::string methods;
  std::string protocol;
  std::string out;
  bool summaryOnly = false;
  RerunOptions rerun;
  spectral::IndexParams indexParams;
  eval::SuperpixelProtocolParams superpixels;
  SpreadingOptions spreading;
};

eval::Protocol protocolOf(const EvalOptions& o) {
  if (o.protocol.empty()) return o.methods.empty() ? eval::Protocol::Pixel : eval::Protocol::Superpixel;
  const auto p = eval::parseProtocol(o.protocol);
  if (!p) throw Error("--protocol", "unknown protocol '" + o.protocol + "' (known: pixel, superpixel)");
  return *p;
}

void validateSuperpixels(const eval::SuperpixelProtocolParams& p) {
  try {
    p.validate();
  } catch (const Error& e) {
    // "superpixel.k" -> "--sp-k": name the option the user typed.
    const std::string field = e.subject().substr(e.subject().find('.') + 1);
    const std::string option = field == "minSize" ? "--sp-min-size" : field == "k" ? "--sp-k"
                               : field == "sigma" ? "--sp-sigma" : field == "connectivity" ? "--sp-connectivity"
                                                                                           : e.subject();
    throw Error(option, e.problem());
  }
}

// Where eval.json goes: OUT/eval.json for a folder (default PRED), or the old `--out FILE.json`
// (deprecated). The folder is checked before anything is computed.
std::filesystem::path evalReportPath(const EvalOptions& o, const std::string& folderDefault) {
  const std::string out = o.out.empty() ? folderDefault : o.out;
  if (deprecatedFileOut(out, "eval vegetation", "eval.json")) {
    const std::filesystem::path file(out);
    if (std::filesystem::exists(file) && !o.rerun.overwrite)
      throw Error(out, "exists; give --overwrite to replace it");
    return file;
  }
  prepareOutputFolder(out, o.rerun, "eval vegetation", "eval.json", /*exclusive=*/false);
  return std::filesystem::path(out) / "eval.json";
}

// Writes eval.json unless nothing was evaluated (a failed run never replaces a good report), and
// stops with Interrupted when the run was interrupted.
void writeEvalReport(nlohmann::json report, const std::filesystem::path& path, std::size_t evaluated) {
  if (evaluated == 0 && !report.value("interrupted", false)) return;
  report["outputs"].push_back(path.filename().string());
  io::writeJsonAtomic(path, report);
  if (report.value("interrupted", false))
    throw Interrupted(std::to_string(report["items"].size()) + " item(s) evaluated before the interrupt; " +
                      path.string() + " is marked interrupted");
}

// The method `sylva detect` recorded in PRED/report.json ("multicam", "fusion", ...): a sim: dataset
// holds both MultiCam and camera + lidar frames, and the predictions say which were detected.
bool predictionsOfMethod(const std::filesystem::path& pred, const std::string& method) {
  const std::filesystem::path report = pred / "report.json";
  if (!std::filesystem::is_regular_file(report)) return false;
  try {
    const nlohmann::json j = io::readJsonFile(report);
    return j.contains("parameters") && j["parameters"].value("method", "") == method;
  } catch (const Error&) {
    return false;
  }
}

void runPredEval(const EvalOptions& o, eval::Protocol protocol, Context& ctx) {
  if (o.spreading.given())
    throw Error(o.spreading.paramsOpt->count() ? "--params" : "--set", "only applies with --methods spreading");
  if (std::filesystem::is_regular_file(o.pred))
    throw Error(o.pred, "--pred takes the folder holding <id>_mask.png (the --out of sylva detect), not a file");
  if (!std::filesystem::is_directory(o.pred))
    throw Error(o.pred, "prediction folder not found (--pred takes the --out folder of sylva detect)");
  std::size_t itemCount = 0;
  std::filesystem::path out;
  EvalOutcome res;
  if (o.dataset.rfind("sim:", 0) == 0 && predictionsOfMethod(o.pred, "multicam")) {
    // MultiCam frames of the simulator: masks are scored in the MultiCam colour image.
    if (protocol != eval::Protocol::Pixel) throw Error("--protocol", "sim: datasets are scored per pixel only");
    const io::FrameDataset fds = io::openFrameDataset(o.dataset);
    out = evalReportPath(o, o.pred);
    res = evaluateMultiCamPredictions(fds, o.pred, ctx, out.parent_path());
    itemCount = multiCamItems(fds).size();
  } else if (isCameraLidarSpec(o.dataset)) {
    // Camera + lidar frames (detect --method fusion): scored inside <id>_known.png.
    if (protocol != eval::Protocol::Pixel) throw Error("--protocol", "camera + lidar frames are scored per pixel");
    return evaluateFramePredictions(o.dataset, o.pred, evalReportPath(o, o.pred), ctx);
  } else {
    const io::Dataset ds = io::openDataset(o.dataset);
    out = evalReportPath(o, o.pred);
    res = evaluatePredictions(ds, o.pred, ctx, protocol, o.superpixels, out.parent_path());
    itemCount = ds.items.size();
  }
  writeEvalReport(res.json, out, res.report.items().size());
  std::printf("%s", res.report.formatTable(!o.summaryOnly).c_str());
  if (protocol == eval::Protocol::Superpixel)
    std::printf("(counts are superpixels)\n");
  std::printf("sylva eval: %zu of %zu item(s) evaluated", res.report.items().size(), itemCount);
  if (res.failed) std::printf(" (%zu failed)", res.failed);
  if (res.report.items().empty())
    std::printf(", nothing written\n");
  else
    std::printf(", written to %s\n", out.string().c_str());
  std::fflush(stdout);
}

void runMethodsEval(const EvalOptions& o, eval::Protocol protocol, Context& ctx) {
  if (o.out.empty()) throw Error("--out", "required with --methods (the folder of eval.json)");
  // The specs as typed, for the report and to tell a bad spec from a bad parameter.
  std::vector<std::string> specs;
  for (std::size_t pos = 0; pos <= o.methods.size();) {
    const std::size_t comma = std::min(o.methods.find(',', pos), o.methods.size());
    specs.push_back(o.methods.substr(pos, comma - pos));
    pos = comma + 1;
  }
  vegetation::DetectorConfig config;
  config.indexParams = o.indexParams;
  const bool hasSpreading = std::any_of(specs.begin(), specs.end(), [](const std::string& spec) {
    const std::string s = toLowerAscii(spec);
    return s == "spreading" || s.rfind("spreading@", 0) == 0;
  });
  if (o.spreading.given() && !hasSpreading)
    throw Error(o.spreading.paramsOpt->count() ? "--params" : "--set", "only applies when --methods has spreading");
  if (hasSpreading) config.spreading = spreadingParams(o.spreading);
  std::vector<std::unique_ptr<vegetation::Detector>> detectors;
  try {
    detectors = vegetation::makeDetectors(o.methods, config);
  } catch (const Error& e) {
    if (e.subject() == "methods") throw Error("--methods", e.problem());
    if (std::find(specs.begin(), specs.end(), e.subject()) != specs.end())
      throw Error("--methods", "'" + e.subject() + "': " + e.problem());
    rethrowNamingOption(e);
  }
  const io::Dataset ds = io::openDataset(o.dataset);
  const std::filesystem::path out = evalReportPath(o, o.out);
  MethodsRun run;
  run.outDir = out.parent_path();
  run.dataset = &ds;
  for (const auto& d : detectors) run.detectors.push_back(d.get());
  run.specs = std::move(specs);
  run.protocol = protocol;
  run.superpixels = o.superpixels;
  const MethodsOutcome res = evaluateMethods(run, ctx);
  std::size_t scored = 0;
  for (const eval::MethodReport& m : res.methods) scored += m.report.items().size();
  writeEvalReport(res.json, out, scored);
  std::printf("%s", res.table.c_str());
  std::printf("sylva eval: %zu method(s) on %zu item(s) of %s, protocol %s", detectors.size(), ds.items.size(),
              ds.spec.c_str(), std::string(eval::protocolName(protocol)).c_str());
  if (res.failed) std::printf(" (%zu failure(s))", res.failed);
  std::printf(", written to %s\n", out.string().c_str());
  std::fflush(stdout);
}

void runEval(const EvalOptions& o, Context& ctx) {
  const eval::Protocol protocol = protocolOf(o);
  if (protocol == eval::Protocol::Superpixel) validateSuperpixels(o.superpixels);
  if (o.methods.empty() == o.pred.empty())
    throw Error(o.methods.empty() ? "--pred" : "--methods",
                o.methods.empty() ? "give --pred DIR (saved masks) or --methods SPEC,SPEC,... (run them)"
                                  : "--methods and --pred exclude each other");
  if (!o.methods.empty())
    runMethodsEval(o, protocol, ctx);
  else
    runPredEval(o, protocol, ctx);
}

}  // namespace

void registerEvalCommand(CLI::App& app, Context& ctx) {
  CLI::App* evalCmd = app.add_subcommand("eval", "Evaluate predictions against ground truth");
  evalCmd->require_subcommand(1);
  evalCmd->footer(
      "Examples (after the first example of sylva detect --help and of sylva classify --help):\n"
      "  sylva eval vegetation --dataset cwfid:../shared/data/cwfid --pred OUT-ndvi\n"
      "  sylva eval cloud --dataset oakland:../shared/data/oakland --grouping structure --pred OUT-m3 --out eval-m3\n"
      "Run 'sylva eval vegetation --help' or 'sylva eval cloud --help' for their options.");
  CLI::App* veg = evalCmd->add_subcommand(
      "vegetation", "Score vegetation masks against truth (pixel IoU, precision, recall, F1, accuracy, TNR), "
                    "or run several methods side by side and print the Table 6.1 confusion per lighting group");
  auto opts = std::make_shared<EvalOptions>();
  veg->add_option("--dataset", opts->dataset, "Dataset spec with truth: cwfid:DIR, csv:FILE, synthetic:DIR; frames sim:DIR, rellis:DIR "
                  "(masks of detect --method fusion, scored inside <id>_known.png; of --method multicam, scored in the "
                  "MultiCam colour image)")
      ->required();
  veg->add_option("-p,--pred", opts->pred, "Folder holding <id>_mask.png for every item (sylva detect's --out)");
  veg->add_option("--methods", opts->methods,
                  "Comma-separated method specs to run and compare: " + vegetation::detectorSpecSummary());
  veg->add_option("--protocol", opts->protocol,
                  "pixel or superpixel (§6.5: majority label per Felzenszwalb-Huttenlocher superpixel); "
                  "default superpixel with --methods, pixel with --pred");
  veg->add_option("-o,--out", opts->out,
                  "Folder of eval.json (default PRED; required with --methods); an old-style FILE.json is a "
                  "deprecated alias");
  addRerunOptions(*veg, opts->rerun, false);
  veg->add_flag("--summary-only", opts->summaryOnly, "With --pred: print only the group / mean / pooled rows");
  addIndexParamOptions(*veg, opts->indexParams);
  addSpreadingOptions(*veg, opts->spreading);
  const char* sp = "Superpixels of the superpixel protocol";
  segmentation::ImageParams& seg = opts->superpixels.segmentation;
  veg->add_option("--sp-sigma", seg.sigma, "Gaussian pre-smoothing, pixels")->capture_default_str()->group(sp);
  veg->add_option("--sp-k", seg.k, "F&H k (larger = larger superpixels), 8-bit colour units x pixels")
      ->capture_default_str()
      ->group(sp);
  veg->add_option("--sp-min-size", seg.minSize, "Minimum superpixel size, pixels")->capture_default_str()->group(sp);
  veg->add_option("--sp-connectivity", seg.connectivity, "4 or 8")->capture_default_str()->group(sp);
  veg->footer(
      "With --pred: eval.json = {\"metrics\": {\"pooled\", \"mean\", \"per_item\", \"per_group\"}, \"count\", ...};\n"
      "pooled = metrics of the summed confusion; mean = average of per-item metrics (undefined = null).\n"
      "With --methods: eval.json = {\"protocol\", \"methods\": [{\"spec\", \"name\", \"parameters\", \"metrics\",\n"
      "...}], \"table\": {\"groups\", \"methods\": [{\"name\", \"cells\": {GROUP: {tpr, fnr, fpr, tnr, ...}}}]}}\n"
      "and the table is printed: per method a Pos row (truth vegetation: % predicted Pos, Neg) and a Neg\n"
      "row, per lighting group of the manifest (good, under-exposure, over-exposure, shining, shadow), then\n"
      "all. Superpixel protocol: a superpixel is vegetation when more than half of its pixels are; truth\n"
      "ties (exactly half) are excluded, prediction ties count as not vegetation (docs/methods.md).\n"
      "A missing or unreadable prediction / image is an item error: one 'sylva: error: <file>: <problem>'\n"
      "line, the item is skipped, exit code 2 (1 and no eval.json when nothing could be evaluated). A\n"
      "bad method spec is one error line, exit 64, no output. An eval.json already in OUT is kept\n"
      "unless --overwrite is given.\n\n"
      "Examples (after `sylva demo --out demo-out` and the first example of sylva detect vegetation --help):\n"
      "  sylva eval vegetation --dataset cwfid:../shared/data/cwfid --pred OUT\n"
      "  sylva eval vegetation --dataset synthetic:demo-out/sun/scenes --pred demo-out/sun/ndvi --summary-only \\\n"
      "      --out eval-ndvi\n"
      "  sylva eval vegetation --dataset synthetic:demo-out/sun/scenes \\\n"
      "      --methods index:ndvi,index:mndvi,index:vinorm,spreading --protocol superpixel --out methods");
  veg->callback([opts, &ctx] { runEval(*opts, ctx); });
}

}  // namespace sylva::cli
