// `sylva train fusion`, `sylva detect vegetation --method fusion` and `sylva eval vegetation` of
// its masks run as a user would, on
// simulator runs: a model file that another kind of model cannot pass for, the four per-item files
// (mask / known / score in the camera image, .label per scan point) with "unknown" outside the
// image of interest, a quality floor on a seed the model never saw, and bad calibrations, an image
// of the wrong size and a scan with no point in view as one error line naming the file with
// nothing written for that item.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;

class FusionCli : public CliTest {
 protected:
  // One simulator run (preset + seed) under `folder`.
  void synth(const fs::path& folder, const std::string& preset, int seed) const {
    const std::string out = (folder / (preset + "_" + std::to_string(seed))).string();
    const CliResult r = run({"synth", "scene", "--quiet", "--threads", "2", "--size", "320x240", "--seed",
                             std::to_string(seed), "--preset", preset, "--out", out});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  static void rewrite(const fs::path& file, const std::string& from, const std::string& to) {
    std::string text = readText(file);
    text = std::regex_replace(text, std::regex(from), to);
    std::ofstream(file, std::ios::trunc) << text;
  }
};

TEST_F(FusionCli, TrainDetectAndTheFourFilesOfEachItem) {
  const fs::path train = dir() / "train", test = dir() / "test";
  for (const char* preset : {"forest-trail", "off-road-tall-grass"}) {
    synth(train, preset, 21);
    synth(test, preset, 24);
  }
  const std::string model = path("fusion.json");
  CliResult r = run({"train", "fusion", "--dataset", "sim:" + train.string(), "--split", "all", "--out", model, "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json doc = readJson(model);
  EXPECT_EQ(doc["format"], "sylva-fusion-model");
  EXPECT_EQ(doc["training"]["items"].size(), 2u);
  // An existing model is not replaced without --overwrite.
  r = run({"train", "fusion", "--dataset", "sim:" + train.string(), "--split", "all", "--out", model, "-q"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;

  const std::string out = path("out");
  r = run({"detect", "vegetation", "--method", "fusion", "--model", model, "--dataset", "sim:" + test.string(),
           "--out", out, "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  double tp = 0, fp = 0, fn = 0, tn = 0;
  for (const char* run : {"forest-trail_24", "off-road-tall-grass_24"}) {
    const fs::path base = fs::path(out) / run / "0000";
    const cv::Mat mask = cv::imread(base.string() + "_mask.png", cv::IMREAD_UNCHANGED);
    const cv::Mat known = cv::imread(base.string() + "_known.png", cv::IMREAD_UNCHANGED);
    const cv::Mat score = cv::imread(base.string() + "_score.tiff", cv::IMREAD_UNCHANGED);
    const cv::Mat truth = cv::imread((test / run / "camera_0000_truth.png").string(), cv::IMREAD_GRAYSCALE);
    ASSERT_EQ(mask.type(), CV_8UC1);
    ASSERT_EQ(score.type(), CV_32FC1);
    ASSERT_EQ(known.size(), cv::Size(320, 240));
    EXPECT_EQ(cv::imread(base.string() + "_overlay.png").size(), cv::Size(320, 240));
    const int inside = cv::countNonZero(known);
    EXPECT_GT(inside, 0.1 * 320 * 240);
    EXPECT_LT(inside, 0.9 * 320 * 240);  // the sky and the near field are outside the lidar's view
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x) {
        const bool k = known.at<std::uint8_t>(y, x) != 0;
        // Outside the image of interest: unknown = mask 0 and score NaN.
        EXPECT_EQ(std::isnan(score.at<float>(y, x)), !k) << run << " " << x << "," << y;
        if (!k) {
          EXPECT_EQ(mask.at<std::uint8_t>(y, x), 0);
          continue;
        }
        const bool p = mask.at<std::uint8_t>(y, x) != 0, t = truth.at<std::uint8_t>(y, x) != 0;
        (p ? (t ? tp : fp) : (t ? fn : tn)) += 1;
      }
    const std::vector<std::uint32_t> labels = io::readLabelFile(base.string() + ".label", -1);
    const auto scanBytes = fs::file_size(test / run / "lidar_0000.bin");
    ASSERT_EQ(labels.size() * 16, scanBytes);  // one label per x y z intensity point
    std::size_t seen = 0;
    for (std::uint32_t l : labels) {
      EXPECT_TRUE(l == 0 || l == 1 || l == 65535) << l;
      seen += l != 65535;
    }
    EXPECT_GT(seen, 1000u);
  }
  // A floor on a seed the model never saw (two presets, two training frames): the simulator test
  // of the library (tests/vegetation) measures the full protocol.
  const double balanced = 0.5 * (tp / (tp + fn) + tn / (tn + fp));
  EXPECT_GE(balanced, 0.75);
  // eval vegetation scores the same pixels: inside <id>_known.png only, with balanced_accuracy.
  r = run({"eval", "vegetation", "--dataset", "sim:" + test.string(), "--pred", out, "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json ev = readJson(fs::path(out) / "eval.json");
  EXPECT_NEAR(ev["balanced_accuracy"].get<double>(), balanced, 1e-9);
  EXPECT_NEAR(ev["metrics"]["pooled"]["balanced_accuracy"].get<double>(), balanced, 1e-9);
  EXPECT_EQ(ev["metrics"]["pooled"]["tp"].get<double>(), tp);
  EXPECT_EQ(ev["metrics"]["pooled"]["tn"].get<double>(), tn);
  const nlohmann::json rep = readJson(fs::path(out) / "report.json");
  EXPECT_EQ(rep["summary"]["written"], 2);

  // bench fusion: one JSON object with the per-stage medians and the same-run reference.
  r = run({"bench", "fusion", "--dataset", "sim:" + test.string(), "--model", model, "--repeat", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json bench = nlohmann::json::parse(r.out);
  EXPECT_EQ(bench["width"], 320);
  EXPECT_GT(bench["median_ms"].get<double>(), 0.0);
  for (const char* stage : {"projection", "segmentation", "colour", "structure", "classify"})
    EXPECT_TRUE(bench["stages"].contains(stage)) << stage;
  EXPECT_GT(bench["reference"]["median_ms"].get<double>(), 0.0);
  EXPECT_EQ(rep["point_classes"], nlohmann::json({"vegetation", "other"}));
}

TEST_F(FusionCli, OtherModelsAndBadItemsAreRefused) {
  const fs::path good = dir() / "good";
  synth(good, "forest-trail", 21);
  const std::string model = path("fusion.json");
  ASSERT_EQ(run({"train", "fusion", "--dataset", "sim:" + good.string(), "--split", "all", "--out", model, "-q"}).code, 0);
  // Another kind of model document is named as such.
  std::ofstream(path("cloud.json")) << R"({"format": "sylva-cloud-model", "version": 1, "method": "structure"})";
  CliResult r = run({"detect", "vegetation", "--method", "fusion", "--model", path("cloud.json"), "--dataset",
                     "sim:" + good.string(), "--out", path("o1"), "-q"});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("not a fusion model"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("o1")));
  r = run({"detect", "vegetation", "--method", "fusion", "--dataset", "sim:" + good.string(), "--out", path("o2")});
  EXPECT_EQ(r.code, 64) << r.err;

  // Bad items beside a good one: each gives one line naming its file and leaves nothing.
  const fs::path bad = dir() / "bad";
  const fs::path src = good / "forest-trail_21";
  fs::create_directories(bad);
  for (const char* name : {"a_good", "b_missing", "c_nan", "d_singular", "e_size", "f_view"})
    fs::copy(src, bad / name, fs::copy_options::recursive);
  // Missing keys: no transform in either calibration file.
  rewrite(bad / "b_missing/calib.txt", "Tr_velo_to_cam:[^\n]*\n", "");
  rewrite(bad / "b_missing/calib.txt", "Tr:[^\n]*\n", "");
  std::ofstream(bad / "b_missing/transforms.yaml", std::ios::trunc) << "# emptied\nother: 1\n";
  rewrite(bad / "c_nan/calib.txt", "Tr_velo_to_cam: \\S+", "Tr_velo_to_cam: nan");
  // A singular rotation: every rotation entry 0, translations kept.
  rewrite(bad / "d_singular/calib.txt",
          "Tr_velo_to_cam: \\S+ \\S+ \\S+ (\\S+) \\S+ \\S+ \\S+ (\\S+) \\S+ \\S+ \\S+ (\\S+)",
          "Tr_velo_to_cam: 0 0 0 $1 0 0 0 $2 0 0 0 $3");
  rewrite(bad / "e_size/camera_info.yaml", "image_width: 320", "image_width: 640");
  // No point in view: the camera 10 km behind the lidar along its optical axis.
  rewrite(bad / "f_view/calib.txt", "(Tr_velo_to_cam:( \\S+){11}) \\S+", "$1 -1.0e+04");
  rewrite(bad / "f_view/transforms.yaml", "z: -?[0-9.]+e[-+][0-9]+\n*$", "z: -1.0e+04\n");
  const std::string out = path("obad");
  r = run({"detect", "vegetation", "--method", "fusion", "--model", model, "--dataset", "sim:" + bad.string(), "--out",
           out, "-q"});
  EXPECT_EQ(r.code, 2) << r.err;
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 5u) << r.err;
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"b_missing/", "calibration"}, {"c_nan/calib.txt", "non-finite"}, {"d_singular/calib.txt", "rotation"},
      {"e_size/camera_0000_rgb.png", "640x240"}, {"f_view/lidar_0000.bin", "no scan point"}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(lines[i].rfind("sylva: error: " + (bad / expected[i].first).string(), 0), 0u) << lines[i];
    EXPECT_NE(lines[i].find(expected[i].second), std::string::npos) << lines[i];
  }
  EXPECT_TRUE(fs::exists(fs::path(out) / "a_good/0000_mask.png"));
  for (const char* name : {"b_missing", "c_nan", "d_singular", "e_size", "f_view"})
    EXPECT_FALSE(fs::exists(fs::path(out) / name)) << name;
}

}  // namespace
}  // namespace sylva::test
