// Terrain map layers with analytic answers: a sampled slope gives its height at every cell centre,
// the lowest height cluster (not the lowest point, not a canopy) is the ground, vegetation and rigid
// points rise into their own height layers, point order does not matter; the occupancy grid puts
// known cells at the documented places with the documented costs; bad inputs are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "sylva/core/error.hpp"
#include "sylva/mapping/occupancy_grid.hpp"
#include "sylva/mapping/terrain_map.hpp"

namespace sylva::mapping {
namespace {

GridGeometry smallGeometry() {
  GridGeometry g;
  g.resolution = 0.5;
  g.lengthX = 8.0;
  g.lengthY = 6.0;
  return g;
}

// Four points per cell, symmetric about the cell centre, on the plane z = 0.1 x - 0.05 y + 1.
PointCloud slopeCloud(const GridGeometry& g) {
  PointCloud c;
  for (int i = 0; i < g.rows(); ++i)
    for (int j = 0; j < g.cols(); ++j) {
      const cv::Point2d ctr = cellCentre(g, {i, j});
      for (double dx : {-0.1, 0.1})
        for (double dy : {-0.1, 0.1}) {
          const double x = ctr.x + dx, y = ctr.y + dy;
          c.push(static_cast<float>(x), static_cast<float>(y), static_cast<float>(0.1 * x - 0.05 * y + 1.0));
        }
    }
  return c;
}

TEST(TerrainMap, SlopeElevationIsThePlaneAtEveryCellCentre) {
  const GridGeometry g = smallGeometry();
  const TerrainMap tm = buildTerrainMap(slopeCloud(g), {}, g);
  EXPECT_EQ(tm.pointsInMap, static_cast<std::size_t>(4 * g.rows() * g.cols()));
  const Eigen::MatrixXf& e = tm.map.layer("elevation");
  for (int i = 0; i < g.rows(); ++i)
    for (int j = 0; j < g.cols(); ++j) {
      const cv::Point2d ctr = cellCentre(g, {i, j});
      ASSERT_NEAR(e(i, j), 0.1 * ctr.x - 0.05 * ctr.y + 1.0, 1e-5) << i << "," << j;
      ASSERT_FLOAT_EQ(tm.map.layer("points")(i, j), 4.0f);
    }
  // Without classes there are no class layers, and every point is "rigid".
  EXPECT_FALSE(tm.map.has("vegetation"));
  EXPECT_LT(tm.map.layer("obstacle_height").maxCoeff(), 0.05f);
}

TEST(TerrainMap, GroundIsTheLowestClusterNotAStrayPointNorACanopy) {
  GridGeometry g = smallGeometry();
  PointCloud c;
  for (int k = 0; k < 5; ++k) c.push(1.1f + 0.05f * k, 1.1f, 0.02f * k);  // ground 0..0.08
  c.push(1.2f, 1.2f, -1.5f);                                             // one stray return below
  for (int k = 0; k < 6; ++k) c.push(1.15f, 1.15f + 0.02f * k, 3.0f + 0.05f * k);  // canopy at 3 m
  const TerrainMap tm = buildTerrainMap(c, {}, g);
  const CellIndex cell = *cellOf(g, 1.1, 1.1);
  EXPECT_NEAR(tm.map.layer("elevation")(cell.i, cell.j), 0.04, 1e-6);
  EXPECT_NEAR(tm.map.layer("obstacle_height")(cell.i, cell.j), 3.25 - 0.04, 1e-5);
  EXPECT_FLOAT_EQ(tm.map.layer("points")(cell.i, cell.j), 12.0f);
  // Cells without points have no elevation.
  EXPECT_TRUE(std::isnan(tm.map.layer("elevation")(0, 0)));
  EXPECT_FLOAT_EQ(tm.map.layer("points")(0, 0), 0.0f);
}

// One cell of ground + tall grass, one of ground + a trunk, one of bare ground.
struct ThreeCells {
  PointCloud cloud;
  PointClasses classes;
};

ThreeCells threeCells() {
  ThreeCells t;
  t.classes.classNames = {"vegetation", "trunk", "ground"};
  t.classes.vegetationClass = vegetationByName(t.classes.classNames);
  const auto add = [&t](float x, float y, float z, int k) {
    t.cloud.push(x, y, z);
    t.classes.classOfPoint.push_back(k);
  };
  for (float x : {1.1f, 1.2f, 1.3f}) add(x, 1.1f, 0.0f, 2);  // grass cell (1.1..1.3, 1.1)
  for (float z : {0.4f, 0.8f, 1.0f}) add(1.2f, 1.2f, z, 0);
  for (float x : {-1.1f, -1.2f, -1.3f}) add(x, 1.1f, 0.0f, 2);  // trunk cell
  for (float z : {0.5f, 1.5f}) add(-1.2f, 1.2f, z, 1);
  for (float x : {1.1f, 1.2f}) add(x, -1.1f, 0.0f, 2);  // bare ground
  add(1.15f, -1.15f, 0.1f, -1);                         // an unclassified point
  return t;
}

TEST(TerrainMap, VegetationAndRigidPointsRiseIntoTheirOwnLayers) {
  const GridGeometry g = smallGeometry();
  const ThreeCells t = threeCells();
  EXPECT_EQ(t.classes.vegetationClass, (std::vector<bool>{true, false, false}));
  const TerrainMap tm = buildTerrainMap(t.cloud, t.classes, g);
  const CellIndex grass = *cellOf(g, 1.2, 1.1), trunk = *cellOf(g, -1.2, 1.1), bare = *cellOf(g, 1.1, -1.1);
  const auto at = [&tm](const char* layer, CellIndex c) { return tm.map.layer(layer)(c.i, c.j); };
  EXPECT_NEAR(at("vegetation_height", grass), 1.0, 1e-6);
  EXPECT_NEAR(at("obstacle_height", grass), 0.0, 1e-6);
  EXPECT_NEAR(at("vegetation", grass), 0.5, 1e-6);
  EXPECT_FLOAT_EQ(at("structure", grass), 0.0f);  // 3 vegetation vs 3 ground: the lower index
  EXPECT_NEAR(at("obstacle_height", trunk), 1.5, 1e-6);
  EXPECT_TRUE(std::isnan(at("vegetation_height", trunk)));
  EXPECT_FLOAT_EQ(at("structure", trunk), 2.0f);
  EXPECT_NEAR(at("vegetation", bare), 0.0, 1e-6);  // the unclassified point is not counted
  EXPECT_FLOAT_EQ(at("points", bare), 3.0f);

  // The planner's grid: tall grass is a cost, the trunk a wall, bare ground free, the rest unknown.
  const OccupancyGrid o = toOccupancyGrid(tm.map);
  EXPECT_EQ(o.width, g.rows());
  EXPECT_EQ(o.height, g.cols());
  EXPECT_DOUBLE_EQ(o.originX, -4.0);
  EXPECT_DOUBLE_EQ(o.originY, -3.0);
  const auto cost = [&o](double x, double y) {
    return o.at(static_cast<int>(std::floor((x - o.originX) / o.resolution)),
                static_cast<int>(std::floor((y - o.originY) / o.resolution)));
  };
  EXPECT_EQ(cost(1.2, 1.1), 30);
  EXPECT_EQ(cost(-1.2, 1.1), 100);
  EXPECT_EQ(cost(1.1, -1.1), 0);
  EXPECT_EQ(cost(3.0, -2.5), -1);
  OccupancyParams wall;
  wall.vegetationCost = 100;
  EXPECT_EQ(toOccupancyGrid(tm.map, wall).at(static_cast<int>((1.2 + 4.0) / 0.5), static_cast<int>((1.1 + 3.0) / 0.5)),
            100);
}

TEST(TerrainMap, PointOrderDoesNotMatter) {
  const GridGeometry g = smallGeometry();
  ThreeCells t = threeCells();
  const TerrainMap a = buildTerrainMap(t.cloud, t.classes, g);
  std::vector<std::size_t> order(t.cloud.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  ThreeCells s;
  s.classes.classNames = t.classes.classNames;
  s.classes.vegetationClass = t.classes.vegetationClass;
  for (std::size_t p : order) {
    s.cloud.push(t.cloud.x[p], t.cloud.y[p], t.cloud.z[p]);
    s.classes.classOfPoint.push_back(t.classes.classOfPoint[p]);
  }
  const TerrainMap b = buildTerrainMap(s.cloud, s.classes, g);
  for (const std::string& layer : a.map.layers()) {
    const Eigen::MatrixXf &x = a.map.layer(layer), &y = b.map.layer(layer);
    for (int i = 0; i < x.rows(); ++i)
      for (int j = 0; j < x.cols(); ++j) {
        if (std::isnan(x(i, j))) {
          ASSERT_TRUE(std::isnan(y(i, j))) << layer;
          continue;
        }
        ASSERT_NEAR(x(i, j), y(i, j), 1e-6) << layer << " " << i << "," << j;
      }
  }
}

TEST(TerrainMap, RefusesMismatchedClassesAndBadParameters) {
  const GridGeometry g = smallGeometry();
  ThreeCells t = threeCells();
  PointClasses shortClasses = t.classes;
  shortClasses.classOfPoint.pop_back();
  EXPECT_THROW(buildTerrainMap(t.cloud, shortClasses, g), Error);
  PointClasses badIndex = t.classes;
  badIndex.classOfPoint[0] = 3;
  EXPECT_THROW(buildTerrainMap(t.cloud, badIndex, g), Error);
  TerrainMapParams p;
  p.groundClusterGap = 0;
  try {
    buildTerrainMap(t.cloud, t.classes, g, p);
    ADD_FAILURE() << "accepted a zero cluster gap";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "map.groundClusterGap");
  }
  OccupancyParams o;
  o.vegetationCost = 101;
  EXPECT_THROW(toOccupancyGrid(buildTerrainMap(t.cloud, t.classes, g).map, o), Error);
}

}  // namespace
}  // namespace sylva::mapping
