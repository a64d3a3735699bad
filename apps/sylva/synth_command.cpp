// sylva synth: write physically-based synthetic multispectral scenes with ground truth.
// `sylva synth --out DIR ...` writes synth v1's 2D scenes (as before); `sylva synth scene ...`
// (synth_scene_command.cpp) renders the 3D simulator.
#include <cstdio>
#include <memory>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "run_report.hpp"
#include "synth_run.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/synth/scene_writer.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;

std::vector<io::DatasetItem> generateDataset(const SynthRequest& req, Context& ctx) {
  if (req.count < 1) throw Error("--count", "must be at least 1, got " + std::to_string(req.count));
  try {
    req.base.validate();
  } catch (const Error& e) {
    rethrowNamingOption(e);
  }
  std::vector<io::DatasetItem> items;
  Progress progress(req.lightings.size() * static_cast<std::size_t>(req.count), ctx, "scenes");
  for (synth::Lighting lighting : req.lightings) {
    for (int k = 1; k <= req.count && !interruptRequested(); ++k) {
      synth::SceneParams p = req.base;
      p.lighting = lighting;
      p.seed = req.base.seed + static_cast<std::uint64_t>(k - 1);
      char number[16];
      std::snprintf(number, sizeof number, "%03d", k);
      const std::string id = std::string(synth::lightingName(lighting)) + "_" + number;
      const synth::Scene scene = synth::generateScene(p, req.spectraDir);
      items.push_back(synth::writeScene(scene, req.outDir, id));
      progress.step(id);
    }
  }
  io::writeManifest(req.outDir / "manifest.csv", items);
  return items;
}

namespace {

struct SynthOptions {
  std::string out;
  int count = 1;
  std::string lighting = "good";
  bool activeNir = false;
  std::uint64_t seed = 1;
  std::string size = "640x480";
  int bitDepth = 8;
  std::string spectra;
  RerunOptions rerun;
};

std::vector<synth::Lighting> parseLightings(const std::string& text) {
  if (text == "all") return synth::allLightings();
  const auto l = synth::parseLighting(text);
  if (!l) {
    std::string known;
    for (synth::Lighting k : synth::allLightings()) known += std::string(synth::lightingName(k)) + ", ";
    throw Error("--lighting", "unknown lighting '" + text + "' (known: " + known + "all)");
  }
  return {*l};
}

void runSynth(const SynthOptions& o, Context& ctx) {
  if (o.out.empty())
    throw Error("--out", "is required (or `sylva synth scene` for the 3D simulator)");
  SynthRequest req;
  req.outDir = o.out;
  req.count = o.count;
  req.lightings = parseLightings(o.lighting);
  const cv::Size size = parseSize(o.size, "--size");
  req.base.width = size.width;
  req.base.height = size.height;
  req.base.seed = o.seed;
  req.base.activeNir = o.activeNir;
  req.base.bitDepth = o.bitDepth;
  if (!o.spectra.empty()) {
    if (!fs::is_directory(o.spectra)) throw Error(o.spectra, "spectra folder not found");
    req.spectraDir = o.spectra;
  }
  prepareOutputFolder(req.outDir, o.rerun, "synth");
  RunReport report("synth", req.outDir);
  report.parameters() = {{"count", o.count},       {"lighting", o.lighting}, {"active_nir", o.activeNir},
                         {"seed", o.seed},         {"size", o.size},         {"bit_depth", o.bitDepth},
                         {"spectra", o.spectra.empty() ? "baked" : o.spectra}};
  report.setPlanned(req.lightings.size() * static_cast<std::size_t>(req.count));
  const auto items = generateDataset(req, ctx);
  for (const io::DatasetItem& item : items) {
    std::vector<std::pair<std::string, fs::path>> outputs;
    for (std::size_t i = 0; i < item.files.size(); ++i) outputs.emplace_back("band_file_" + std::to_string(i), item.files[i]);
    if (!item.truth.empty()) outputs.emplace_back("truth", item.truth);
    report.addItem(item.id, {{"group", item.group}, {"layout", item.layout}}, outputs);
  }
  report.addFilesUnder(req.outDir);
  if (interruptRequested()) report.markInterrupted();
  report.write();
  if (report.interrupted())
    throw Interrupted(std::to_string(items.size()) + " scene(s) written before the interrupt; manifest.csv lists "
                      "them and report.json is marked interrupted");
  std::printf("sylva synth: %zu scene(s) in %s; use it as --dataset synthetic:%s\n", items.size(),
              o.out.c_str(), o.out.c_str());
  std::fflush(stdout);
}

}  // namespace

void registerSynthCommand(CLI::App& app, Context& ctx) {
  CLI::App* cmd = app.add_subcommand(
      "synth", "Generate synthetic multispectral scenes (R, G, B, NIR) with ground truth; 'synth scene': 3D simulator");
  auto opts = std::make_shared<SynthOptions>();
  // Required unless the `scene` subcommand is used (checked in runSynth).
  cmd->add_option("-o,--out", opts->out, "Output folder, new or empty (becomes the dataset synthetic:DIR)");
  addRerunOptions(*cmd, opts->rerun, false);
  cmd->add_option("--count", opts->count, "Scenes per lighting group")->capture_default_str();
  cmd->add_option("--lighting", opts->lighting,
                  "Lighting group of Table 6.1: good, under-exposure, over-exposure, shining, shadow, or all")
      ->capture_default_str();
  cmd->add_flag("--active-nir", opts->activeNir,
                "Add the camera's active 870 nm NIR source (irradiance falls off as 1/d^2)");
  cmd->add_option("--seed", opts->seed, "Random seed (scene k of a group uses seed + k - 1)")
      ->capture_default_str();
  cmd->add_option("--size", opts->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--bit-depth", opts->bitDepth, "Bits per sample of the written planes")
      ->check(CLI::IsMember({8, 16}))
      ->capture_default_str();
  cmd->add_option("--spectra", opts->spectra,
                  "Folder of measured spectra (e.g. ../shared/data/spectra); default: the baked table");
  cmd->footer(
      "Writes, per scene, the band files, the class-label and vegetation truth images, and\n"
      "DIR/manifest.csv (id, layout, files, truth, truth_encoding, group). Ids are <lighting>_<k>.\n"
      "The same seed gives bit-identical scenes.\n"
      "'sylva synth scene --help': the 3D simulator (camera, lidar, wind motion).\n\n"
      "Examples:\n"
      "  sylva synth --out scenes --lighting all --count 2 --size 320x240 --active-nir\n"
      "  sylva synth --out scenes16 --bit-depth 16 --size 320x240 --seed 7\n"
      "  sylva synth --out measured --spectra ../shared/data/spectra --lighting shadow --size 320x240\n"
      "  sylva detect vegetation --dataset synthetic:scenes --index mndvi --threshold otsu --out OUT-scenes\n"
      "  sylva synth scene --preset corn-field --sensors camera --frames 2 --size 320x240 --out corn");
  registerSynthSceneCommand(*cmd, ctx);
  cmd->require_subcommand(0, 1);
  CLI::App* scene = cmd->get_subcommand("scene");
  cmd->callback([opts, scene, &ctx] {
    if (scene->parsed()) return;  // `sylva synth scene ...` ran its own callback
    runSynth(*opts, ctx);
  });
}

}  // namespace sylva::cli
