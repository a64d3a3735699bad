// Organised-grid structure features (StructureNeighbourhood::Grid): analytic window cases on a
// synthetic organised scan, thread-count invariance, parameter round-trips and errors, and on the
// RELLIS-3D Ouster frame: an organised model trained on even azimuth sectors scored on the odd
// ones (floors from the dissertation's Table 8.1), with the forest's votes checked against
// OpenCV's own RTrees::getVotes on those real features.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <opencv2/ml.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/io/cloud_dataset.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/io/range_image.hpp"
#include "sylva/terrain/structure_classifier.hpp"
#include "test_data.hpp"
#include "classifier_files.hpp"

using namespace sylva;
using namespace sylva::terrain;

namespace {

StructureFeatureParams gridParams() {
  StructureFeatureParams p;
  p.neighbourhood = StructureNeighbourhood::Grid;
  p.windows = {{1, 2}, {2, 5}};
  p.conditionalWindow = {1, 2};
  return p;
}

// rows x cols organised cloud from a point function.
template <class F>
PointCloud organised(int rows, int cols, F&& point) {
  PointCloud c;
  c.grid = GridShape{rows, cols};
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < cols; ++k) {
      const cv::Point3f p = point(r, k);
      c.x.push_back(p.x);
      c.y.push_back(p.y);
      c.z.push_back(p.z);
    }
  c.valid.assign(c.x.size(), 1);
  return c;
}

int column(const StructureFeatures& f, const std::string& name) {
  const auto it = std::find(f.names.begin(), f.names.end(), name);
  EXPECT_NE(it, f.names.end()) << name;
  return static_cast<int>(it - f.names.begin());
}

float at(const StructureFeatures& f, int row, const std::string& name) {
  return f.matrix.at<float>(row, column(f, name));
}

}  // namespace

TEST(StructureGrid, PlaneAndLinesLandInTheirCorners) {
  const int rows = 12, cols = 48;
  const int probe = 6 * cols + 20;  // an interior pixel
  // A slightly tilted ground plane 5 m below the sensor, sampled on a regular grid.
  const StructureFeatures plane = computeStructureFeatures(
      organised(rows, cols, [](int r, int k) { return cv::Point3f(3.0f + 0.1f * r, 0.07f * k, -5.0f + 0.01f * k); }),
      gridParams());
  for (const char* w : {"w3x5", "w5x11"}) {
    // Planar: lambda2 = 0, so scattering vanishes (planarity = (l1 - l2) / l0 = the window's
    // aspect: 0.67 for 3 x 5 pixels of 0.1 x 0.07 m, 0.4 for 5 x 11).
    EXPECT_GT(at(plane, probe, std::string("plan_") + w), 0.3f) << w;
    EXPECT_LT(at(plane, probe, std::string("scat_") + w), 1e-4f) << w;
    EXPECT_LT(at(plane, probe, std::string("vert_") + w), 0.02f) << w;  // normal (0, -0.001, 0.007): 1 - |z| = 0.01
    EXPECT_NEAR(at(plane, probe, std::string("logn_") + w), std::log10(w == std::string("w3x5") ? 15.0f : 55.0f), 1e-5f);
  }
  // A vertical pole: every pixel on the z axis 4 m away (rows and columns step along z).
  const StructureFeatures pole = computeStructureFeatures(
      organised(rows, cols, [](int r, int k) { return cv::Point3f(4.0f, 0.0f, 0.5f * r + 0.01f * k); }), gridParams());
  EXPECT_GT(at(pole, probe, "lin_w3x5"), 0.999f);
  EXPECT_GT(at(pole, probe, "dirz_w3x5"), 0.999f);
  // A horizontal wire along y.
  const StructureFeatures wire = computeStructureFeatures(
      organised(rows, cols, [](int r, int k) { return cv::Point3f(6.0f, 0.5f * r + 0.01f * k, 2.0f); }), gridParams());
  EXPECT_GT(at(wire, probe, "lin_w3x5"), 0.999f);
  EXPECT_LT(at(wire, probe, "dirz_w3x5"), 1e-3f);
  // range column = distance from the sensor
  EXPECT_NEAR(at(wire, probe, "range"), std::sqrt(36.0f + 0.0f + 4.0f + std::pow(0.5f * 6 + 0.2f, 2.0f)), 1e-4f);
}

TEST(StructureGrid, NoReturnCellsAndTooFewNeighbours) {
  // Only a 2 x 1 patch of returns: every window holds < 3 points -> NaN eigen-features; the
  // no-return cells get NaN rows and are not usable.
  PointCloud c = organised(6, 20, [](int r, int k) { return cv::Point3f(2.0f + 0.1f * r, 0.1f * k, 0.0f); });
  for (std::size_t i = 0; i < c.size(); ++i) c.valid[i] = (i == 2 * 20 + 5 || i == 3 * 20 + 5) ? 1 : 0;
  const StructureFeatures f = computeStructureFeatures(c, gridParams());
  EXPECT_EQ(std::count(f.usable.begin(), f.usable.end(), 1), 2);
  EXPECT_TRUE(std::isnan(at(f, 2 * 20 + 5, "lin_w3x5")));
  EXPECT_NEAR(at(f, 2 * 20 + 5, "logn_w3x5"), std::log10(2.0f), 1e-6f);
  EXPECT_TRUE(std::isnan(at(f, 0, "range")));
}

TEST(StructureGrid, WindowsWrapAroundTheAzimuth) {
  // A scan whose columns go round a circle: the window of column 0 must see column cols-1.
  const int rows = 8, cols = 64;
  const auto ring = [cols](int r, int k) {
    const float a = 6.2831853f * static_cast<float>(k) / static_cast<float>(cols);
    return cv::Point3f(10.0f * std::cos(a), 10.0f * std::sin(a), -1.0f + 0.1f * r);
  };
  const StructureFeatures f = computeStructureFeatures(organised(rows, cols, ring), gridParams());
  const int r = 4;
  EXPECT_NEAR(at(f, r * cols + 0, "logn_w3x5"), std::log10(15.0f), 1e-6f);
  EXPECT_NEAR(at(f, r * cols + 0, "plan_w3x5"), at(f, r * cols + 32, "plan_w3x5"), 1e-4f);  // rotation invariance
}

TEST(StructureGrid, IdenticalForAnyThreadCountAndRoundTrips) {
  PointCloud c = organised(32, 256, [](int r, int k) {
    return cv::Point3f(3.0f + 0.2f * r + 0.3f * std::sin(0.7f * static_cast<float>(k)), 0.05f * k,
                       0.4f * std::cos(0.3f * static_cast<float>(r * k)));
  });
  StructureFeatureParams p = gridParams();
  p.ndvier = true;
  p.segmentation.rangeMinSize = 10;
  cv::Mat one, two;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    const int old = cv::getNumThreads();
    cv::setNumThreads(1);
    one = computeStructureFeatures(c, p).matrix.clone();
    cv::setNumThreads(old);
  }
  two = computeStructureFeatures(c, p).matrix;
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.data, two.data, one.total() * one.elemSize()), 0);

  const StructureFeatureParams back = StructureFeatureParams::fromJson(p.toJson(), "params");
  EXPECT_EQ(back.neighbourhood, StructureNeighbourhood::Grid);
  EXPECT_EQ(back.windows, p.windows);
  EXPECT_EQ(back.conditionalWindow, p.conditionalWindow);
  EXPECT_EQ(structureFeatureNames(back), structureFeatureNames(p));
  // Model files written before the grid mode carry no "neighbourhood": they are radius models.
  nlohmann::json old = StructureFeatureParams{}.toJson();
  old.erase("neighbourhood");
  old.erase("windows");
  old.erase("conditional_window");
  EXPECT_EQ(StructureFeatureParams::fromJson(old, "old").neighbourhood, StructureNeighbourhood::Radius);
}

TEST(StructureGrid, Errors) {
  PointCloud flat;
  flat.x = {0.f, 1.f, 2.f};
  flat.y = {0.f, 0.f, 1.f};
  flat.z = {0.f, 0.f, 0.f};
  EXPECT_THROW(computeStructureFeatures(flat, gridParams()), Error);  // no grid
  StructureFeatureParams p = gridParams();
  p.windows.clear();
  EXPECT_THROW(p.validate(), Error);
  p = gridParams();
  p.windows = {{0, 0}};
  EXPECT_THROW(p.validate(), Error);
  p = gridParams();
  p.windows = {{1, 40}};  // wider than a 48-column scan
  EXPECT_THROW(computeStructureFeatures(organised(4, 48, [](int r, int k) { return cv::Point3f(1.f + r, 0.1f * k, 0.f); }), p),
               Error);
  EXPECT_THROW(parseStructureNeighbourhood("knn"), Error);
}

// RELLIS-3D 000104 (the one labelled organised scan): train on the even azimuth sectors of 8,
// score the odd ones. Floors: the dissertation's Table 8.1 per-class levels (58 / 69 / 85 %) —
// scatter (grass, tree, bush) recall >= 0.85 and surface recall >= 0.69 — and the scatter recall
// must beat the Oakland-trained radius model's 0.43 on this frame (docs/benchmarks.md) by far.
TEST(StructureGrid, RellisSectorSplitFloorAndForestEqualsOpenCV) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const io::CloudDataset ds = io::openCloudDataset("rellis:" + test::dataPath("rellis3d-example").string());
  ASSERT_FALSE(ds.items.empty());
  PointCloud scan = io::ousterRangeImage(io::loadCloudItem(ds.items.front())).organised;
  const LabelGrouping g = io::builtinGrouping("rellis-structure");
  const int cols = scan.grid.cols;
  const auto sectorOf = [cols](std::size_t i) { return static_cast<int>(i % static_cast<std::size_t>(cols)) * 8 / cols; };
  std::vector<std::uint32_t> trainLabels = scan.labels;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (sectorOf(i) % 2 == 1) trainLabels[i] = 0;  // void: ignored by the grouping
  StructureClassifierParams p;
  p.features = StructureFeatureParams{};
  p.features.neighbourhood = StructureNeighbourhood::Grid;
  p.features.ndvier = true;
  p.forest.trees = 24;
  p.forest.maxDepth = 12;
  p.maxSamplesPerClass = 4000;
  StructureClassifier sc(p);
  const StructureFeatures f = computeStructureFeatures(scan, p.features);
  sc.trainFeatures({&f}, {&trainLabels}, g);
  const CloudClassification cls = sc.classifyFeatures(f);
  const std::vector<int> truth = classesOfLabels(scan.labels, g, "000104");
  const int scatter = 0, surface = 2;
  std::size_t n[3] = {0, 0, 0}, hit[3] = {0, 0, 0};
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (sectorOf(i) % 2 == 0 || truth[i] < 0 || cls.classOfPoint[i] < 0) continue;
    ++n[truth[i]];
    hit[truth[i]] += cls.classOfPoint[i] == truth[i];
  }
  ASSERT_GT(n[scatter], 5000u);
  ASSERT_GT(n[surface], 5000u);
  const double scatterRecall = static_cast<double>(hit[scatter]) / static_cast<double>(n[scatter]);
  const double surfaceRecall = static_cast<double>(hit[surface]) / static_cast<double>(n[surface]);
  EXPECT_GE(scatterRecall, 0.85);
  EXPECT_GE(surfaceRecall, 0.69);
  EXPECT_EQ(std::count(cls.classOfPoint.begin(), cls.classOfPoint.end(), 1), 0) << "no linear training points";

  // The flat forest against OpenCV's own vote count, on these real features.
  const auto path = std::filesystem::temp_directory_path() / ("sylva_grid_forest_" + std::to_string(::getpid()) + ".yml");
  test::saveClassifier(sc.model(), path);
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  auto rt = cv::ml::RTrees::create();
  rt->read(fs["forest"]);
  std::filesystem::remove(path);
  std::filesystem::remove(path.string() + ".json");
  cv::Mat rows(0, f.matrix.cols, CV_32F);
  for (int i = 0; i < f.matrix.rows; i += 3)
    if (f.usable[static_cast<std::size_t>(i)]) rows.push_back(f.matrix.row(i));
  cv::Mat scaled, votes;
  sc.model().scaler().transform(rows).convertTo(scaled, CV_32F);
  rt->getVotes(scaled, votes, 0);
  const cv::Mat ours = sc.model().predictScores(rows);
  long long mismatches = 0;
  for (int r = 0; r < ours.rows; ++r)
    for (int c = 0; c < votes.cols; ++c)
      mismatches += std::lround(ours.at<float>(r, votes.at<int>(0, c)) * 24.0f) != votes.at<int>(r + 1, c);
  EXPECT_EQ(mismatches, 0);
}
