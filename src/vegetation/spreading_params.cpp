// SpreadingParams' parameter table (core/param_table.hpp): validation, `--set spreading.key=value`
// overrides, JSON (de)serialisation, help and docs all come from it, so a new field is added in
// one place. Contract: include/sylva/vegetation/spreading_detector.hpp.
#include <cmath>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::vegetation {
namespace {

// Spreading uses only the MNDVI fields of the index parameters.
const ParamTable<spectral::IndexParams>& mndviTable() {
  static const ParamTable<spectral::IndexParams> t = spectral::IndexParams::table().only({"mndviEpsilon", "mndviFullScale"});
  return t;
}

const ParamTable<ShadowCompensationParams>& shadowTable() {
  using S = ShadowCompensationParams;
  static const ParamTable<S> t =
      ParamTable<S>()
          .real("block", &S::block, Bounds{0.0, 1.0, true, false}, "block side of the local statistics, share of the width")
          .real("soilQuantile", &S::soilQuantile, Bounds{0.0, 1.0, true, true}, "quantile of ln(N/R) read as a block's soil line")
          .real("shadowLevel", &S::shadowLevel, Bounds{0.0, 1.0, true, true}, "relative brightness at which a block is full shadow");
  return t;
}

Bounds openClosedUnit() { return {0.0, 1.0, true, false}; }    // (0, 1]
Bounds closedOpenUnit() { return {0.0, 1.0, false, true}; }    // [0, 1)

std::string stripSpreadingPrefix(std::string_view key) {
  constexpr std::string_view prefix = "spreading.";
  if (key.substr(0, prefix.size()) == prefix) key.remove_prefix(prefix.size());
  return std::string(key);
}

}  // namespace

const ParamTable<SpreadingParams>& SpreadingParams::table() {
  using P = SpreadingParams;
  using spectral::IndexKind;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("tauUp", &P::tauUp, Bounds::between(-1, 1), "NDVI seed threshold tau_up (§6.4)")
          .real("etaUp", &P::etaUp, Bounds::between(-1, 1), "MNDVI seed threshold eta_up (§6.4)")
          .real("tauLow", &P::tauLow, Bounds::between(-1, 1), "NDVI lower bound of step 5 (<= tauUp)")
          .real("etaLow", &P::etaLow, Bounds::between(-1, 1), "MNDVI lower bound of step 5 (<= etaUp)")
          .choice("seedSource", &P::seedSource,
                  {{"auto", SeedSource::Auto}, {"ndvi+mndvi", SeedSource::NdviMndvi}, {"rgb", SeedSource::RgbIndex}},
                  "seeds from NDVI + MNDVI or an RGB index (auto: by the bands present)")
          .flag("useMndvi", &P::useMndvi, "false: NDVI only in the seed and step-5 tests")
          .nested("indexParams", &P::indexParams, mndviTable())
          .flag("exposureNormalise", &P::exposureNormalise, "scale each frame to exposureReference first")
          .real("exposureReference", &P::exposureReference, openClosedUnit(),
                "median band mean a frame is scaled to (normalised)")
          .real("clipLevel", &P::clipLevel, openClosedUnit(), "a sample >= this share of full scale is clipped")
          .real("clipMass", &P::clipMass, openClosedUnit(),
                "a band is clipped at its maximum code when this share of the pixels hold it (1 = off)")
          .real("clipSearchFloor", &P::clipSearchFloor, openClosedUnit(),
                "lowest maximum code (share of full scale) read as a saturation level")
          .flag("boundFollowVision", &P::boundFollowVision,
                "NIR-clipped pixels with an NDVI bound above the soil's follow the vision step")
          .flag("shadowCompensate", &P::shadowCompensate, "red + nir: local shadow compensation of NDVI / MNDVI")
          .nested("shadow", &P::shadow, shadowTable())
          .flag("clippedFollowVision", &P::clippedFollowVision, "clipped pixels join when their node is in VbS")
          .choice("rgbIndex", &P::rgbIndex,
                  {{"exg", IndexKind::ExG}, {"exgr", IndexKind::ExGR}, {"vari", IndexKind::Vari}, {"gli", IndexKind::Gli}},
                  "RGB-only mode: the seed index (higher = vegetation)")
          .choice("rgbThreshold", &P::rgbThreshold, {{"otsu", RgbThreshold::Otsu}, {"fixed", RgbThreshold::Fixed}},
                  "RGB-only mode: thresholds per image (Otsu) or rgbTauUp / rgbTauLow")
          .real("rgbTauUp", &P::rgbTauUp, Bounds::any(), "RGB-only fixed mode: seed threshold")
          .real("rgbTauLow", &P::rgbTauLow, Bounds::any(), "RGB-only fixed mode: lower bound of step 5 (<= rgbTauUp)")
          .flag("rgbColourIndex", &P::rgbColourIndex, "RGB-only mode: the learned colour index instead of rgbIndex")
          .nested("colourIndex", &P::colourIndex, ColourIndexWeights::table())
          .flag("regionMeanIndex", &P::regionMeanIndex, "RGB-only mode: each pixel takes its superpixel's mean index")
          .real("spreadScale", &P::spreadScale, Bounds::atLeast(0), "spreading scale c in good light (§6.4)")
          .real("spreadScaleHarsh", &P::spreadScaleHarsh, Bounds::atLeast(0), "c under strong shine or shadow (§6.4)")
          .flag("autoSpreadScale", &P::autoSpreadScale, "pick c per image by the lighting check")
          .real("saturatedLevel", &P::saturatedLevel, openClosedUnit(), "lighting check: a visible band this bright is saturated")
          .real("saturatedShare", &P::saturatedShare, Bounds::between(0, 1), "lighting check: Harsh above this share saturated")
          .real("darkLevel", &P::darkLevel, closedOpenUnit(), "lighting check: a visible mean this low is dark")
          .real("darkShare", &P::darkShare, Bounds::between(0, 1), "lighting check: Harsh above this share dark (1 = off)")
          .real("w1", &P::w1, Bounds::between(0, 1), "texture weight of eq. 6.17")
          .real("w2", &P::w2, Bounds::between(0, 1), "colour weight of eq. 6.17 (w1 + w2 = 1)")
          .real("colourScale", &P::colourScale, Bounds::atLeast(0), "multiplies the colour distance C_ij")
          .choice("colourSpace", &P::colourSpace,
                  {{"auto", ColourSpace::Auto}, {"opponent", ColourSpace::Opponent},
                   {"visible+nir", ColourSpace::VisibleAndNir}},
                  "planes of the colour term (auto: opponent with RGB)")
          .choice("textureSign", &P::textureSign, {{"absolute", TextureSign::Absolute}, {"signed", TextureSign::Signed}},
                  "T_ij = abs(T_R(i) - T_R(j)) or signed (eq. 6.16)")
          .choice("textureBand", &P::textureBand,
                  {{"auto", TextureBand::Auto}, {"visible", TextureBand::VisibleGrey}, {"nir", TextureBand::Nir}},
                  "grey image of the Gabor bank (auto: visible grey with RGB, else nir)")
          .nested("texture", &P::texture, features::UnstructuredTextureParams::table())
          .choice("spreadUnit", &P::spreadUnit, {{"superpixel", SpreadUnit::Superpixel}, {"pixel", SpreadUnit::Pixel}},
                  "nodes of the vision-based spreading graph")
          .integer("connectivity", &P::connectivity, Bounds::between(4, 8), "neighbours of the spreading graph: 4 or 8")
          .real("treeShare", &P::treeShare, Bounds::between(0, 1), "share of sVeg pixels that makes a superpixel a tree node")
          .real("tolerance", &P::tolerance, Bounds::between(0, 1), "step 7: stop when the added ratio is at most this")
          .integer("maxIterations", &P::maxIterations, Bounds::between(1, 1000), "step 7: most rounds")
          .nested("segmentation", &P::segmentation, segmentation::ImageParams::table())
          .rule("tauLow", [](const P& p) { return p.tauLow <= p.tauUp; }, "must be <= tauUp")
          .rule("etaLow", [](const P& p) { return p.etaLow <= p.etaUp; }, "must be <= etaUp")
          .rule("rgbTauLow", [](const P& p) { return p.rgbTauLow <= p.rgbTauUp; }, "must be <= rgbTauUp")
          .rule("w2", [](const P& p) { return std::abs(p.w1 + p.w2 - 1.0) <= 1e-9; },
                "w1 + w2 must be 1 (eq. 6.17 is a convex combination)")
          .rule("connectivity", [](const P& p) { return p.connectivity == 4 || p.connectivity == 8; }, "must be 4 or 8");
  return t;
}

void SpreadingParams::validate() const { table().validate(*this, "spreading"); }

void SpreadingParams::applyOverride(std::string_view key, std::string_view value) {
  table().set(*this, stripSpreadingPrefix(key), value, "spreading");
}

std::vector<std::string> SpreadingParams::overrideKeys() { return table().keys(); }

nlohmann::json toJson(const SpreadingParams& params) { return SpreadingParams::table().toFlatJson(params); }

SpreadingParams spreadingParamsFromJson(const nlohmann::json& j, const SpreadingParams& base) {
  const nlohmann::json& obj = j.is_object() && j.contains("spreading") ? j.at("spreading") : j;
  SpreadingParams p = base;
  SpreadingParams::table().readJson(p, obj, "spreading");
  p.validate();
  return p;
}

SpreadingParams loadSpreadingParams(const std::filesystem::path& path, const SpreadingParams& base) {
  std::ifstream f(path);
  if (!f) throw Error(path.string(), "cannot open the parameter file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path.string(), std::string("not valid JSON: ") + e.what());
  }
  try {
    return spreadingParamsFromJson(j, base);
  } catch (const Error& e) {
    throw Error(path.string(), e.what());
  }
}

}  // namespace sylva::vegetation
