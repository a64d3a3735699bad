// sylva index: compute vegetation index maps of one image.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/io/band_layout.hpp"
#include "vegetation_run.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
namespace {

struct IndexOptions {
  std::vector<std::string> inputs;
  std::string layout;
  std::string indices = "ndvi";
  std::string out;
  spectral::IndexParams params;
  RerunOptions rerun;
};

void runIndex(const IndexOptions& o, Context& ctx) {
  const auto kinds = parseIndexList(o.indices, "--index");
  try {
    o.params.validate();
  } catch (const Error& e) {
    rethrowNamingOption(e);
  }
  const std::string layout = canonicalLayout(o.layout);
  const std::vector<io::DatasetItem> items = itemsFromInputs(o.inputs, layout);
  if (items.size() != 1)
    throw Error("--input", "sylva index takes the file(s) of one image; use sylva detect for batches");
  const io::DatasetItem& item = items.front();
  const fs::path out(o.out);
  prepareOutputFolder(out, o.rerun, "index");
  const std::string stem = item.id;

  RunReport report("index", out);
  report.parameters() = {{"inputs", {{"files", o.inputs}, {"layout", layout}}},
                         {"indices", nlohmann::json::array()},
                         {"index_params", indexParamsJson(o.params)}};
  for (spectral::IndexKind kind : kinds) report.parameters()["indices"].push_back(spectral::indexName(kind));
  report.setPlanned(1);
  nlohmann::json maps = nlohmann::json::array();
  try {
    const MultispectralImage image = io::readImage(layout, item.files);
    report.extra()["size"] = {{"width", image.cols()}, {"height", image.rows()}};
    report.extra()["source_max"] = image.sourceMax();
    std::vector<std::pair<fs::path, cv::Mat>> files;
    std::vector<std::pair<std::string, fs::path>> outputs;
    for (spectral::IndexKind kind : kinds) {
      const auto start = std::chrono::steady_clock::now();
      const cv::Mat index = spectral::computeIndex(kind, image, o.params);
      const double ms = millisecondsSince(start);
      report.addStage(std::string(spectral::indexName(kind)), ms);
      const auto [lo, hi] = displayRange(index);
      const std::string name(spectral::indexName(kind));
      const fs::path tiff = out / (stem + "_" + name + ".tiff");
      const fs::path png = out / (stem + "_" + name + ".png");
      files.emplace_back(tiff, index);
      files.emplace_back(png, withColourBar(colourMap(index, lo, hi), lo, hi, name));
      outputs.emplace_back(name, tiff);
      outputs.emplace_back(name + "_view", png);
      nlohmann::json j = {{"index", name},   {"tiff", report.relative(tiff)}, {"png", report.relative(png)},
                          {"milliseconds", ms}, {"png_range", {lo, hi}}, {"vegetation_above", spectral::vegetationAbove(kind)}};
      j.update(finiteStatistics(index));
      maps.push_back(std::move(j));
    }
    throwIfInterrupted();
    writeAllOrNothing(files);
    report.addItem(item.id, {{"files", o.inputs}}, outputs);
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    reportItemError(ctx, item.files, e);
    ctx.exitCode = kExitFailure;
    return;
  }
  report.extra()["maps"] = maps;
  report.write();
  for (const auto& m : maps) std::printf("%s\n", (out / m["tiff"].get<std::string>()).string().c_str());
  std::fflush(stdout);
}

}  // namespace

void registerIndexCommand(CLI::App& app, Context& ctx) {
  CLI::App* cmd = app.add_subcommand("index", "Compute vegetation index maps (float32 TIFF + colour PNG)");
  auto opts = std::make_shared<IndexOptions>();
  cmd->add_option("-i,--input", opts->inputs, "The image's file(s), in the layout's slot order")->required();
  cmd->add_option("--layout", opts->layout, "Band layout (case-insensitive): " + knownLayouts())->required();
  cmd->add_option("--index", opts->indices, "Index name(s), comma-separated: " + knownIndices())
      ->capture_default_str();
  cmd->add_option("-o,--out", opts->out, "Output folder (new or empty; see --overwrite)")->required();
  addIndexParamOptions(*cmd, opts->params);
  addRerunOptions(*cmd, opts->rerun, false);
  cmd->footer(
      "Writes OUT/<id>_<index>.tiff (float32, NaN where the index is undefined), a viewable\n"
      "OUT/<id>_<index>.png (viridis colour map over the 1st-99th percentile, NaN black, colour bar\n"
      "below) and OUT/report.json; <id> is the first input's file name without extension and without\n"
      "a _image/_rgb/_nir suffix (the dataset id).\n\n"
      "Examples (after `sylva demo --out demo-out`):\n"
      "  sylva index --input ../shared/data/cwfid/images/002_image.png --layout cwfid --index ndvi,mndvi --out idx\n"
      "  sylva index --input demo-out/sun/scenes/good_001_rgb.png --input demo-out/sun/scenes/good_001_nir.png \\\n"
      "      --layout rgb+nir --index savi --savi-l 0.25 --out idx-savi\n"
      "  sylva index --input demo-out/sun/scenes/good_001_rgb.png --layout rgb --index exg,vari --out idx-rgb");
  cmd->callback([opts, &ctx] { runIndex(*opts, ctx); });
}

}  // namespace sylva::cli
