// `sylva map` as a user runs it: the RELLIS-3D scan with its labels through a grouping gives every
// layer as TIFF + PNG, an occupancy grid consistent with the layers and a report; labels given as
// class indices with --classes; bad input (label count, no point in the map, labels without class
// names) is one error line naming the file with nothing written; bad options exit 64.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using MapCli = CliTest;

bool mapNothingWritten(const fs::path& folder) { return !fs::exists(folder) || fs::is_empty(folder); }

TEST_F(MapCli, RellisScanGivesLayersAndAConsistentOccupancyGrid) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const fs::path d = dataPath("rellis3d-example");
  const CliResult r = run({"map", "--cloud", (d / "000104.bin").string(), "--labels", (d / "000104.label").string(),
                           "--grouping", "rellis-structure", "--out", path("m"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rep = readJson(dir() / "m" / "report.json");
  EXPECT_EQ(rep["command"], "map");
  const auto& item = rep["items"][0];
  // 131072 points, 53364 of them "no return" zeros: at most the rest can be in the map.
  EXPECT_LE(item["points_in_map"].get<long long>(), 131072 - 53364);
  EXPECT_GT(item["points_in_map"].get<long long>(), 50000);
  for (const char* layer : {"points", "elevation", "obstacle_height", "vegetation_height", "vegetation", "structure"}) {
    const cv::Mat m = cv::imread(path(std::string("m/") + layer + ".tiff"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(m.type(), CV_32FC1) << layer;
    EXPECT_EQ(m.size(), cv::Size(200, 200)) << layer;
    EXPECT_TRUE(fs::exists(dir() / "m" / (std::string(layer) + ".png"))) << layer;
  }
  // The points layer counts exactly the points in the map.
  const cv::Mat points = cv::imread(path("m/points.tiff"), cv::IMREAD_UNCHANGED);
  EXPECT_DOUBLE_EQ(cv::sum(points)[0], item["points_in_map"].get<double>());
  // The ground below an Ouster on a vehicle: the median elevation of the cells near the robot is
  // between 0.5 m and 3 m below the sensor.
  const cv::Mat elevation = cv::imread(path("m/elevation.tiff"), cv::IMREAD_UNCHANGED);
  std::vector<float> near;
  for (int i = 80; i < 120; ++i)
    for (int j = 80; j < 120; ++j)
      if (std::isfinite(elevation.at<float>(i, j))) near.push_back(elevation.at<float>(i, j));
  ASSERT_GT(near.size(), 200u);
  std::nth_element(near.begin(), near.begin() + static_cast<long>(near.size() / 2), near.end());
  EXPECT_LT(near[near.size() / 2], -0.5f);
  EXPECT_GT(near[near.size() / 2], -3.0f);

  // occupancy.json: nav_msgs/OccupancyGrid fields, one cell per grid cell, 100 exactly where a
  // rigid point rises more than 0.3 m (grid cell (i, j) = occupancy (199 - i, 199 - j)).
  const nlohmann::json occ = readJson(dir() / "m" / "occupancy.json");
  ASSERT_EQ(occ["info"]["width"], 200);
  ASSERT_EQ(occ["info"]["height"], 200);
  EXPECT_DOUBLE_EQ(occ["info"]["origin"]["position"]["x"].get<double>(), -20.0);
  const std::vector<int> data = occ["data"].get<std::vector<int>>();
  ASSERT_EQ(data.size(), 40000u);
  const cv::Mat obstacle = cv::imread(path("m/obstacle_height.tiff"), cv::IMREAD_UNCHANGED);
  const cv::Mat vegHeight = cv::imread(path("m/vegetation_height.tiff"), cv::IMREAD_UNCHANGED);
  int walls = 0, tallVegetation = 0;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) {
      const int v = data[static_cast<std::size_t>((199 - i) + (199 - j) * 200)];
      const bool wall = obstacle.at<float>(i, j) > 0.3f;
      ASSERT_EQ(v == 100, wall) << i << "," << j;
      ASSERT_EQ(v == -1, points.at<float>(i, j) == 0.0f) << i << "," << j;
      walls += wall;
      tallVegetation += v == 30;
      if (v == 30) {
        ASSERT_GT(vegHeight.at<float>(i, j), 0.3f);
      }
    }
  // An off-road frame: both rigid obstacles and vegetation taller than the step height exist, and
  // the vegetation is not counted as wall.
  EXPECT_GT(walls, 20);
  EXPECT_GT(tallVegetation, 20);
  EXPECT_EQ(item["cells"]["vegetation_cost"], tallVegetation);
}

TEST_F(MapCli, ClassIndicesWithClassNamesAndAPlainCloud) {
  // A 4 x 4 m patch of ground with a 1 m bush (class 0) and a 1 m post (class 1).
  std::vector<float> pts;
  std::vector<std::uint32_t> labels;
  for (float x = -2.0f; x < 2.0f; x += 0.1f)
    for (float y = -2.0f; y < 2.0f; y += 0.1f) {
      pts.insert(pts.end(), {x + 0.05f, y + 0.05f, -1.0f, 0.0f});
      labels.push_back(2);
    }
  for (float z = -0.9f; z < 0.0f; z += 0.1f) {
    pts.insert(pts.end(), {1.05f, 1.05f, z, 0.0f});
    labels.push_back(0);
    pts.insert(pts.end(), {-1.05f, -1.05f, z, 0.0f});
    labels.push_back(1);
  }
  std::ofstream(path("patch.bin"), std::ios::binary)
      .write(reinterpret_cast<const char*>(pts.data()), static_cast<std::streamsize>(pts.size() * sizeof(float)));
  std::ofstream(path("patch.label"), std::ios::binary)
      .write(reinterpret_cast<const char*>(labels.data()), static_cast<std::streamsize>(labels.size() * 4));
  const CliResult r = run({"map", "--cloud", path("patch.bin"), "--labels", path("patch.label"), "--classes",
                           "bush,post,ground", "--resolution", "0.5", "--length", "4", "--out", path("p"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json occ = readJson(dir() / "p" / "occupancy.json");
  const std::vector<int> data = occ["data"].get<std::vector<int>>();
  ASSERT_EQ(data.size(), 64u);
  const auto cost = [&data](double x, double y) {
    return data[static_cast<std::size_t>(std::floor((x + 2.0) / 0.5) + std::floor((y + 2.0) / 0.5) * 8)];
  };
  EXPECT_EQ(cost(1.05, 1.05), 30);    // the bush: tall vegetation
  EXPECT_EQ(cost(-1.05, -1.05), 100);  // the post
  EXPECT_EQ(cost(0.3, -1.7), 0);
  const nlohmann::json rep = readJson(dir() / "p" / "report.json");
  EXPECT_EQ(rep["parameters"]["vegetationClasses"], nlohmann::json::array({"bush"}));
  // Without labels: no class layers, every tall thing is a wall.
  const CliResult plain = run({"map", "--cloud", path("patch.bin"), "--resolution", "0.5", "--length", "4", "--out",
                               path("q"), "-q"});
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_FALSE(fs::exists(dir() / "q" / "vegetation.tiff"));
  const std::vector<int> walls = readJson(dir() / "q" / "occupancy.json")["data"].get<std::vector<int>>();
  EXPECT_EQ(walls[static_cast<std::size_t>(6 + 6 * 8)], 100);
}

TEST_F(MapCli, BadInputGivesOneErrorLineAndWritesNothing) {
  const float pts[8] = {1, 1, -1, 0, 2, 2, -1, 0};
  std::ofstream(path("two.bin"), std::ios::binary).write(reinterpret_cast<const char*>(pts), sizeof pts);
  const std::uint32_t three[3] = {0, 0, 0};
  std::ofstream(path("three.label"), std::ios::binary).write(reinterpret_cast<const char*>(three), sizeof three);
  const std::uint32_t two[2] = {0, 7};
  std::ofstream(path("two.label"), std::ios::binary).write(reinterpret_cast<const char*>(two), sizeof two);
  const auto expectRefused = [&](std::vector<std::string> args, const std::string& file, const std::string& out) {
    args.insert(args.begin(), "map");
    args.insert(args.end(), {"--out", path(out)});
    const CliResult r = run(args);
    SCOPED_TRACE(out);
    EXPECT_EQ(r.code, 1) << r.err;
    ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
    EXPECT_EQ(r.errorLines()[0].rfind("sylva: error: " + file + ": ", 0), 0u) << r.errorLines()[0];
    EXPECT_TRUE(mapNothingWritten(dir() / out));
  };
  expectRefused({"--cloud", path("two.bin"), "--labels", path("three.label"), "--classes", "a"}, path("three.label"),
                "count");
  expectRefused({"--cloud", path("two.bin"), "--labels", path("two.label"), "--classes", "a,b"}, path("two.label"),
                "index");
  expectRefused({"--cloud", path("two.bin"), "--labels", path("two.label")}, path("two.label"), "names");
  expectRefused({"--cloud", path("two.bin"), "--centre", "500,0"}, path("two.bin"), "outside");
  expectRefused({"--cloud", path("missing.bin")}, path("missing.bin"), "missing");
  // Option errors exit 64.
  EXPECT_EQ(run({"map", "--cloud", path("two.bin"), "--resolution", "0", "--out", path("u1")}).code, 64);
  EXPECT_EQ(run({"map", "--cloud", path("two.bin"), "--set", "map.vegetationCost=200", "--out", path("u2")}).code, 64);
  EXPECT_EQ(run({"map", "--cloud", path("two.bin"), "--set", "map.nope=1", "--out", path("u3")}).code, 64);
  EXPECT_EQ(run({"map", "--cloud", path("two.bin"), "--classes", "a", "--out", path("u4")}).code, 64);
  for (const char* f : {"u1", "u2", "u3", "u4"}) EXPECT_TRUE(mapNothingWritten(dir() / f)) << f;
}

}  // namespace
}  // namespace sylva::test
