// sylva train multicam / detect vegetation --method multicam / eval vegetation on sim: / bench
// multicam, end to end on a small simulated look-down MultiCam run, with a held-out seed for the
// quality floor, and the bad-input paths of issue 16 (PMD samples of the wrong size, a missing
// flat-ground reference, a reference from another pose).
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <regex>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;

class MultiCamCli : public CliTest {
 protected:
  // Renders one look-down run (forest-trail, yaw 30 deg towards the trail edge) with its reference.
  void render(const std::string& out, int seed, int frames) const {
    const CliResult r = run({"synth", "scene", "--preset", "forest-trail", "--seed", std::to_string(seed), "--sensors",
                             "multicam", "--setup", "look-down", "--yaw", "30", "--ground-reference", "1", "--frames",
                             std::to_string(frames), "--step", "3", "--out", path(out), "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
};

TEST_F(MultiCamCli, TrainsDetectsEvaluatesAndBenchesOnAHeldOutSeed) {
  render("train", 21, 2);
  render("test", 22, 1);
  ASSERT_TRUE(fs::exists(path("train/multicam_ground_reference.tiff")));
  CliResult r = run({"train", "multicam", "--dataset", "sim:" + path("train"), "--preset", "spatial-utexf-hi", "--out",
                     path("model.json"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json model = readJson(path("model.json"));
  EXPECT_EQ(model["format"], "sylva-multicam-model");
  EXPECT_EQ(model["features"].size(), 8u);  // ndvi, brightness, s_smooth, p_noise, u_texf, 3 x HI
  r = run({"detect", "vegetation", "--method", "multicam", "--model", path("model.json"), "--dataset",
           "sim:" + path("test"), "--out", path("out"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"0000_mask.png", "0000_score.tiff", "0000_overlay.png", "0000_points.ply", "report.json"})
    EXPECT_TRUE(fs::exists(path(std::string("out/") + f))) << f;
  const cv::Mat mask = cv::imread(path("out/0000_mask.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(mask.size(), cv::Size(640, 480));  // the colour image, not the 64 x 48 PMD grid
  r = run({"eval", "vegetation", "--dataset", "sim:" + path("test"), "--pred", path("out"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json ev = readJson(path("out/eval.json"));
  const nlohmann::json& pooled = ev["metrics"]["pooled"];
  const double balanced = 0.5 * (pooled["recall"].get<double>() + pooled["tnr"].get<double>());
  // Floor: one unseen frame, classifier trained on two frames of another seed. Vegetation and the
  // trail separate in NDVI; 0.85 leaves room for the small training set, far above chance (0.5).
  EXPECT_GE(balanced, 0.85) << pooled.dump();
  EXPECT_TRUE(ev.contains("per_class"));
  r = run({"bench", "multicam", "--dataset", "sim:" + path("test"), "--model", path("model.json"), "--repeat", "1",
           "--threads", "2", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json bench = nlohmann::json::parse(r.out);
  EXPECT_GT(bench["median_ms"].get<double>(), 0.0);
  EXPECT_GT(bench["ratio_to_reference"].get<double>(), 0.0);
  EXPECT_TRUE(bench["stages"].contains("texture"));
  // The ch. 3 baselines train and run on the same data.
  for (const char* method : {"pixel-svm", "ndvi"}) {
    r = run({"train", "multicam", "--dataset", "sim:" + path("train"), "--method", method, "--out",
             path(std::string(method) + ".json"), "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
    r = run({"detect", "vegetation", "--method", "multicam", "--model", path(std::string(method) + ".json"),
             "--dataset", "sim:" + path("test"), "--out", path(std::string("out-") + method), "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
}

TEST_F(MultiCamCli, BadInputGivesOneErrorLineNamingTheFileAndNoOutput) {
  render("run", 23, 1);
  CliResult r = run({"train", "multicam", "--dataset", "sim:" + path("run"), "--out", path("model.json"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto detect = [&](const std::string& out) {
    return run({"detect", "vegetation", "--method", "multicam", "--model", path("model.json"), "--dataset",
                "sim:" + path("run"), "--out", path(out), "-q"});
  };
  // A reference from another pose.
  const std::string yaml = path("run/multicam_ground_reference.yaml");
  const std::string original = readText(yaml);
  std::ofstream(yaml) << std::regex_replace(original, std::regex("pitch_deg: [0-9.]+"), "pitch_deg: 12");
  r = detect("pose");
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("multicam_ground_reference.tiff"), std::string::npos) << r.err;
  EXPECT_NE(r.errorLines()[0].find("another pose"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("pose/0000_mask.png")));
  std::ofstream(yaml) << original;
  // A missing reference.
  fs::rename(path("run/multicam_ground_reference.tiff"), path("reference.tiff"));
  r = detect("missing");
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("multicam_ground_reference.tiff: missing flat-ground reference"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(path("missing/0000_mask.png")));
  fs::rename(path("reference.tiff"), path("run/multicam_ground_reference.tiff"));
  // A calibration without the mount (height / pitch) the 3D points need.
  const std::string calib = path("run/multicam_calib.yaml");
  const std::string calibText = readText(calib);
  std::ofstream(calib) << calibText.substr(0, calibText.find("mount:"));
  r = detect("mount");
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("multicam_calib.yaml: no MultiCam mount"), std::string::npos) << r.err;
  std::ofstream(calib) << calibText;
  // PMD samples of the wrong size.
  cv::imwrite(path("run/multicam_0000_pmd_a1.tiff"), cv::Mat(24, 32, CV_32F, cv::Scalar(100)));
  r = detect("size");
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("multicam_0000_pmd_a"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("size/0000_mask.png")));
  // Usage errors name the option.
  r = run({"detect", "vegetation", "--method", "multicam", "--dataset", "sim:" + path("run"), "--out", path("u")});
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("--model"), std::string::npos);
  r = run({"train", "multicam", "--dataset", "sim:" + path("run"), "--features", "ndvi,colour", "--out", path("m2.json")});
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("--features"), std::string::npos);
}

}  // namespace
}  // namespace sylva::test
