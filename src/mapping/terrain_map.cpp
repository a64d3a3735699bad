// The 2.5D terrain map of a classified cloud (terrain_map.hpp).
#include "sylva/mapping/terrain_map.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/terrain/structure_features.hpp"

namespace sylva::mapping {

namespace {

double terrainMapMsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Mean z of the lowest cluster of at least minPoints values in sorted zs (gaps > gap split
// clusters); the lowest cluster when none is that large.
double groundOfSortedHeights(const std::vector<float>& zs, double gap, int minPoints) {
  std::size_t start = 0;
  double firstMean = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 1; k <= zs.size(); ++k) {
    if (k < zs.size() && zs[k] - zs[k - 1] <= gap) continue;
    double sum = 0;
    for (std::size_t q = start; q < k; ++q) sum += zs[q];
    const double mean = sum / static_cast<double>(k - start);
    if (static_cast<int>(k - start) >= minPoints) return mean;
    if (std::isnan(firstMean)) firstMean = mean;
    start = k;
  }
  return firstMean;
}

}  // namespace

const ParamTable<TerrainMapParams>& TerrainMapParams::table() {
  using P = TerrainMapParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("groundClusterGap", &P::groundClusterGap, Bounds::above(0),
                "m; sorted heights of a cell further apart than this start a new cluster (ground = lowest cluster)")
          .integer("minGroundPoints", &P::minGroundPoints, Bounds::atLeast(1),
                   "points a cluster needs to be the ground (fewer: stray returns below the ground are skipped)");
  return t;
}

void TerrainMapParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

std::vector<bool> vegetationByName(const std::vector<std::string>& classNames) {
  static const std::vector<std::string> names = {"vegetation", "scatter", "grass", "bush", "tree",
                                                 "tree_canopy", "canopy", "shrub", "foliage"};
  std::vector<bool> out;
  for (const std::string& n : classNames)
    out.push_back(std::find(names.begin(), names.end(), toLowerAscii(n)) != names.end());
  return out;
}

TerrainMap buildTerrainMap(const PointCloud& cloud, const PointClasses& classes, const GridGeometry& geometry,
                           const TerrainMapParams& params) {
  params.validate();
  const bool classified = !classes.empty();
  if (classified) {
    if (classes.classOfPoint.size() != cloud.size())
      throw Error("map", std::to_string(classes.classOfPoint.size()) + " classes for " + std::to_string(cloud.size()) +
                             " points");
    if (classes.vegetationClass.size() != classes.classNames.size())
      throw Error("map", "vegetationClass and classNames differ in length");
    for (int k : classes.classOfPoint)
      if (k >= static_cast<int>(classes.classNames.size()))
        throw Error("map", "class index " + std::to_string(k) + " but only " + std::to_string(classes.classNames.size()) +
                               " classes");
  }
  TerrainMap out{GridMap(geometry), 0, {}};
  const GridGeometry& g = out.map.geometry();
  const int rows = g.rows(), cols = g.cols();

  // Bucket the points by cell (counting sort on the column-major cell index i + j * rows).
  auto t0 = std::chrono::steady_clock::now();
  const std::size_t cells = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  std::vector<std::uint32_t> cellOfPoint(cloud.size(), std::numeric_limits<std::uint32_t>::max());
  std::vector<std::uint32_t> offset(cells + 1, 0);
  const std::vector<std::uint8_t> usable = terrain::usablePoints(cloud);
  for (std::size_t p = 0; p < cloud.size(); ++p) {
    if (!usable[p]) continue;
    const auto c = cellOf(g, cloud.x[p], cloud.y[p]);
    if (!c) continue;
    cellOfPoint[p] = static_cast<std::uint32_t>(c->i + c->j * rows);
    ++offset[cellOfPoint[p] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) offset[c + 1] += offset[c];
  out.pointsInMap = offset[cells];
  std::vector<std::uint32_t> members(out.pointsInMap);
  {
    std::vector<std::uint32_t> next(offset.begin(), offset.end() - 1);
    for (std::size_t p = 0; p < cloud.size(); ++p)
      if (cellOfPoint[p] != std::numeric_limits<std::uint32_t>::max()) members[next[cellOfPoint[p]]++] = static_cast<std::uint32_t>(p);
  }
  out.timings.add("bucket", terrainMapMsSince(t0));

  t0 = std::chrono::steady_clock::now();
  Eigen::MatrixXf& count = out.map.add("points", 0.0f);
  Eigen::MatrixXf& elevation = out.map.add("elevation");
  Eigen::MatrixXf& obstacle = out.map.add("obstacle_height");
  Eigen::MatrixXf* vegHeight = classified ? &out.map.add("vegetation_height") : nullptr;
  Eigen::MatrixXf* vegetation = classified ? &out.map.add("vegetation") : nullptr;
  Eigen::MatrixXf* structure = classified ? &out.map.add("structure") : nullptr;
  std::vector<float> zs;
  std::vector<int> votes(classes.classNames.size());
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint32_t begin = offset[c], end = offset[c + 1];
    if (begin == end) continue;
    const int i = static_cast<int>(c % static_cast<std::size_t>(rows)), j = static_cast<int>(c / static_cast<std::size_t>(rows));
    count(i, j) = static_cast<float>(end - begin);
    zs.clear();
    for (std::uint32_t q = begin; q < end; ++q) zs.push_back(cloud.z[members[q]]);
    std::sort(zs.begin(), zs.end());
    const double ground = groundOfSortedHeights(zs, params.groundClusterGap, params.minGroundPoints);
    elevation(i, j) = static_cast<float>(ground);
    double rigidTop = -std::numeric_limits<double>::infinity(), vegTop = rigidTop;
    int classifiedPoints = 0, vegPoints = 0;
    std::fill(votes.begin(), votes.end(), 0);
    for (std::uint32_t q = begin; q < end; ++q) {
      const std::uint32_t p = members[q];
      const double h = cloud.z[p] - ground;
      const int k = classified ? classes.classOfPoint[p] : -1;
      const bool isVeg = k >= 0 && classes.vegetationClass[static_cast<std::size_t>(k)];
      if (isVeg)
        vegTop = std::max(vegTop, h);
      else
        rigidTop = std::max(rigidTop, h);
      if (k >= 0) {
        ++classifiedPoints;
        vegPoints += isVeg;
        ++votes[static_cast<std::size_t>(k)];
      }
    }
    if (std::isfinite(rigidTop)) obstacle(i, j) = static_cast<float>(std::max(0.0, rigidTop));
    if (!classified) continue;
    if (std::isfinite(vegTop)) (*vegHeight)(i, j) = static_cast<float>(std::max(0.0, vegTop));
    if (classifiedPoints > 0) {
      (*vegetation)(i, j) = static_cast<float>(vegPoints) / static_cast<float>(classifiedPoints);
      (*structure)(i, j) = static_cast<float>(std::max_element(votes.begin(), votes.end()) - votes.begin());
    }
  }
  out.timings.add("layers", terrainMapMsSince(t0));
  return out;
}

}  // namespace sylva::mapping
