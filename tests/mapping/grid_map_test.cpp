// Grid geometry with grid_map's index convention: known positions land in the documented cells,
// centres round-trip, borders and edges follow the contract, layers and images agree, bad
// geometries are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/mapping/grid_map.hpp"

namespace sylva::mapping {
namespace {

GridGeometry offCentreGeometry() {
  GridGeometry g;
  g.resolution = 0.5;
  g.lengthX = 10.0;  // 20 rows, x in (-3, 7]
  g.lengthY = 6.0;   // 12 columns, y in (-4, 2]
  g.centreX = 2.0;
  g.centreY = -1.0;
  return g;
}

TEST(GridMapIndex, KnownPositionsLandInTheDocumentedCells) {
  const GridGeometry g = offCentreGeometry();
  EXPECT_EQ(g.rows(), 20);
  EXPECT_EQ(g.cols(), 12);
  // (0, 0) is the +x / +y corner cell.
  EXPECT_EQ(cellOf(g, 6.75, 1.75), (CellIndex{0, 0}));
  // i grows towards -x, j towards -y.
  EXPECT_EQ(cellOf(g, 6.25, 1.75), (CellIndex{1, 0}));
  EXPECT_EQ(cellOf(g, 6.75, 1.25), (CellIndex{0, 1}));
  EXPECT_EQ(cellOf(g, -2.75, -3.75), (CellIndex{19, 11}));
  // The map centre is the corner shared by the four middle cells: on borders, the -x / -y side.
  EXPECT_EQ(cellOf(g, 2.0, -1.0), (CellIndex{10, 6}));
  // +x / +y edges inside, -x / -y edges and beyond outside; non-finite positions nowhere.
  EXPECT_EQ(cellOf(g, 7.0, 2.0), (CellIndex{0, 0}));
  EXPECT_FALSE(cellOf(g, -3.0, 0.0));
  EXPECT_FALSE(cellOf(g, 0.0, -4.0));
  EXPECT_FALSE(cellOf(g, 7.01, 0.0));
  EXPECT_FALSE(cellOf(g, std::numeric_limits<double>::quiet_NaN(), 0.0));
}

TEST(GridMapIndex, CellCentresRoundTrip) {
  const GridGeometry g = offCentreGeometry();
  const cv::Point2d c00 = cellCentre(g, {0, 0});
  EXPECT_DOUBLE_EQ(c00.x, 6.75);
  EXPECT_DOUBLE_EQ(c00.y, 1.75);
  for (int i = 0; i < g.rows(); ++i)
    for (int j = 0; j < g.cols(); ++j) {
      const cv::Point2d c = cellCentre(g, {i, j});
      ASSERT_EQ(cellOf(g, c.x, c.y), (CellIndex{i, j})) << i << "," << j;
    }
}

TEST(GridMapLayers, ImagesShowCellIJAtRowIColumnJ) {
  GridMap map(offCentreGeometry());
  Eigen::MatrixXf& a = map.add("a");
  EXPECT_EQ(a.rows(), 20);
  EXPECT_EQ(a.cols(), 12);
  EXPECT_TRUE(std::isnan(a(3, 4)));
  a(3, 4) = 7.0f;
  map.add("b", 1.0f);
  EXPECT_EQ(map.layers(), (std::vector<std::string>{"a", "b"}));
  const cv::Mat img = map.toImage("a");
  EXPECT_EQ(img.size(), cv::Size(12, 20));
  EXPECT_FLOAT_EQ(img.at<float>(3, 4), 7.0f);
  EXPECT_FLOAT_EQ(map.layer("b")(19, 11), 1.0f);
  // Re-adding resets the layer and keeps its place.
  map.add("a", 0.0f);
  EXPECT_FLOAT_EQ(map.layer("a")(3, 4), 0.0f);
  EXPECT_EQ(map.layers().front(), "a");
  EXPECT_THROW(map.layer("nope"), Error);
}

TEST(GridMapGeometry, BadGeometriesAreRefusedNamingTheField) {
  const auto subjectOf = [](GridGeometry g) {
    try {
      GridMap m(g);
    } catch (const Error& e) {
      return e.subject();
    }
    return std::string();
  };
  GridGeometry g;
  g.resolution = 0;
  EXPECT_EQ(subjectOf(g), "map.resolution");
  g = {};
  g.lengthX = std::numeric_limits<double>::infinity();
  EXPECT_EQ(subjectOf(g), "map.lengthX");
  g = {};
  g.resolution = 0.001;  // 40 m / 1 mm: 1.6e9 cells
  EXPECT_EQ(subjectOf(g), "map.resolution");
  g = {};
  g.frameId.clear();
  EXPECT_EQ(subjectOf(g), "map.frameId");
}

}  // namespace
}  // namespace sylva::mapping
