// `sylva train terrain`, `classify terrain`, `eval terrain` and `bench terrain` as a user runs
// them, on one simulator campus frame (trunk is absent there, every other class present): the
// model file with its printed feature subsets, the per-item products (class picture, class-index
// image, per-point labels), eval.json's per-class layout, and bad input as one error line with
// nothing written: another kind of model, a grouping of other classes, a missing prediction.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <string>

#include "cli_support.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using TerrainCli = CliTest;

TEST_F(TerrainCli, TrainClassifyEvalBenchAndBadInput) {
  const fs::path sims = dir() / "sims";
  CliResult r = run({"synth", "scene", "--quiet", "--threads", "2", "--size", "320x240", "--seed", "21", "--preset",
                     "campus", "--out", (sims / "campus_21").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string model = path("terrain.json");
  r = run({"train", "terrain", "--dataset", "sim:" + sims.string(), "--classifier", "ova", "--out", model, "-q",
           "--set", "terrain.grid.log2C.end=5", "--set", "terrain.grid.log2Gamma.begin=-3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("features:"), std::string::npos) << r.out;  // the chosen subsets are printed
  const nlohmann::json doc = readJson(model);
  EXPECT_EQ(doc["format"], "sylva-terrain-model");
  EXPECT_TRUE(doc["uses_3d"].get<bool>());
  EXPECT_GE(doc["classifiers"].size(), 3u);
  for (const auto& c : doc["classifiers"]) EXPECT_FALSE(c["groups"].empty());

  const std::string out = path("out");
  r = run({"classify", "terrain", "--model", model, "--dataset", "sim:" + sims.string(), "--out", out, "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path base = fs::path(out) / "campus_21" / "0000";
  const cv::Mat labels = cv::imread(base.string() + "_labels.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(labels.type(), CV_8UC1);
  ASSERT_EQ(labels.size(), cv::Size(320, 240));
  double maxv = 0;
  cv::minMaxLoc(labels, nullptr, &maxv);
  EXPECT_LE(maxv, 6);  // every pixel has a region (image-only regions cover what the scan misses)
  EXPECT_EQ(cv::imread(base.string() + "_classes.png").type(), CV_8UC3);
  const auto points = io::readLabelFile(base.string() + ".label");
  EXPECT_GT(points.size(), 1000u);
  std::size_t seen = 0;
  for (auto p : points) seen += p < 7;
  EXPECT_GT(seen, 1000u);

  r = run({"eval", "terrain", "--dataset", "sim:" + sims.string(), "--pred", out, "--out", out, "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("table_9.1"), std::string::npos) << r.out;
  const nlohmann::json ev = readJson(fs::path(out) / "eval.json");
  ASSERT_EQ(ev["metrics"]["per_class"].size(), 7u);
  EXPECT_EQ(ev["metrics"]["per_class"][2]["name"], "wall_building");
  EXPECT_TRUE(ev["metrics"].contains("mean_iou"));
  EXPECT_TRUE(ev.contains("point_metrics"));
  // On its own training frame the sky is found (a floor, not our number).
  EXPECT_GT(ev["metrics"]["per_class"][3]["iou"].get<double>(), 0.8);

  r = run({"bench", "terrain", "--dataset", "sim:" + sims.string(), "--model", model, "--repeat", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json bench = nlohmann::json::parse(r.out);
  EXPECT_EQ(bench["stage"], "terrain");
  EXPECT_GT(bench["median_ms"].get<double>(), 0);
  EXPECT_EQ(bench["reference"]["name"], "camera_lidar_regions");

  // Another kind of model file is refused, naming it; nothing is written.
  const std::string notTerrain = path("other.json");
  std::ofstream(notTerrain) << R"({"format": "sylva-fusion-model", "method": "fusion"})";
  r = run({"classify", "terrain", "--model", notTerrain, "--dataset", "sim:" + sims.string(), "--out", path("o2")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("sylva: error: " + notTerrain + ": is a sylva-fusion-model"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("o2")));
  // A grouping of other classes is refused, naming both class lists.
  const std::string grouping = path("g.yaml");
  std::ofstream(grouping) << "classes:\n  - {name: a}\n  - {name: b}\nmap:\n  1: a\n  3: b\n";
  r = run({"train", "terrain", "--dataset", "sim:" + sims.string(), "--grouping", grouping, "--out", path("m2.json")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("[\"a\",\"b\"]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("wall_building"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("m2.json")));
  // A missing prediction is one error line for that item, and no eval.json.
  fs::remove(base.string() + "_labels.png");
  r = run({"eval", "terrain", "--dataset", "sim:" + sims.string(), "--pred", out, "--out", path("ev2")});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("_labels.png: prediction not found"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(fs::path(path("ev2")) / "eval.json"));
}

}  // namespace
}  // namespace sylva::test
