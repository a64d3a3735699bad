// sylva relight: re-light the images of a real dataset into the lighting groups of Table 6.1
// (under-exposure, over-exposure, shadow, shining; synth/relight.hpp) and write one dataset per
// effect, with the truth masks copied unchanged, plus one manifest over all effects whose group
// column makes `sylva eval vegetation --methods ...` print a per-group table.
//
// Output (all or nothing: built in a hidden sibling folder, renamed to --out at the end):
//   OUT/<group>/<id>_<slot>.png     bands in the canonical layout for the image's bands
//                                   (red+nir, rgb+nir, rgb or nir; 16-bit sources stay 16-bit)
//   OUT/<group>/<id>_truth.<ext>    the item's truth file, byte for byte (same truth_encoding)
//   OUT/<group>/manifest.csv        that effect's dataset (ids as in the input)
//   OUT/manifest.csv                every effect, ids <group>_<id>
//   OUT/relight.json                input, seed, effects, parameters, per-band umbra gains
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/synth/relight.hpp"
#include "sylva/version.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using synth::RelightEffect;

namespace {

struct RelightOptions {
  std::string dataset;
  std::string effects = "under,over,shadow,shining";
  std::vector<std::string> strengths;
  std::uint64_t seed = 1;
  std::string out;
  std::string transfer = "auto";
  int limit = 0;
  RerunOptions rerun;  // --overwrite only: the output is one unit, written whole or not at all
};

std::string knownEffects() {
  std::string known;
  for (RelightEffect e : synth::allRelightEffects()) known += std::string(synth::relightEffectName(e)) + ", ";
  return known + "all";
}

std::vector<RelightEffect> parseEffects(const std::string& text) {
  std::vector<RelightEffect> effects;
  std::size_t from = 0;
  while (from <= text.size()) {
    const std::size_t comma = text.find(',', from);
    const std::string name = text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    if (name == "all") {
      for (RelightEffect e : synth::allRelightEffects())
        if (std::find(effects.begin(), effects.end(), e) == effects.end()) effects.push_back(e);
    } else {
      const auto e = synth::parseRelightEffect(name);
      if (!e) throw Error("--effects", "unknown effect '" + name + "' (known: " + knownEffects() + ")");
      if (std::find(effects.begin(), effects.end(), *e) != effects.end())
        throw Error("--effects", "effect '" + name + "' is listed twice");
      effects.push_back(*e);
    }
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return effects;
}

// "under=0.2" (repeatable, or comma-separated) -> params with that strength.
void applyStrengths(const std::vector<std::string>& specs, const std::vector<RelightEffect>& effects,
                    synth::RelightParams& params) {
  for (const std::string& spec : specs) {
    const std::size_t eq = spec.find('=');
    if (eq == std::string::npos)
      throw Error("--strength", "expected EFFECT=VALUE (e.g. under=0.2), got '" + spec + "'");
    const std::string name = spec.substr(0, eq);
    const auto e = synth::parseRelightEffect(name);
    if (!e || *e == RelightEffect::Good)
      throw Error("--strength", "unknown effect '" + name + "' (known: under, over, shadow, shining)");
    if (std::find(effects.begin(), effects.end(), *e) == effects.end())
      throw Error("--strength", "effect '" + name + "' is not in --effects");
    params.setStrength(*e, parseNumber(spec.substr(eq + 1), "--strength"));
    try {
      params.validate();
    } catch (const Error& err) {
      throw Error("--strength", name + " (" + std::string(synth::RelightParams::strengthField(*e)) +
                                    "): " + err.problem());
    }
  }
}

synth::TransferCurve transferFor(const std::string& option, const MultispectralImage& image) {
  if (option == "linear") return synth::TransferCurve::Linear;
  if (option == "srgb") return synth::TransferCurve::Srgb;
  // auto: multispectral (NIR) cameras are machine-vision cameras storing linear values; RGB-only
  // images come from consumer cameras storing sRGB.
  return image.has(Band::Nir) ? synth::TransferCurve::Linear : synth::TransferCurve::Srgb;
}

// The built-in layout that stores exactly the image's bands.
const io::BandLayout& canonicalLayout(const MultispectralImage& image) {
  const bool r = image.has(Band::Red), g = image.has(Band::Green), b = image.has(Band::Blue),
             n = image.has(Band::Nir);
  if (r && g && b) return io::findLayout(n ? "rgb+nir" : "rgb");
  if (r && n && !g && !b) return io::findLayout("red+nir");
  if (n && !r && !g && !b) return io::findLayout("nir");
  std::string bands;
  for (Band band : image.bands()) bands += (bands.empty() ? "" : "+") + std::string(bandName(band));
  throw Error("relight", "no layout stores exactly the bands " + bands);
}

// Writes the image's bands as the layout's files; returns their paths.
std::vector<fs::path> writeBands(const MultispectralImage& image, const io::BandLayout& layout, const fs::path& dir,
                                 const std::string& id) {
  const bool isFloat = image.sourceMax() != 255.0 && image.sourceMax() != 65535.0;
  const int depth = isFloat ? CV_32F : image.sourceMax() > 255.0 ? CV_16U : CV_8U;
  std::vector<fs::path> files;
  for (std::size_t slot = 0; slot < layout.slots.size(); ++slot) {
    std::vector<cv::Mat> channels(static_cast<std::size_t>(layout.slotChannels[slot]));
    for (const auto& [band, source] : layout.sources)
      if (static_cast<std::size_t>(source.slot) == slot)
        image.band(band).convertTo(channels[static_cast<std::size_t>(source.channel)], depth);
    cv::Mat merged;
    cv::merge(channels, merged);
    const fs::path file = dir / (id + "_" + layout.slots[slot] + (isFloat ? ".tif" : ".png"));
    io::writeImageAtomic(file, merged);
    files.push_back(file);
  }
  return files;
}

// Per item and effect: the same for any item order, --limit or thread count.
std::uint64_t itemSeed(std::uint64_t seed, const std::string& id, RelightEffect effect) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a of the id
  for (unsigned char c : id) h = (h ^ c) * 1099511628211ull;
  return synth::splitmix64(synth::splitmix64(seed) ^ h ^ (static_cast<std::uint64_t>(effect) + 1) * 0x9E3779B97F4A7C15ull);
}

// --out may be written when it is absent or empty, and replaced (as a whole: a relight output is
// one unit) only when it is an earlier relight output and --overwrite says so (docs/cli.md "Reruns").
void checkReplaceable(const fs::path& out, bool overwrite) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) throw Error(out.string(), "exists and is not a folder");
  if (fs::is_empty(out, ec)) return;
  if (!fs::exists(out / "relight.json", ec))
    throw Error(out.string(), "folder exists and is not a sylva relight output (no relight.json); "
                              "choose another --out or remove it");
  if (!overwrite)
    throw Error(out.string(), "holds an earlier sylva relight output; give --overwrite to replace it, or "
                              "choose another --out");
}

nlohmann::json paramsJson(const synth::RelightParams& p) {
  return {{"fullWellElectrons", p.fullWellElectrons}, {"readNoiseElectrons", p.readNoiseElectrons},
          {"whiteLevel", p.whiteLevel},               {"underGain", p.underGain},
          {"overGain", p.overGain},                   {"shadowDepth", p.shadowDepth},
          {"shadowCoverage", p.shadowCoverage},       {"shadowSize", p.shadowSize},
          {"penumbra", p.penumbra},                   {"shadowVegetationLight", p.shadowVegetationLight},
          {"sunBoost", p.sunBoost},                   {"sunPatchCoverage", p.sunPatchCoverage},
          {"sunPatchSize", p.sunPatchSize},           {"glintCoverage", p.glintCoverage},
          {"glintSize", p.glintSize},                 {"glintStrength", p.glintStrength}};
}

struct Written {
  std::map<RelightEffect, std::vector<io::DatasetItem>> perEffect;
  std::vector<io::DatasetItem> all;
  std::size_t skipped = 0;
  std::vector<std::string> doneIds;
  std::vector<std::pair<std::string, std::string>> failed;  // (id, error line)
};

Written relightItems(const io::Dataset& ds, std::size_t count, const std::vector<RelightEffect>& effects,
                     const synth::RelightParams& base, const RelightOptions& o, const fs::path& tmp, Context& ctx) {
  Written w;
  Progress progress(count, ctx, "images");
  for (std::size_t i = 0; i < count; ++i) {
    const io::DatasetItem& item = ds.items[i];
    // Roll back on an interrupt: the caller removes the temporary folder, nothing reaches --out.
    throwIfInterrupted("stopped after " + std::to_string(i) + " of " + std::to_string(count) +
                       " image(s); nothing was written (relight writes its output only when complete)");
    try {
      const MultispectralImage image = io::loadItemImage(item);
      if (!item.truth.empty()) io::loadItemTruth(item, image.size());  // readable and the right size
      const io::BandLayout& layout = canonicalLayout(image);
      synth::RelightParams params = base;
      params.transfer = transferFor(o.transfer, image);
      std::vector<std::pair<RelightEffect, io::DatasetItem>> made;
      for (RelightEffect e : effects) {
        const std::string group(synth::lightingName(synth::relightLighting(e)));
        const fs::path dir = tmp / group;
        const synth::RelightResult r = synth::relight(image, e, params, itemSeed(o.seed, item.id, e));
        io::DatasetItem out;
        out.id = item.id;
        out.layout = layout.name;
        out.files = writeBands(r.image, layout, dir, item.id);
        if (!item.truth.empty()) {
          out.truth = dir / (item.id + "_truth" + item.truth.extension().string());
          fs::copy_file(item.truth, out.truth, fs::copy_options::overwrite_existing);
          out.truthEncoding = item.truthEncoding;
        }
        out.group = group;
        made.emplace_back(e, std::move(out));
      }
      for (auto& [e, out] : made) {
        io::DatasetItem combined = out;
        combined.id = out.group + "_" + out.id;
        w.all.push_back(std::move(combined));
        w.perEffect[e].push_back(std::move(out));
      }
      w.doneIds.push_back(item.id);
    } catch (const std::exception& e) {
      w.failed.emplace_back(item.id, reportItemError(ctx, item.files, e));
      ++w.skipped;
    }
    progress.step(item.id);
  }
  return w;
}

void runRelight(const RelightOptions& o, Context& ctx) {
  if (o.transfer != "auto" && o.transfer != "linear" && o.transfer != "srgb")
    throw Error("--transfer", "unknown transfer curve '" + o.transfer + "' (known: auto, linear, srgb)");
  if (o.limit < 0) throw Error("--limit", "must be 0 (all items) or positive, got " + std::to_string(o.limit));
  const std::vector<RelightEffect> effects = parseEffects(o.effects);
  synth::RelightParams params;
  applyStrengths(o.strengths, effects, params);
  const fs::path out = fs::path(o.out).lexically_normal();
  if (out.empty() || out.filename().empty() || out.filename() == "." || out.filename() == "..")
    throw Error("--out", "needs a folder name, got '" + o.out + "'");
  checkReplaceable(out, o.rerun.overwrite);
  const io::Dataset ds = io::openDataset(o.dataset);
  const std::size_t count =
      o.limit > 0 ? std::min(ds.items.size(), static_cast<std::size_t>(o.limit)) : ds.items.size();

  const fs::path parent = fs::absolute(out).parent_path();
  fs::create_directories(parent);
  const fs::path tmp = parent / ("." + out.filename().string() + ".relight-tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  try {
    fs::create_directories(tmp);
    const Written w = relightItems(ds, count, effects, params, o, tmp, ctx);
    if (w.all.empty()) throw Error(ds.spec, "no item could be re-lit");
    for (const auto& [e, items] : w.perEffect)
      io::writeManifest(tmp / std::string(synth::lightingName(synth::relightLighting(e))) / "manifest.csv", items);
    io::writeManifest(tmp / "manifest.csv", w.all);

    nlohmann::json report;
    report["version"] = kVersion;
    report["dataset"] = ds.spec;
    report["items"] = count - w.skipped;
    report["skipped"] = w.skipped;
    report["seed"] = o.seed;
    report["transfer"] = o.transfer;
    report["parameters"] = paramsJson(params);
    const auto umbra = synth::shadowTransmission(params);
    for (Band b : kAllBands) report["shadowUmbraGain"][std::string(bandName(b))] = umbra[static_cast<int>(b)];
    for (RelightEffect e : effects) {
      nlohmann::json one = {{"effect", synth::relightEffectName(e)},
                            {"group", synth::lightingName(synth::relightLighting(e))}};
      if (e != RelightEffect::Good)
        one[std::string(synth::RelightParams::strengthField(e))] = params.strength(e);
      report["effects"].push_back(one);
    }
    io::writeJsonAtomic(tmp / "relight.json", report);

    // The shared run report (docs/report.schema.json), paths relative to the folder it ends up in.
    RunReport run("relight", tmp);
    run.parameters() = {{"dataset", ds.spec},   {"effects", o.effects}, {"seed", o.seed},
                        {"transfer", o.transfer}, {"limit", o.limit},   {"relight", paramsJson(params)}};
    run.setPlanned(count);
    for (const std::string& id : w.doneIds) run.addItem(id, nlohmann::json::object());
    for (const auto& [id, error] : w.failed) run.addFailedItem(id, error);
    run.addFilesUnder(tmp);
    run.write();
    finishBatch(ctx, run);

    // Everything is written: swap it in.
    fs::remove_all(out);
    fs::rename(tmp, out);
    std::printf("sylva relight: %zu image(s) x %zu effect(s) in %s; evaluate all groups with "
                "--dataset csv:%s/manifest.csv, one with csv:%s/<group>/manifest.csv\n",
                count - w.skipped, effects.size(), o.out.c_str(), o.out.c_str(), o.out.c_str());
    std::fflush(stdout);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace

void registerRelightCommand(CLI::App& app, Context& ctx) {
  CLI::App* cmd = app.add_subcommand(
      "relight", "Re-light real images into under-/over-exposure, shadow and shining datasets with their truth");
  auto opts = std::make_shared<RelightOptions>();
  cmd->add_option("--dataset", opts->dataset, "Dataset spec: cwfid:DIR, csv:FILE, synthetic:DIR")->required();
  cmd->add_option("--effects", opts->effects, "Comma-separated effects: " + knownEffects())->capture_default_str();
  cmd->add_option("--strength", opts->strengths,
                  "EFFECT=VALUE, repeatable or comma-separated: under=gain in (0,1) [0.25], over=gain in (1,64] "
                  "[2.5], shadow=blocked share of the direct sun in (0,1] [0.9], shining=extra suns in sun "
                  "patches in (0,16] [1]")
      ->delimiter(',');
  cmd->add_option("--seed", opts->seed, "Random seed (shapes and noise per item derive from it and the item id)")
      ->capture_default_str();
  cmd->add_option("--out", opts->out, "Output folder (an earlier relight output there is replaced only with --overwrite)")->required();
  cmd->add_option("--transfer", opts->transfer,
                  "Transfer curve of the input files: linear, srgb, or auto (linear when the image has NIR, "
                  "srgb for RGB-only)")
      ->capture_default_str();
  cmd->add_option("--limit", opts->limit, "Re-light only the first N items (by id); 0 = all")->capture_default_str();
  addRerunOptions(*cmd, opts->rerun, /*canResume=*/false);
  cmd->footer(
      "Writes OUT/<group>/ (band files, truth copied byte for byte, manifest.csv) per effect, where\n"
      "group is the lighting group of Table 6.1 (good, under-exposure, over-exposure, shadow, shining),\n"
      "OUT/manifest.csv over all effects (ids <group>_<id>), OUT/relight.json (the effect models'\n"
      "parameters) and OUT/report.json (the shared run report). Everything is built in a hidden\n"
      "sibling folder and renamed into place at the end; an interrupt removes it (exit 130). The same seed gives\n"
      "bit-identical output. Effect models and parameters: docs/methods.md, \"sylva relight\".\n"
      "A bad item is one 'sylva: error:' line and is skipped (exit 2); a bad option or dataset is one\n"
      "line, exit 1, and nothing is written.\n\n"
      "Examples:\n"
      "  sylva relight --dataset cwfid:../shared/data/cwfid --effects under,over,shadow,shining --seed 1 --out relit\n"
      "  sylva relight --dataset cwfid:../shared/data/cwfid --effects all --strength under=0.2,over=3 --limit 4 "
      "--out relit-small\n"
      "  sylva eval vegetation --dataset csv:relit/manifest.csv --methods index:ndvi@0.3 --out relit");
  cmd->callback([opts, &ctx] { runRelight(*opts, ctx); });
}

}  // namespace sylva::cli
