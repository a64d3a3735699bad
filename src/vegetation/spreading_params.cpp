// SpreadingParams: validation, `--set spreading.key=value` overrides and JSON (de)serialisation.
// One table of fields serves all three, so a new field is added in one place.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <variant>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/spreading_detector.hpp"
#include "sylva/core/text.hpp"

namespace sylva::vegetation {
namespace {

template <class E>
struct EnumField {
  E* value;
  std::vector<std::pair<std::string, E>> names;
};

using Field = std::variant<double*, int*, bool*, EnumField<SeedSource>, EnumField<RgbThreshold>,
                           EnumField<ColourSpace>, EnumField<TextureSign>, EnumField<SpreadUnit>,
                           EnumField<TextureBand>, EnumField<spectral::IndexKind>, EnumField<features::GaborScaleLaw>>;

std::vector<std::pair<std::string, Field>> fields(SpreadingParams& p) {
  using spectral::IndexKind;
  return {
      {"tauUp", &p.tauUp},
      {"etaUp", &p.etaUp},
      {"tauLow", &p.tauLow},
      {"etaLow", &p.etaLow},
      {"seedSource", EnumField<SeedSource>{&p.seedSource,
                                           {{"auto", SeedSource::Auto},
                                            {"ndvi+mndvi", SeedSource::NdviMndvi},
                                            {"rgb", SeedSource::RgbIndex}}}},
      {"useMndvi", &p.useMndvi},
      {"indexParams.mndviEpsilon", &p.indexParams.mndviEpsilon},
      {"indexParams.mndviFullScale", &p.indexParams.mndviFullScale},
      {"exposureNormalise", &p.exposureNormalise},
      {"exposureReference", &p.exposureReference},
      {"clipLevel", &p.clipLevel},
      {"clippedFollowVision", &p.clippedFollowVision},
      {"rgbIndex", EnumField<IndexKind>{&p.rgbIndex,
                                        {{"exg", IndexKind::ExG},
                                         {"exgr", IndexKind::ExGR},
                                         {"vari", IndexKind::Vari},
                                         {"gli", IndexKind::Gli}}}},
      {"rgbThreshold", EnumField<RgbThreshold>{&p.rgbThreshold,
                                               {{"otsu", RgbThreshold::Otsu}, {"fixed", RgbThreshold::Fixed}}}},
      {"rgbTauUp", &p.rgbTauUp},
      {"rgbTauLow", &p.rgbTauLow},
      {"rgbColourIndex", &p.rgbColourIndex},
      {"colourIndex.r", &p.colourIndex.r},
      {"colourIndex.g", &p.colourIndex.g},
      {"colourIndex.brightness", &p.colourIndex.brightness},
      {"colourIndex.bias", &p.colourIndex.bias},
      {"regionMeanIndex", &p.regionMeanIndex},
      {"spreadScale", &p.spreadScale},
      {"spreadScaleHarsh", &p.spreadScaleHarsh},
      {"autoSpreadScale", &p.autoSpreadScale},
      {"saturatedLevel", &p.saturatedLevel},
      {"saturatedShare", &p.saturatedShare},
      {"darkLevel", &p.darkLevel},
      {"darkShare", &p.darkShare},
      {"w1", &p.w1},
      {"w2", &p.w2},
      {"colourScale", &p.colourScale},
      {"colourSpace", EnumField<ColourSpace>{&p.colourSpace,
                                             {{"auto", ColourSpace::Auto},
                                              {"opponent", ColourSpace::Opponent},
                                              {"visible+nir", ColourSpace::VisibleAndNir}}}},
      {"textureSign", EnumField<TextureSign>{&p.textureSign,
                                             {{"absolute", TextureSign::Absolute}, {"signed", TextureSign::Signed}}}},
      {"textureBand", EnumField<TextureBand>{&p.textureBand,
                                             {{"auto", TextureBand::Auto},
                                              {"visible", TextureBand::VisibleGrey},
                                              {"nir", TextureBand::Nir}}}},
      {"texture.t0", &p.texture.t0},
      {"texture.bank.kernelSize", &p.texture.bank.kernelSize},
      {"texture.bank.lambda", &p.texture.bank.lambda},
      {"texture.bank.psiDegrees", &p.texture.bank.psiDegrees},
      {"texture.bank.omega0", &p.texture.bank.omega0},
      {"texture.bank.scales", &p.texture.bank.scales},
      {"texture.bank.orientations", &p.texture.bank.orientations},
      {"texture.bank.scaleLaw", EnumField<features::GaborScaleLaw>{&p.texture.bank.scaleLaw,
                                                                   {{"linear", features::GaborScaleLaw::Linear},
                                                                    {"geometric", features::GaborScaleLaw::Geometric}}}},
      {"texture.bank.zeroMean", &p.texture.bank.zeroMean},
      {"spreadUnit", EnumField<SpreadUnit>{&p.spreadUnit,
                                           {{"superpixel", SpreadUnit::Superpixel}, {"pixel", SpreadUnit::Pixel}}}},
      {"connectivity", &p.connectivity},
      {"treeShare", &p.treeShare},
      {"tolerance", &p.tolerance},
      {"maxIterations", &p.maxIterations},
      {"segmentation.sigma", &p.segmentation.sigma},
      {"segmentation.k", &p.segmentation.k},
      {"segmentation.minSize", &p.segmentation.minSize},
      {"segmentation.connectivity", &p.segmentation.connectivity},
      {"segmentation.pyramidLevels", &p.segmentation.pyramidLevels},
      {"segmentation.weightStep", &p.segmentation.weightStep},
  };
}

std::string subjectOf(const std::string& key) { return "spreading." + key; }

double parseDouble(const std::string& key, std::string_view text) {
  const std::string s(text);
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || !std::isfinite(v))
    throw Error(subjectOf(key), "expected a finite number, got '" + s + "'");
  return v;
}

int parseInt(const std::string& key, std::string_view text) {
  int v = 0;
  const auto res = std::from_chars(text.data(), text.data() + text.size(), v);
  if (res.ec != std::errc() || res.ptr != text.data() + text.size())
    throw Error(subjectOf(key), "expected an integer, got '" + std::string(text) + "'");
  return v;
}

bool parseBool(const std::string& key, std::string_view text) {
  const std::string s = toLowerAscii(text);
  if (s == "true" || s == "1" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return false;
  throw Error(subjectOf(key), "expected true or false, got '" + std::string(text) + "'");
}

template <class E>
void parseEnum(const std::string& key, const EnumField<E>& f, std::string_view text) {
  const std::string s = toLowerAscii(text);
  std::string known;
  for (const auto& [name, v] : f.names) {
    if (name == s) {
      *f.value = v;
      return;
    }
    known += (known.empty() ? "" : ", ") + name;
  }
  throw Error(subjectOf(key), "unknown value '" + std::string(text) + "' (known: " + known + ")");
}

template <class E>
std::string enumName(const EnumField<E>& f) {
  for (const auto& [name, v] : f.names)
    if (v == *f.value) return name;
  return "?";
}

std::string stripPrefix(std::string_view key) {
  constexpr std::string_view prefix = "spreading.";
  if (key.substr(0, prefix.size()) == prefix) key.remove_prefix(prefix.size());
  return std::string(key);
}

void setField(const std::string& key, Field& f, std::string_view text) {
  std::visit(
      [&](auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double*>)
          *v = parseDouble(key, text);
        else if constexpr (std::is_same_v<T, int*>)
          *v = parseInt(key, text);
        else if constexpr (std::is_same_v<T, bool*>)
          *v = parseBool(key, text);
        else
          parseEnum(key, v, text);
      },
      f);
}

void check(bool ok, const char* field, const std::string& problem) {
  if (!ok) throw Error(std::string("spreading.") + field, problem);
}
bool finite(double v) { return std::isfinite(v); }

}  // namespace

void SpreadingParams::validate() const {
  check(finite(tauUp) && tauUp >= -1.0 && tauUp <= 1.0, "tauUp", "must be in [-1, 1] (an NDVI value)");
  check(finite(tauLow) && tauLow >= -1.0 && tauLow <= tauUp, "tauLow", "must be in [-1, tauUp]");
  check(finite(etaUp) && etaUp >= -1.0 && etaUp <= 1.0, "etaUp", "must be in [-1, 1] (an MNDVI value)");
  check(finite(etaLow) && etaLow >= -1.0 && etaLow <= etaUp, "etaLow", "must be in [-1, etaUp]");
  check(seedSource == SeedSource::Auto || seedSource == SeedSource::NdviMndvi || seedSource == SeedSource::RgbIndex,
        "seedSource", "unknown seed source");
  check(rgbIndex == spectral::IndexKind::ExG || rgbIndex == spectral::IndexKind::ExGR ||
            rgbIndex == spectral::IndexKind::Vari || rgbIndex == spectral::IndexKind::Gli,
        "rgbIndex", "must be exg, exgr, vari or gli (an RGB index where higher means vegetation)");
  check(finite(colourIndex.r) && finite(colourIndex.g) && finite(colourIndex.brightness) && finite(colourIndex.bias),
        "colourIndex", "weights must be finite numbers");
  check(finite(rgbTauUp), "rgbTauUp", "must be a finite number");
  check(finite(rgbTauLow) && rgbTauLow <= rgbTauUp, "rgbTauLow", "must be finite and <= rgbTauUp");
  check(finite(exposureReference) && exposureReference > 0.0 && exposureReference <= 1.0, "exposureReference",
        "must be in (0, 1] (a normalised brightness)");
  check(finite(clipLevel) && clipLevel > 0.0 && clipLevel <= 1.0, "clipLevel", "must be in (0, 1] (of full scale)");
  check(finite(spreadScale) && spreadScale >= 0.0, "spreadScale", "must be >= 0 (c of §6.4)");
  check(finite(spreadScaleHarsh) && spreadScaleHarsh >= 0.0, "spreadScaleHarsh", "must be >= 0");
  check(finite(saturatedLevel) && saturatedLevel > 0.0 && saturatedLevel <= 1.0, "saturatedLevel", "must be in (0, 1]");
  check(finite(saturatedShare) && saturatedShare >= 0.0 && saturatedShare <= 1.0, "saturatedShare", "must be in [0, 1]");
  check(finite(darkLevel) && darkLevel >= 0.0 && darkLevel < 1.0, "darkLevel", "must be in [0, 1)");
  check(finite(darkShare) && darkShare >= 0.0 && darkShare <= 1.0, "darkShare", "must be in [0, 1]");
  check(finite(w1) && w1 >= 0.0 && w1 <= 1.0, "w1", "must be in [0, 1]");
  check(finite(w2) && w2 >= 0.0 && w2 <= 1.0, "w2", "must be in [0, 1]");
  check(std::abs(w1 + w2 - 1.0) <= 1e-9, "w2", "w1 + w2 must be 1 (eq. 6.17 is a convex combination)");
  check(finite(colourScale) && colourScale >= 0.0, "colourScale", "must be >= 0");
  check(connectivity == 4 || connectivity == 8, "connectivity", "must be 4 or 8");
  check(finite(treeShare) && treeShare >= 0.0 && treeShare <= 1.0, "treeShare", "must be in [0, 1]");
  check(finite(tolerance) && tolerance >= 0.0 && tolerance <= 1.0, "tolerance", "must be in [0, 1]");
  check(maxIterations >= 1 && maxIterations <= 1000, "maxIterations", "must be in [1, 1000]");
  try {
    segmentation.validate();
  } catch (const Error& e) {
    throw Error("spreading." + e.subject(), e.problem());
  }
  try {
    texture.validate();
    indexParams.validate();
  } catch (const Error& e) {
    throw Error("spreading." + e.subject(), e.problem());
  }
}

void SpreadingParams::applyOverride(std::string_view key, std::string_view value) {
  const std::string k = stripPrefix(key);
  auto table = fields(*this);
  for (auto& [name, f] : table) {
    if (name == k) {
      setField(k, f, value);
      return;
    }
  }
  throw Error(subjectOf(k), "unknown parameter (known: " + [&] {
    std::string s;
    for (const auto& [name, f] : table) s += (s.empty() ? "" : ", ") + name;
    return s;
  }() + ")");
}

void applyOverrides(SpreadingParams& params, const std::vector<std::string>& keyValues) {
  for (const std::string& kv : keyValues) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--set", "expected key=value, got '" + kv + "'");
    params.applyOverride(std::string_view(kv).substr(0, eq), std::string_view(kv).substr(eq + 1));
  }
  params.validate();
}

std::vector<std::string> SpreadingParams::overrideKeys() {
  SpreadingParams p;
  std::vector<std::string> out;
  for (const auto& [name, f] : fields(p)) out.push_back(name);
  return out;
}

nlohmann::json toJson(const SpreadingParams& params) {
  SpreadingParams p = params;
  nlohmann::json j = nlohmann::json::object();
  for (auto& [name, f] : fields(p)) {
    std::visit(
        [&, &n = name](auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, double*> || std::is_same_v<T, int*> || std::is_same_v<T, bool*>)
            j[n] = *v;
          else
            j[n] = enumName(v);
        },
        f);
  }
  return j;
}

SpreadingParams spreadingParamsFromJson(const nlohmann::json& j, const SpreadingParams& base) {
  const nlohmann::json& obj = j.contains("spreading") ? j.at("spreading") : j;
  if (!obj.is_object()) throw Error("spreading", "parameters must be a JSON object");
  SpreadingParams p = base;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const nlohmann::json& v = it.value();
    std::string text;
    if (v.is_string())
      text = v.get<std::string>();
    else if (v.is_boolean())
      text = v.get<bool>() ? "true" : "false";
    else if (v.is_number_integer())
      text = std::to_string(v.get<long long>());
    else if (v.is_number())
      text = nlohmann::json(v).dump();  // shortest round-trip form
    else
      throw Error(subjectOf(it.key()), "expected a number, boolean or string");
    p.applyOverride(it.key(), text);
  }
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
