// Grid geometry, grid_map's index convention and the layer store (grid_map.hpp).
#include "sylva/mapping/grid_map.hpp"

#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva::mapping {

namespace {
constexpr double kMaxCells = 67108864.0;  // 2^26: 256 MB per float layer
}

const ParamTable<GridGeometry>& GridGeometry::table() {
  using G = GridGeometry;
  static const ParamTable<G> t =
      ParamTable<G>()
          .real("resolution", &G::resolution, Bounds::above(0), "m, side of one square cell")
          .real("lengthX", &G::lengthX, Bounds::above(0), "m, extent of the map along x")
          .real("lengthY", &G::lengthY, Bounds::above(0), "m, extent of the map along y")
          .real("centreX", &G::centreX, Bounds::any(), "m, x of the map's centre in its frame")
          .real("centreY", &G::centreY, Bounds::any(), "m, y of the map's centre in its frame")
          .custom(
              "frameId", "text", "frame of the map (the cloud's frame), written into the messages",
              [](const G& g) { return nlohmann::json(g.frameId); },
              [](G& g, const nlohmann::json& j, const std::string& path) {
                if (!j.is_string()) throw Error(path, "expected a string");
                g.frameId = j.get<std::string>();
              },
              [](G& g, std::string_view text, const std::string&) { g.frameId = std::string(text); },
              [](const G& g, const std::string& path) {
                if (g.frameId.empty()) throw Error(path, "must not be empty");
              })
          .rule("resolution", [](const G& g) { return g.lengthX >= g.resolution && g.lengthY >= g.resolution; },
                "must not exceed lengthX and lengthY (a map of at least one cell)")
          .rule("resolution",
                [](const G& g) { return (g.lengthX / g.resolution) * (g.lengthY / g.resolution) <= kMaxCells; },
                "gives more than 2^26 cells (lengthX x lengthY / resolution^2): use a coarser resolution");
  return t;
}

void GridGeometry::validate(const std::string& prefix) const { table().validate(*this, prefix); }

int GridGeometry::rows() const noexcept { return static_cast<int>(std::lround(lengthX / resolution)); }
int GridGeometry::cols() const noexcept { return static_cast<int>(std::lround(lengthY / resolution)); }

std::optional<CellIndex> cellOf(const GridGeometry& g, double x, double y) noexcept {
  if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  // From the +x / +y corner, in cells; the lengths actually covered are rows() / cols() cells.
  const double u = (g.centreX + 0.5 * g.rows() * g.resolution - x) / g.resolution;
  const double v = (g.centreY + 0.5 * g.cols() * g.resolution - y) / g.resolution;
  if (!(u >= 0.0 && u < g.rows() && v >= 0.0 && v < g.cols())) return std::nullopt;
  return CellIndex{static_cast<int>(std::floor(u)), static_cast<int>(std::floor(v))};
}

cv::Point2d cellCentre(const GridGeometry& g, CellIndex c) noexcept {
  return {g.centreX + 0.5 * g.rows() * g.resolution - (c.i + 0.5) * g.resolution,
          g.centreY + 0.5 * g.cols() * g.resolution - (c.j + 0.5) * g.resolution};
}

GridMap::GridMap(GridGeometry geometry) : geometry_(std::move(geometry)) { geometry_.validate(); }

Eigen::MatrixXf& GridMap::add(const std::string& name, float fill) {
  auto [it, inserted] = data_.try_emplace(name);
  if (inserted) order_.push_back(name);
  it->second.setConstant(geometry_.rows(), geometry_.cols(), fill);
  return it->second;
}

bool GridMap::has(const std::string& name) const noexcept { return data_.count(name) != 0; }

Eigen::MatrixXf& GridMap::layer(const std::string& name) {
  const auto it = data_.find(name);
  if (it == data_.end()) throw Error("map", "no layer '" + name + "'");
  return it->second;
}

const Eigen::MatrixXf& GridMap::layer(const std::string& name) const {
  const auto it = data_.find(name);
  if (it == data_.end()) throw Error("map", "no layer '" + name + "'");
  return it->second;
}

cv::Mat GridMap::toImage(const std::string& name) const {
  const Eigen::MatrixXf& m = layer(name);
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_32FC1);
  for (int i = 0; i < out.rows; ++i) {
    float* row = out.ptr<float>(i);
    for (int j = 0; j < out.cols; ++j) row[j] = m(i, j);
  }
  return out;
}

}  // namespace sylva::mapping
