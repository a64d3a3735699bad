// Every command that writes a report writes the one schema of docs/report.schema.json: the test
// runs each of them on small inputs and validates report.json / eval.json, then checks that every
// listed output exists (paths relative to the report's folder) and the summary adds up.
#include "cli_support.hpp"
#include "json_schema.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using ReportSchema = CliTest;

class SchemaCheck {
 public:

  // Validates OUT/<file> as the report of `command`; returns it.
  nlohmann::json check(const fs::path& report, const std::string& command) {
    SCOPED_TRACE(report.string());
    EXPECT_TRUE(fs::exists(report));
    if (!fs::exists(report)) return {};
    const nlohmann::json j = readJson(report);
    for (const std::string& e : schema_.validate(j)) ADD_FAILURE() << e;
    EXPECT_EQ(j.value("command", ""), command);
    const auto& s = j["summary"];
    if (!j.value("interrupted", false)) {
      EXPECT_EQ(s["items"].get<std::size_t>(), s["written"].get<std::size_t>() + s["failed"].get<std::size_t>());
    }
    EXPECT_EQ(j["items"].size(), s["written"].get<std::size_t>() + s["failed"].get<std::size_t>());
    for (const auto& o : j["outputs"]) EXPECT_TRUE(fs::exists(report.parent_path() / o.get<std::string>())) << o;
    for (const auto& item : j["items"])
      for (const auto& [name, o] : item["outputs"].items())
        EXPECT_TRUE(fs::exists(report.parent_path() / o.get<std::string>())) << o;
    seen_.push_back(command);
    return j;
  }
  const std::vector<std::string>& seen() const { return seen_; }
  std::vector<std::string> commands() const { return raw_["properties"]["command"]["enum"]; }

 private:
  nlohmann::json raw_ = nlohmann::json::parse(readText(sourceDir() / "docs" / "report.schema.json"));
  JsonSchema schema_{raw_};
  std::vector<std::string> seen_;
};

TEST(ReportSchemaValidator, CatchesViolations) {
  const JsonSchema s(nlohmann::json::parse(readText(sourceDir() / "docs" / "report.schema.json")));
  nlohmann::json good = {{"sylva_version", "1"}, {"command", "index"}, {"created_utc", "2026-01-02T03:04:05Z"},
                         {"parameters", nlohmann::json::object()}, {"items", nlohmann::json::array()},
                         {"summary", {{"items", 0}, {"written", 0}, {"failed", 0}}},
                         {"timings", {{"total_ms", 1.0}, {"stages", {{{"name", "read"}, {"ms", nullptr}}}}}},
                         {"interrupted", false}, {"outputs", {"report.json"}}};
  EXPECT_TRUE(s.validate(good).empty());
  nlohmann::json bad = good;
  bad["stageMs"] = 1;                        // camelCase key
  bad["outputs"] = {"/abs/report.json"};     // absolute output path
  bad["summary"].erase("failed");            // missing key
  bad["timings"]["stages"][0]["ms"] = "x";   // wrong type
  bad["items"] = {{{"id", "a"}, {"outputs", nlohmann::json::object()}}};  // no "error"
  EXPECT_EQ(s.validate(bad).size(), 5u);
}

TEST_F(ReportSchema, EveryCommandWritesTheSchema) {
  SchemaCheck c;
  const std::string ds = writeTwoItemDataset();
  const auto a = writeRgbNir("a");
  auto ok = [](const CliResult& r) {
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0;
  };
  ok(run({"index", "--input", a[0], a[1], "--layout", "rgb+nir", "--index", "ndvi,exg", "--out", path("index"), "-q"}));
  c.check(path("index/report.json"), "index");

  // A batch with one failed item: its error is in items[].
  ASSERT_EQ(run({"detect", "vegetation", "--input", a[0], a[1], path("x_rgb.png"), path("x_nir.png"), "--layout",
                 "rgb+nir", "--out", path("mixed"), "-q"})
                .code,
            2);
  const auto mixed = c.check(path("mixed/report.json"), "detect vegetation");
  ASSERT_EQ(mixed["items"].size(), 2u);
  EXPECT_TRUE(mixed["items"][0]["error"].is_null());
  EXPECT_TRUE(mixed["items"][1]["error"].is_string());

  ok(run({"detect", "vegetation", "--dataset", ds, "--method", "spreading", "--debug-images", "--out", path("det"), "-q"}));
  c.check(path("det/report.json"), "detect vegetation");
  ok(run({"eval", "vegetation", "--dataset", ds, "--pred", path("det"), "-q"}));
  c.check(path("det/eval.json"), "eval vegetation");
  ok(run({"eval", "vegetation", "--dataset", ds, "--methods", "index:ndvi,seed", "--out", path("methods"), "-q"}));
  c.check(path("methods/eval.json"), "eval vegetation");

  ok(run({"synth", "--size", "48x32", "--out", path("synth"), "-q"}));
  c.check(path("synth/report.json"), "synth");
  ok(run({"synth", "scene", "--preset", "campus", "--sensors", "camera", "--size", "48x32", "--out", path("scene"), "-q"}));
  c.check(path("scene/report.json"), "synth scene");
  // The camera-only scene takes the terrain classifier's 2D-only path (a tiny vocabulary: 24 keypoints).
  ok(run({"train", "terrain", "--dataset", "sim:" + path("scene"), "--classifier", "multiclass", "--set",
          "terrain.siftWords=8", "--set", "terrain.grid.log2C.end=1", "--set", "terrain.grid.log2Gamma.end=-5",
          "--out", path("terrain.json"), "-q"}));
  ok(run({"classify", "terrain", "--model", path("terrain.json"), "--dataset", "sim:" + path("scene"), "--out",
          path("terrain"), "-q"}));
  c.check(path("terrain/report.json"), "classify terrain");
  ok(run({"eval", "terrain", "--dataset", "sim:" + path("scene"), "--pred", path("terrain"), "-q"}));
  c.check(path("terrain/eval.json"), "eval terrain");
  ok(run({"relight", "--dataset", ds, "--effects", "under,shadow", "--out", path("relit"), "-q"}));
  c.check(path("relit/report.json"), "relight");
  ok(run({"demo", "--size", "48x32", "--out", path("demo"), "-q"}));
  c.check(path("demo/report.json"), "demo");
  c.check(path("demo/eval.json"), "demo");

  ok(run({"segment", "--input", a[0], "--out", path("seg"), "-q"}));
  c.check(path("seg/report.json"), "segment");
  ok(run({"features", "color", "--input", a[0], "--out", path("color"), "-q"}));
  c.check(path("color/report.json"), "features color");
  ok(run({"features", "texture", "--input", a[0], "--regions", "blocks", "--cell", "4", "--out", path("tex"), "-q"}));
  c.check(path("tex/report.json"), "features texture");
  ok(run({"train", "spreading", "--dataset", "synthetic:" + path("synth"), "--tau-up", "0.4", "--tau-low", "0.2",
          "--eta-up", "0.95", "--eta-low", "0.9", "--learn", "thresholds", "--out", path("trained"), "-q"}));
  c.check(path("trained/report.json"), "train spreading");

  writeOakland("a.xyz_label_conf", 1);
  writeOakland("b.xyz_label_conf", 2);
  const std::string oak = "oakland:" + path("oak");
  ok(run({"train", "structure", "--dataset", oak, "--samples-per-class", "500", "--trees", "8", "--out", path("model"),
          "-q"}));
  c.check(path("model/report.json"), "train structure");
  ok(run({"classify", "cloud", "--method", "structure", "--model", path("model"), "--dataset", oak, "--out",
          path("classes"), "-q"}));
  c.check(path("classes/report.json"), "classify cloud");
  ok(run({"eval", "cloud", "--dataset", oak, "--pred", path("classes"), "-q"}));
  c.check(path("classes/eval.json"), "eval cloud");

  {
    // A tiny camera + lidar frame: four points in front of a 64 x 48 camera (KITTI odometry calib).
    std::ofstream(path("calib.txt")) << "P2: 50 0 32 0 0 50 24 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0 0\n";
    const float pts[16] = {5, 0, 0, 1, 6, 1, 0.5f, 1, 7, -1, -0.5f, 1, 8, 0.5f, 0.2f, 1};
    std::ofstream(path("scan.bin"), std::ios::binary).write(reinterpret_cast<const char*>(pts), sizeof pts);
    cv::imwrite(path("frame.png"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(40, 120, 60)));
    ok(run({"project", "--cloud", path("scan.bin"), "--image", path("frame.png"), "--calib", path("calib.txt"), "--out",
            path("proj"), "-q"}));
    c.check(path("proj/report.json"), "project");
    ok(run({"map", "--cloud", path("scan.bin"), "--resolution", "1", "--length", "20", "--out", path("map"), "-q"}));
    c.check(path("map/report.json"), "map");
    ok(run({"report", "--runs", path("map"), path("proj"), "--out", path("html"), "-q"}));
    c.check(path("html/report.json"), "report");
  }
  // A small textured image with a slanted-plane disparity, a third of it missing.
  {
    cv::Mat img(24, 32, CV_8UC3), disp(24, 32, CV_32FC1);
    cv::randu(img, 0, 255);
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 32; ++x) disp.at<float>(y, x) = (x + y) % 3 == 0 ? 0.0f : 10.0f + 0.1f * x;
    ASSERT_TRUE(cv::imwrite(path("dimg.png"), img));
    ASSERT_TRUE(cv::imwrite(path("disp.tiff"), disp));
  }
  ok(run({"depth", "correct", "--image", path("dimg.png"), "--disparity", path("disp.tiff"), "--out", path("depth"), "-q"}));
  c.check(path("depth/report.json"), "depth correct");
  ok(run({"eval", "depth", "--pred", path("depth/disparity.tiff"), "--truth", path("disp.tiff"), "--image", path("dimg.png"),
          "-q"}));
  c.check(path("depth/eval.json"), "eval depth");

  // Every command of the schema was run.
  for (const std::string& command : c.commands())
    EXPECT_NE(std::find(c.seen().begin(), c.seen().end(), command), c.seen().end()) << command << " not checked";
}

}  // namespace
}  // namespace sylva::test
