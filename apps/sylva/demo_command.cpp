// sylva demo: the built-in end-to-end run. Renders one synthetic scene per lighting group of
// Table 6.1 twice — under sun and sky only, and with the camera's active 870 nm NIR source — from
// the baked spectra (no external data needed), runs the spreading detector of ch. 6 with the
// parameter file learned on synthetic scenes beside the index detector with NDVI and with MNDVI,
// evaluates every run against the scenes' truth, summarises IoU per lighting group and writes one
// HTML page of it all (sylva report).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "cli_util.hpp"
#include "html_report.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "run_report.hpp"
#include "synth_run.hpp"
#include "sylva/io/atomic_write.hpp"
#include "vegetation_run.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct DemoMethod {
  std::string name;   // output sub-folder and JSON key
  std::string label;  // column header of the summary
  vegetation::IndexDetectorParams params;
  // Shipped spreading parameter set per light ("synthetic", "synthetic_led"); empty = index method.
  std::string spreadingSun, spreadingLed;
};

// NDVI >= 0.3 is `sylva detect`'s default (the CWFID baseline); MNDVI >= 0.956 is eta_low of §6.4,
// the dissertation's MNDVI threshold on 8-bit digital numbers. Both are used as published, not
// tuned to the synthetic scenes.
std::vector<DemoMethod> demoMethods() {
  vegetation::IndexDetectorParams ndvi;
  ndvi.index = spectral::IndexKind::Ndvi;
  ndvi.mode = vegetation::ThresholdMode::Fixed;
  ndvi.threshold = 0.3;
  vegetation::IndexDetectorParams mndvi = ndvi;
  mndvi.index = spectral::IndexKind::Mndvi;
  mndvi.threshold = 0.956;
  // The spreading detector with the parameter files learned on synthetic scenes of other seeds
  // (data/params/spreading_synthetic*.json; the LED file for the active-NIR scenes).
  return {{"ndvi", "NDVI>=0.3", ndvi, "", ""},
          {"mndvi", "MNDVI>=0.956", mndvi, "", ""},
          {"spreading", "spreading", ndvi, "synthetic", "synthetic_led"}};
}

struct DemoLight {
  std::string name;   // folder and JSON key
  std::string label;  // column suffix
  bool activeNir;
};
const std::vector<DemoLight> kLights = {{"sun", "sun", false}, {"led", "+LED", true}};

std::string iouCell(double v) {
  char buf[16];
  if (!std::isfinite(v)) return "-";
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string padTo(std::string s, std::size_t w) {
  if (s.size() < w) s.insert(0, w - s.size(), ' ');
  return s;
}

struct DemoOptions {
  std::string out;
  std::uint64_t seed = 1;
  std::string size = "640x480";
  RerunOptions rerun;
};

struct DemoColumn {
  std::string label;
  eval::VegetationReport report;
};

void runDemo(const DemoOptions& o, Context& ctx) {
  const fs::path out(o.out);
  const cv::Size size = parseSize(o.size, "--size");
  const std::vector<DemoMethod> methods = demoMethods();
  prepareOutputFolder(out, o.rerun, "demo");
  RunReport report("demo", out);
  report.parameters() = {{"width", size.width}, {"height", size.height}, {"bit_depth", 8},
                         {"seed", o.seed},      {"spectra", "baked"}};
  report.setPlanned(kLights.size() * methods.size());

  std::vector<DemoColumn> columns;
  json runs = json::object(), scenes = json::object();
  std::size_t sceneCount = 0;
  // Labelled stages: 2 renders + 2 x 2 detect + eval runs.
  const std::size_t stageCount = kLights.size() * (1 + methods.size());
  std::size_t stage = 0;
  const auto nextStage = [&](const std::string& what) {
    ++stage;
    ctx.progressLabel = "demo [" + std::to_string(stage) + "/" + std::to_string(stageCount) + "] " + what;
    if (!ctx.quiet) std::fprintf(stderr, "%s\n", ctx.progressLabel.c_str());
  };
  try {
  for (const DemoLight& light : kLights) {
    SynthRequest req;
    req.outDir = out / light.name / "scenes";
    req.count = 1;
    req.lightings = synth::allLightings();
    req.base.width = size.width;
    req.base.height = size.height;
    req.base.seed = o.seed;
    req.base.activeNir = light.activeNir;
    req.base.bitDepth = 8;
    nextStage("render " + light.name + " scenes");
    const auto t0 = std::chrono::steady_clock::now();
    generateDataset(req, ctx);
    throwIfInterrupted();  // the scenes done are listed in their manifest
    report.addStage("render", millisecondsSince(t0));
    const io::Dataset dataset = io::openDataset("synthetic:" + req.outDir.string());
    sceneCount += dataset.items.size();
    scenes[light.name] = {{"dataset", dataset.spec}, {"count", dataset.items.size()}, {"active_nir", light.activeNir}};

    for (const DemoMethod& m : methods) {
      const std::string key = light.name + "/" + m.name;
      nextStage("detect + eval " + key);
      const auto t1 = std::chrono::steady_clock::now();
      DetectRun run;
      run.items = dataset.items;
      run.params = m.params;
      std::unique_ptr<vegetation::Detector> spreading;
      const std::string spreadingSet = light.activeNir ? m.spreadingLed : m.spreadingSun;
      if (!spreadingSet.empty()) {
        spreading = vegetation::makeDetector("spreading@params=" + resolveParamsFile(spreadingSet).string());
        run.detector = spreading.get();
      }
      run.outDir = out / light.name / m.name;
      run.inputs = {{"dataset", dataset.spec}};
      runIndexDetection(run, ctx);
      EvalOutcome ev = evaluatePredictions(dataset, run.outDir, ctx, eval::Protocol::Pixel, {}, run.outDir);
      ev.json["outputs"].push_back("eval.json");
      io::writeJsonAtomic(run.outDir / "eval.json", ev.json);
      report.addStage("detect_eval", millisecondsSince(t1));
      runs[key] = {{"label", m.label + " " + light.label},
                   {"active_nir", light.activeNir},
                   {"dataset", dataset.spec},
                   {"parameters", spreading ? spreading->parameters() : paramsJson(m.params)},
                   {"outputs", report.relative(run.outDir)},
                   {"metrics", ev.json["metrics"]}};
      report.addItem(key, {{"label", m.label + " " + light.label}, {"metrics", ev.json["metrics"]}});
      columns.push_back({m.label + " " + light.label, std::move(ev.report)});
    }
  }
  } catch (const Interrupted&) {
    ctx.progressLabel.clear();
    report.markInterrupted();
    report.addFilesUnder(out);
    report.write();
    throw Interrupted(std::to_string(report.written()) + " of " + std::to_string(stageCount - kLights.size()) +
                      " run(s) done; " + (out / "report.json").string() + " is marked interrupted");
  }
  ctx.progressLabel.clear();

  // eval.json: the primary run (NDVI >= 0.3 under sun) at the top, in the eval.json shape, and
  // every run under "runs".
  RunReport evalReport("demo", out);
  evalReport.parameters() = report.parameters();
  evalReport.extra()["primary"] = kLights.front().name + "/" + methods.front().name;
  evalReport.extra().update(columns.front().report.toJson());
  evalReport.extra()["runs"] = runs;
  evalReport.write("eval.json");

  // The human summary: what was made, then IoU per run and lighting group.
  std::string s = "sylva demo: " + std::to_string(sceneCount) + " synthetic scenes (" +
                  std::to_string(size.width) + "x" + std::to_string(size.height) +
                  ", 8-bit R,G,B,NIR, baked spectra, seed " + std::to_string(o.seed) +
                  "): one per lighting group of Table 6.1, under sun + sky (" + (out / "sun/scenes").string() +
                  ") and again with the active 870 nm NIR source (" + (out / "led/scenes").string() + ")\n";
  s += "detectors: vegetation index >= fixed threshold (NDVI 0.3, MNDVI 0.956 = eta_low of §6.4) and the "
       "spreading detector of ch. 6 (data/params/spreading_synthetic.json, _led for the LED scenes)\n\n";
  s += "IoU (vegetation, truth includes dry plants) per lighting group\n";
  const std::size_t w0 = 16, w = 19;
  std::string header = "group";
  header.resize(w0, ' ');
  for (const DemoColumn& c : columns) header += padTo(c.label, w);
  const std::string rule(header.size(), '-');
  s += header + "\n" + rule + "\n";
  auto row = [&](std::string name, auto value) {
    name.resize(w0, ' ');
    for (const DemoColumn& c : columns) name += padTo(iouCell(value(c.report)), w);
    s += name + "\n";
  };
  for (synth::Lighting l : synth::allLightings()) {
    const std::string g(synth::lightingName(l));
    row(g, [&](const eval::VegetationReport& r) { return r.group(g).mean().iou; });
  }
  s += rule + "\n";
  row("mean", [](const eval::VegetationReport& r) { return r.mean().iou; });
  row("pooled", [](const eval::VegetationReport& r) { return r.pooled().iou(); });
  s += "\nper run (" + out.string() + "/{sun,led}/{ndvi,mndvi,spreading}/): <id>_mask.png, <id>_score.tiff, "
       "<id>_overlay.png, report.json, eval.json\nall metrics: " + (out / "eval.json").string() +
       "\nwhy MNDVI and the LED do not help here: docs/methods.md, \"synth v1\", claim test\n";

  // One page of every run (tables, overlays, timings): sylva report over the run folders.
  std::vector<ReportRun> pages;
  for (const DemoLight& light : kLights)
    for (const DemoMethod& m : methods) pages.push_back(readReportRun(out / light.name / m.name));
  HtmlReportOptions pageOptions;
  pageOptions.maxPicturesPerRun = 2;
  const fs::path html = out / "report.html";
  io::writeFileAtomic(html, buildHtmlReport(pages, pageOptions).html);
  s += "\nopen " + fs::absolute(html).string() + "  (every run on one page: tables, overlays, timings)\n";
  io::writeFileAtomic(out / "summary.txt", s);

  report.extra()["scenes"] = scenes;
  report.extra()["runs"] = runs;
  report.addFilesUnder(out);
  report.write();

  std::printf("%s", s.c_str());
  std::fflush(stdout);
}

}  // namespace

void registerDemoCommand(CLI::App& app, Context& ctx) {
  CLI::App* cmd = app.add_subcommand(
      "demo", "End-to-end demo on built-in synthetic scenes: generate, detect, evaluate, summarise");
  auto opts = std::make_shared<DemoOptions>();
  cmd->add_option("-o,--out", opts->out, "Output folder (new or empty; see --overwrite)")->required();
  addRerunOptions(*cmd, opts->rerun, false);
  cmd->add_option("--seed", opts->seed, "Random seed of the scenes")->capture_default_str();
  cmd->add_option("--size", opts->size, "Scene size WIDTHxHEIGHT")->capture_default_str();
  cmd->footer(
      "Needs no external data. Writes, for LIGHT in sun (sun + sky) and led (plus the active NIR\n"
      "source): DIR/LIGHT/scenes/ (one scene per lighting group, manifest.csv: the dataset\n"
      "synthetic:DIR/LIGHT/scenes), DIR/LIGHT/ndvi/ (NDVI >= 0.3), DIR/LIGHT/mndvi/ (MNDVI >= 0.956) and\n"
      "DIR/LIGHT/spreading/ (the spreading detector, data/params/spreading_synthetic[_led].json),\n"
      "each with <id>_mask.png, <id>_score.tiff, <id>_overlay.png, report.json and eval.json;\n"
      "DIR/eval.json (metrics of sun/ndvi at the top, every run under \"runs\"), DIR/report.html (every\n"
      "run on one page, as sylva report makes it), DIR/report.json and DIR/summary.txt, which is also printed.\n\n"
      "Examples:\n"
      "  sylva demo --out demo-out\n"
      "  sylva demo --out demo-7 --seed 7 --size 320x240");
  cmd->callback([opts, &ctx] { runDemo(*opts, ctx); });
}

}  // namespace sylva::cli
