// The parameter tables of the structure features (core/param_table.hpp): validation, JSON, --set
// and docs of CloudSegmentationParams and StructureFeatureParams come from here.
// Contract: include/sylva/terrain/structure_features.hpp.
#include <cctype>
#include <string>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/terrain/structure_features.hpp"

namespace sylva::terrain {

const ParamTable<CloudSegmentationParams>& CloudSegmentationParams::table() {
  using P = CloudSegmentationParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("rangeK", &P::rangeK, Bounds::above(0), "organised scans: merge constant k of the range-image graph (m x vertices)")
          .integer("rangeMinSize", &P::rangeMinSize, Bounds::atLeast(0), "organised scans: smallest segment (points)")
          .integer("knn", &P::knn, Bounds::between(1, 64), "unorganised clouds: neighbours per point of the k-NN graph")
          .real("graphK", &P::graphK, Bounds::above(0), "unorganised clouds: merge constant k of the k-NN graph (m x vertices)")
          .integer("graphMinSize", &P::graphMinSize, Bounds::atLeast(0), "unorganised clouds: smallest segment (points)")
          .real("featureWeight", &P::featureWeight, Bounds::atLeast(0),
                "k-NN edge weight per unit of mean absolute eigen-feature difference (m)");
  return t;
}

void CloudSegmentationParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

namespace {

constexpr int kMaxHalfRows = 32, kMaxHalfCols = 512;

void checkWindow(const GridWindowSize& w, const std::string& path) {
  if (w.halfRows < 0 || w.halfCols < 0 || w.halfRows > kMaxHalfRows || w.halfCols > kMaxHalfCols ||
      w.halfRows + w.halfCols == 0)
    throw Error(path, "half sizes must be in 0..32 (rows) and 0..512 (columns), not both 0");
}

GridWindowSize windowFromJson(const nlohmann::json& w, const std::string& path) {
  if (!w.is_array() || w.size() != 2 || !w[0].is_number_integer() || !w[1].is_number_integer())
    throw Error(path, "a window is [halfRows, halfCols]");
  return {w[0].get<int>(), w[1].get<int>()};
}

// "1x2" (half rows x half columns).
GridWindowSize windowFromText(std::string_view t, const std::string& path) {
  const std::size_t x = t.find('x');
  if (x == std::string_view::npos) throw Error(path, "expected halfRowsxhalfCols (e.g. 1x2), got '" + std::string(t) + "'");
  return {paramtext::parseInteger(t.substr(0, x), path), paramtext::parseInteger(t.substr(x + 1), path)};
}

nlohmann::json windowToJson(const GridWindowSize& w) { return nlohmann::json::array({w.halfRows, w.halfCols}); }

// snake_case -> camelCase ("min_points" -> "minPoints"), for documents of earlier versions.
std::string camelCase(const std::string& key) {
  std::string out;
  bool up = false;
  for (char c : key) {
    if (c == '_') {
      up = true;
      continue;
    }
    out += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    up = false;
  }
  return out;
}

nlohmann::json camelCaseKeys(const nlohmann::json& j) {
  if (!j.is_object()) return j;
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [k, v] : j.items()) out[camelCase(k)] = camelCaseKeys(v);
  return out;
}

}  // namespace

const ParamTable<StructureFeatureParams>& StructureFeatureParams::table() {
  using P = StructureFeatureParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .reals("radii", &P::radii, 1, 8, Bounds::above(0), "radius mode: eigen-feature scales (m)")
          .integer("minPoints", &P::minPoints, Bounds::atLeast(3), "fewest neighbours for defined eigen-features")
          .real("conditionalRadius", &P::conditionalRadius, Bounds::above(0),
                "radius of the same-segment conditional statistics (m)")
          .real("groundCell", &P::groundCell, Bounds::above(0), "ground-height grid cell (m)")
          .integer("groundWindow", &P::groundWindow, Bounds::between(0, 50), "ground-height window (cells each side)")
          .flag("ndvier", &P::ndvier, "NDVIER columns (organised scans only)")
          .real("voxelSize", &P::voxelSize, Bounds::atLeast(0), "density normalisation voxel (m, 0 = off)")
          .reals("contextRadii", &P::contextRadii, 0, 8, Bounds::above(0), "large-context scales (m, none = off)")
          .real("contextVoxel", &P::contextVoxel, Bounds::above(0), "voxel of the large-context scales (m)")
          .flag("neighbourCounts", &P::neighbourCounts, "logn_r columns")
          .flag("segmentShape", &P::segmentShape, "seg_* columns")
          .flag("heightContext", &P::heightContext, "top, rel_height columns")
          .nested("segmentation", &P::segmentation, CloudSegmentationParams::table())
          .choice("neighbourhood", &P::neighbourhood,
                  {{"radius", StructureNeighbourhood::Radius}, {"grid", StructureNeighbourhood::Grid}},
                  "where eigen-features take their neighbours")
          .custom(
              "windows", "1..8 windows halfRowsxhalfCols", "grid mode: window scales (rings x columns, half sizes)",
              [](const P& p) {
                nlohmann::json w = nlohmann::json::array();
                for (const auto& s : p.windows) w.push_back(windowToJson(s));
                return w;
              },
              [](P& p, const nlohmann::json& j, const std::string& path) {
                if (!j.is_array()) throw Error(path, "expected a list of [halfRows, halfCols]");
                p.windows.clear();
                for (const auto& w : j) p.windows.push_back(windowFromJson(w, path));
              },
              [](P& p, std::string_view text, const std::string& path) {
                p.windows.clear();
                std::size_t pos = 0;
                while (pos <= text.size()) {
                  const std::size_t comma = std::min(text.find(',', pos), text.size());
                  p.windows.push_back(windowFromText(text.substr(pos, comma - pos), path));
                  pos = comma + 1;
                }
              },
              [](const P& p, const std::string& path) {
                if (p.windows.empty() || p.windows.size() > 8) throw Error(path, "need 1..8 windows");
                for (const auto& w : p.windows) checkWindow(w, path);
              })
          .custom(
              "conditionalWindow", "halfRowsxhalfCols", "grid mode: window of the conditional statistics",
              [](const P& p) { return windowToJson(p.conditionalWindow); },
              [](P& p, const nlohmann::json& j, const std::string& path) { p.conditionalWindow = windowFromJson(j, path); },
              [](P& p, std::string_view text, const std::string& path) { p.conditionalWindow = windowFromText(text, path); },
              [](const P& p, const std::string& path) { checkWindow(p.conditionalWindow, path); });
  return t;
}

void StructureFeatureParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

nlohmann::json StructureFeatureParams::toJson() const { return table().toJson(*this); }

StructureFeatureParams StructureFeatureParams::fromJson(const nlohmann::json& document, const std::string& subject) {
  if (!document.is_object()) throw Error(subject, "malformed feature parameters: expected an object");
  const nlohmann::json j = camelCaseKeys(document);
  for (const char* key : {"radii", "minPoints", "conditionalRadius", "groundCell", "groundWindow", "ndvier", "segmentation"})
    if (!j.contains(key)) throw Error(subject, std::string("malformed feature parameters: no \"") + key + "\"");
  StructureFeatureParams p;
  // Options newer than the first model files: absent means the behaviour before they existed.
  p.voxelSize = 0.0f;
  p.neighbourCounts = true;
  p.segmentShape = true;
  try {
    table().readJson(p, j, "features");
  } catch (const Error& e) {
    throw Error(subject, "malformed feature parameters: " + std::string(e.what()));
  }
  p.validate();
  return p;
}

}  // namespace sylva::terrain
