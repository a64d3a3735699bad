// sylva features color|texture: write the colour or texture feature maps of one image as viewable
// PNGs (plus float TIFFs) and a report.json.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/core/band.hpp"
#include "sylva/core/error.hpp"
#include "sylva/features/color.hpp"
#include "sylva/features/texture.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
namespace {

struct FeatureOptions {
  std::vector<std::string> inputs;
  std::string layout = "rgb";
  std::string out;
  // colour
  double kappa = features::HsvHistogramParams{}.kappa;
  // texture
  std::string band;  // empty: mean of the visible bands
  std::string method = "ch6";
  double t0 = features::UnstructuredTextureParams{}.t0;
  double omega0 = features::GaborBankParams{}.omega0;
  std::string regions = "superpixels";  // or "blocks"
  int cell = 16;
  int levels = -1;  // analysis scale: -1 = features::textureLevels(image size)
  bool literalKernel = false;
  RerunOptions rerun;
};

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

MultispectralImage readInput(const FeatureOptions& o) {
  std::vector<fs::path> files(o.inputs.begin(), o.inputs.end());
  return io::readImage(canonicalLayout(o.layout), files);
}

// The report of a features run: what was read and, per map, its statistics and range.
RunReport featureReport(const FeatureOptions& o, const std::string& what, const MultispectralImage& img) {
  RunReport report("features " + what, o.out);
  report.parameters() = {{"inputs", {{"files", o.inputs}, {"layout", o.layout}}}};
  report.extra()["size"] = {{"width", img.cols()}, {"height", img.rows()}};
  report.setPlanned(1);
  return report;
}

// Writes every file all-or-nothing and the report last, so a report means a complete run.
void writeOutputs(const FeatureOptions& o, const std::vector<std::pair<std::string, cv::Mat>>& files,
                  RunReport& report) {
  throwIfInterrupted();
  const fs::path out(o.out);
  std::vector<std::pair<fs::path, cv::Mat>> images;
  std::vector<std::pair<std::string, fs::path>> outputs;
  for (const auto& [name, mat] : files) {
    images.emplace_back(out / name, mat);
    outputs.emplace_back(fs::path(name).stem().string() + (fs::path(name).extension() == ".tiff" ? "_tiff" : ""),
                         out / name);
  }
  writeAllOrNothing(images);
  report.addItem(inputId(o.inputs.front()), {{"files", o.inputs}}, outputs);
  report.write();
  for (const auto& [name, mat] : files) std::printf("%s\n", (out / name).string().c_str());
  std::fflush(stdout);
}

// HSV float image (H in degrees, S and V in [0, 1]) -> 8-bit BGR.
cv::Mat hsvToBgr8(const cv::Mat& hsv) {
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  bgr.convertTo(bgr, CV_8UC3, 255.0);
  return bgr;
}

// The bin-centre colour of each HSV bin (dark pixels black): what the histogram "sees".
cv::Mat quantisedHsvView(const cv::Mat& bins, const features::HsvHistogramParams& p) {
  cv::Mat hsv(bins.size(), CV_32FC3);
  for (int y = 0; y < bins.rows; ++y) {
    const auto* b = bins.ptr<std::uint16_t>(y);
    auto* o = hsv.ptr<cv::Vec3f>(y);
    for (int x = 0; x < bins.cols; ++x) {
      const int v = b[x] % p.valBins, s = (b[x] / p.valBins) % p.satBins,
                h = b[x] / (p.valBins * p.satBins);
      o[x] = b[x] == 0 ? cv::Vec3f(0, 0, 0)
                       : cv::Vec3f(static_cast<float>((h + 0.5) * 360.0 / p.hueBins),
                                   static_cast<float>((s + 0.5) / p.satBins),
                                   static_cast<float>((v + 0.5) / p.valBins));
    }
  }
  return hsvToBgr8(hsv);
}

void runColor(const FeatureOptions& o) {
  features::HsvHistogramParams hp;
  hp.kappa = o.kappa;
  try {
    hp.validate();
  } catch (const Error& e) {
    throw Error("--kappa", e.problem());
  }
  prepareOutputFolder(o.out, o.rerun, "features color");
  const MultispectralImage img = readInput(o);
  if (!img.has(Band::Red) || !img.has(Band::Green) || !img.has(Band::Blue))
    throw Error(o.inputs.front(), "features color needs red, green and blue; layout '" + o.layout +
                                      "' gives no green or blue (use an RGB image: --layout rgb, rgb+nir or rgbn)");
  const auto start = std::chrono::steady_clock::now();
  const features::OpponentImage opp = features::opponentSpreading(img);
  const double oppMs = msSince(start);
  const auto hstart = std::chrono::steady_clock::now();
  const cv::Mat bins = features::hsvBins(img, hp);
  const std::vector<float> hist = features::hsvHistogram(img, hp);
  const double hsvMs = msSince(hstart);

  const double r1 = 1.0 / std::sqrt(2.0), r2 = 2.0 / std::sqrt(6.0);
  cv::Mat tiff;
  cv::merge(std::vector<cv::Mat>{opp.o1, opp.o2, opp.o3}, tiff);
  std::vector<std::pair<std::string, cv::Mat>> files = {
      {"opponent_o1.png", colourMap(opp.o1, -r1, r1)},
      {"opponent_o2.png", colourMap(opp.o2, -r2, r2)},
      {"opponent_o3.png", colourMap(opp.o3, 0.0, std::sqrt(3.0))},
      {"opponent.tiff", tiff},
      {"hsv_quantised.png", quantisedHsvView(bins, hp)}};
  RunReport run = featureReport(o, "color", img);
  run.parameters()["kappa"] = hp.kappa;
  nlohmann::json& report = run.extra();
  report["opponent"] = {{"equation", "6.2"},
                        {"o1", finiteStatistics(opp.o1)},
                        {"o2", finiteStatistics(opp.o2)},
                        {"o3", finiteStatistics(opp.o3)},
                        {"png_ranges", {{"o1", {-r1, r1}}, {"o2", {-r2, r2}}, {"o3", {0.0, std::sqrt(3.0)}}}}};
  report["hsv"] = {{"hue_bins", hp.hueBins}, {"sat_bins", hp.satBins}, {"val_bins", hp.valBins},
                   {"kappa", hp.kappa}, {"histogram", hist}};
  run.addStage("opponent", oppMs);
  run.addStage("hsv", hsvMs);
  writeOutputs(o, files, run);
}

// Orientation θ as a hue (0..180° -> full hue circle), brightness from the texture intensity.
cv::Mat orientationView(const cv::Mat& dominant, const cv::Mat& intensity, int n, double hi) {
  cv::Mat hsv(dominant.size(), CV_32FC3);
  for (int y = 0; y < dominant.rows; ++y) {
    const unsigned char* d = dominant.ptr<unsigned char>(y);
    const float* in = intensity.ptr<float>(y);
    auto* o = hsv.ptr<cv::Vec3f>(y);
    for (int x = 0; x < dominant.cols; ++x)
      o[x] = cv::Vec3f(360.0f * d[x] / static_cast<float>(n), 1.0f,
                       hi > 0 ? std::min(1.0f, static_cast<float>(in[x] / hi)) : 0.0f);
  }
  return hsvToBgr8(hsv);
}

void runTexture(const FeatureOptions& o) {
  features::GaborBankParams bank;
  bank.omega0 = o.omega0;
  bank.zeroMean = !o.literalKernel;
  if (o.method == "ch5") bank.orientations = 18;
  try {
    bank.validate();
  } catch (const Error& e) {
    throw Error("--omega0", e.problem());
  }
  if (o.cell < 1) throw Error("--cell", "must be >= 1");
  if (!(o.t0 >= 0)) throw Error("--t0", "must be >= 0");
  const MultispectralImage img = readInput(o);
  cv::Mat gray;
  if (o.band.empty()) {
    gray = features::textureGray(img);
  } else {
    const std::optional<Band> b = parseBand(o.band);
    if (!b) throw Error("--band", "unknown band '" + o.band + "' (known: red, green, blue, nir)");
    if (!img.has(*b)) throw Error("--band", "the image has no " + std::string(bandName(*b)) + " band");
    gray = features::textureGray(img, *b);
  }
  if (o.levels < -1 || o.levels > 4) throw Error("--levels", "must be -1 (auto) or 0..4");
  if (o.regions != "superpixels" && o.regions != "blocks")
    throw Error("--regions", "unknown regions '" + o.regions + "' (known: superpixels, blocks)");
  if (o.method != "ch6" && o.method != "ch5") throw Error("--method", "unknown method '" + o.method + "' (known: ch6, ch5)");
  prepareOutputFolder(o.out, o.rerun, "features texture");
  // Regions R_s of eq. 6.15: FH superpixels of the full-size image (the text's choice), or blocks.
  // The texture itself is analysed `levels` pyramid levels down (texture.hpp: the bank and T0 are
  // set for 640x480-class frames); regions keep their ids, so T_R is per full-size region.
  Segmentation fullRegions;
  if (o.regions == "superpixels") {
    fullRegions = segmentation::segmentImage(img, img.bands(), segmentation::ImageParams{});
  } else if (o.regions == "blocks") {
    fullRegions = features::blockSegmentation(img.size(), o.cell);
  } else {
    throw Error("--regions", "unknown regions '" + o.regions + "' (known: superpixels, blocks)");
  }
  const int levels = o.levels >= 0 ? o.levels : features::textureLevels(img.size());
  for (int l = 0; l < levels; ++l) cv::pyrDown(gray, gray);
  const Segmentation regions = features::reduceRegions(fullRegions, levels);
  RunReport run = featureReport(o, "texture", img);
  run.parameters().update({{"band", o.band}, {"method", o.method}, {"t0", o.t0}, {"omega0", o.omega0},
                           {"regions", o.regions}, {"cell", o.cell}, {"levels", o.levels},
                           {"literal_kernel", o.literalKernel}});
  nlohmann::json& report = run.extra();
  report["gabor"] = {{"kernel_size", bank.kernelSize}, {"lambda", bank.lambda},
                     {"psi_degrees", bank.psiDegrees}, {"omega0", bank.omega0},
                     {"scales", bank.scales}, {"orientations", bank.orientations},
                     {"zero_mean", bank.zeroMean}};
  report["grey"] = o.band.empty() ? "mean of visible bands" : o.band;
  report["regions"] = o.regions == "blocks"
                          ? nlohmann::json{{"kind", "blocks"}, {"cell", o.cell}, {"count", regions.count}}
                          : nlohmann::json{{"kind", "fh_superpixels"}, {"params", "segmentation::ImageParams defaults"},
                                           {"count", regions.count}};
  report["analysis_levels"] = levels;
  std::vector<std::pair<std::string, cv::Mat>> files;
  const auto start = std::chrono::steady_clock::now();
  if (o.method == "ch6") {
    features::UnstructuredTextureParams p;
    p.bank = bank;
    p.t0 = o.t0;
    const auto t = features::UnstructuredTextureEstimator(p).compute(gray, regions);
    run.addStage("texture", msSince(start));
    const double iHi = finitePercentile(t.gabor.intensity, 0.99);
    // T_R painted on the full-size regions, so confidence.png lines up with the input image.
    cv::Mat confidenceFull(fullRegions.labels.size(), CV_32FC1);
    for (int y = 0; y < confidenceFull.rows; ++y) {
      const int* l = fullRegions.labels.ptr<int>(y);
      float* c = confidenceFull.ptr<float>(y);
      for (int x = 0; x < confidenceFull.cols; ++x)
        c[x] = l[x] < 0 ? std::numeric_limits<float>::quiet_NaN() : t.confidence[static_cast<std::size_t>(l[x])];
    }
    files = {{"intensity.png", colourMap(t.gabor.intensity, 0.0, iHi)},
             {"orientation.png", orientationView(t.gabor.dominant, t.gabor.intensity, bank.orientations, iHi)},
             {"turbulence.png", colourMap(t.turbulence, 0.0, 2.0 * p.t0)},
             {"confidence.png", colourMap(confidenceFull, 0.0, 1.0)},
             {"turbulence.tiff", t.turbulence},
             {"confidence.tiff", confidenceFull}};
    std::size_t high = 0;
    double sum = 0;
    for (float c : t.confidence) {
      sum += c;
      high += c >= 0.5f;
    }
    report["texture"] = {{"method", "ch6 (eqs. 6.5-6.15)"},
                         {"t0", p.t0},
                         {"intensity", finiteStatistics(t.gabor.intensity)},
                         {"turbulence", finiteStatistics(t.turbulence)},
                         {"mean_confidence", regions.count ? sum / regions.count : 0.0},
                         {"regions_confidence_ge_0_5", high},
                         {"png_ranges", {{"intensity", {0.0, iHi}}, {"turbulence", {0.0, 2.0 * p.t0}}, {"confidence", {0.0, 1.0}}}}};
  } else if (o.method == "ch5") {
    features::UnstructuredPercentageParams p;
    p.bank = bank;
    const auto t = features::UnstructuredPercentageEstimator(p).compute(gray, regions);
    run.addStage("percentage", msSince(start));
    const double iHi = finitePercentile(t.gabor.intensity, 0.99);
    files = {{"intensity.png", colourMap(t.gabor.intensity, 0.0, iHi)},
             {"orientation.png", orientationView(t.gabor.dominant, t.gabor.intensity, bank.orientations, iHi)},
             {"unstructured.png", t.unstructured},
             {"utexf.png", colourMap(t.uTexf, 0.0, iHi)},
             {"utexf.tiff", t.uTexf}};
    std::size_t smooth = 0;
    for (unsigned char s : t.smooth) smooth += s;
    report["texture"] = {{"method", "ch5 (§5.4, 18 orientations)"},
                         {"min_mean_energy", p.minMeanEnergy},
                         {"smooth_regions", smooth},
                         {"percentage", t.percentage},
                         {"png_ranges", {{"intensity", {0.0, iHi}}, {"utexf", {0.0, iHi}}}}};
  } else {
    throw Error("--method", "unknown method '" + o.method + "' (known: ch6, ch5)");
  }
  writeOutputs(o, files, run);
}

void addCommonOptions(CLI::App& cmd, FeatureOptions& o) {
  cmd.add_option("-i,--input", o.inputs, "The image's file(s), in the layout's slot order")->required();
  cmd.add_option("--layout", o.layout, "Band layout: " + knownLayouts())->capture_default_str();
  cmd.add_option("-o,--out", o.out, "Output folder (new or empty; see --overwrite)")->required();
  addRerunOptions(cmd, o.rerun, false);
}

}  // namespace

void registerFeaturesCommand(CLI::App& app, Context& /*ctx*/) {
  CLI::App* cmd = app.add_subcommand("features", "Write colour or texture feature maps of one image");
  cmd->require_subcommand(1);
  cmd->footer(
      "Examples:\n"
      "  sylva features texture --input ../shared/data/cwfid/images/002_image.png --layout cwfid --band nir --out tex\n"
      "Run 'sylva features color --help' or 'sylva features texture --help' for their options.");
  auto opts = std::make_shared<FeatureOptions>();

  CLI::App* color = cmd->add_subcommand(
      "color", "Opponent colour (eq. 6.2) channels and the 20:4:3 HSV histogram (§4.4)");
  addCommonOptions(*color, *opts);
  color->add_option("--kappa", opts->kappa, "Lower Value threshold κ of §4.4, V in [0, 1]")
      ->capture_default_str();
  color->footer(
      "Writes OUT/opponent_o1.png, opponent_o2.png, opponent_o3.png (viridis), opponent.tiff\n"
      "(float32 O1,O2,O3), hsv_quantised.png (bin-centre colours) and report.json (histogram).\n"
      "Needs red, green and blue.\n\n"
      "Example (after `sylva demo --out demo-out`):\n"
      "  sylva features color --input demo-out/sun/scenes/good_001_rgb.png --layout rgb --out feat");
  color->callback([opts] { runColor(*opts); });

  CLI::App* texture = cmd->add_subcommand(
      "texture", "Gabor texture intensity, turbulence T_d and unstructured confidence T_R (§6.3.2)");
  addCommonOptions(*texture, *opts);
  texture->add_option("--band", opts->band, "Grey image from this band (default: mean of visible bands)");
  texture->add_option("--method", opts->method, "ch6 (T_d, T_R) or ch5 (18 orientations, uTexf)")
      ->capture_default_str();
  texture->add_option("--t0", opts->t0, "Turbulence threshold T0 of eq. 6.15 (grey in [0, 1])")
      ->capture_default_str();
  texture->add_option("--omega0", opts->omega0, "Base frequency ω0, cycles/pixel (scales 2kω0)")
      ->capture_default_str();
  texture->add_option("--regions", opts->regions,
                      "Regions R_s of T_R: superpixels (FH, default parameters, all bands) or blocks")
      ->capture_default_str();
  texture->add_option("--cell", opts->cell, "Block size in pixels for --regions blocks")
      ->capture_default_str();
  texture->add_option("--levels", opts->levels,
                      "Pyramid levels the texture is analysed at; -1 = auto (1 per doubling over 640 px)")
      ->capture_default_str();
  texture->add_flag("--literal-kernel", opts->literalKernel,
                    "Use eq. 6.5 exactly (not DC-free); see docs/methods.md");
  texture->footer(
      "Writes OUT/intensity.png, orientation.png, turbulence.png, confidence.png (ch6) or\n"
      "unstructured.png, utexf.png (ch5), float TIFFs of the maps and report.json. Maps are at the\n"
      "analysis scale (full size for 640-px frames, half size for 1296-px CWFID frames).\n\n"
      "Examples (the second after `sylva demo --out demo-out`):\n"
      "  sylva features texture --input ../shared/data/cwfid/images/002_image.png --layout cwfid "
      "--band nir --out tex\n"
      "  sylva features texture --input demo-out/sun/scenes/good_001_rgb.png --method ch5 --out tex5");
  texture->callback([opts] { runTexture(*opts); });
}

}  // namespace sylva::cli
