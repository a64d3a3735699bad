// Success paths of index / detect / eval on small inputs the tests write themselves.
#include <cmath>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

using CliVegetation = CliTest;
namespace fs = std::filesystem;

constexpr double kVegNdvi = (200.0 - 40.0) / (200.0 + 40.0);
constexpr double kSoilNdvi = (110.0 - 100.0) / (110.0 + 100.0);

TEST_F(CliVegetation, IndexWritesFloatTiffWithNaNAndViewablePng) {
  auto files = writeRgbNir("scene");
  // One pixel with red = nir = 0: NDVI is 0/0, must stay NaN in the TIFF and be black in the PNG.
  cv::Mat rgb = cv::imread(files[0], cv::IMREAD_UNCHANGED), nir = cv::imread(files[1], cv::IMREAD_UNCHANGED);
  rgb.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 0, 0);
  nir.at<std::uint8_t>(0, 0) = 0;
  cv::imwrite(files[0], rgb);
  cv::imwrite(files[1], nir);

  const CliResult r = run({"index", "--input", files[0], "--input", files[1], "--layout", "rgb+nir",
                           "--index", "ndvi,mndvi", "--out", path("idx")});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat tiff = cv::imread(path("idx/scene_ndvi.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(tiff.type(), CV_32FC1);
  EXPECT_TRUE(std::isnan(tiff.at<float>(0, 0)));
  EXPECT_NEAR(tiff.at<float>(5, 2), kVegNdvi, 1e-6);
  EXPECT_NEAR(tiff.at<float>(5, 12), kSoilNdvi, 1e-6);
  // MNDVI on 8-bit digital numbers, eq. 3.11 with eps = 1.
  const cv::Mat m = cv::imread(path("idx/scene_mndvi.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.type(), CV_32FC1);
  const double l = std::log(41.0);
  EXPECT_NEAR(m.at<float>(5, 2), (200.0 - l) / (200.0 + l), 1e-5);

  const cv::Mat png = cv::imread(path("idx/scene_ndvi.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_8UC3);
  EXPECT_EQ(png.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_NE(png.at<cv::Vec3b>(5, 2), png.at<cv::Vec3b>(5, 12));  // vegetation and soil differ
  EXPECT_TRUE(fs::exists(path("idx/scene_mndvi.png")));

  const nlohmann::json rep = readJson(path("idx/report.json"));
  ASSERT_EQ(rep["maps"].size(), 2u);
  EXPECT_EQ(rep["maps"][0]["index"], "ndvi");
  EXPECT_LT(rep["maps"][0]["finite_fraction"].get<double>(), 1.0);
  EXPECT_FALSE(rep["sylva_version"].get<std::string>().empty());
}

TEST_F(CliVegetation, ProgressHasAnEtaInLogsAndABarOnATerminal) {
  const auto a = writeRgbNir("a"), b = writeRgbNir("b"), c = writeRgbNir("c");
  const std::vector<std::string> args = {"detect", "vegetation", "--input", a[0], a[1], b[0], b[1], c[0], c[1],
                                         "--layout", "rgb+nir", "--method", "index", "--index", "ndvi"};
  // Not a terminal (the test captures stderr): plain lines, an ETA on all but the last.
  std::vector<std::string> plain = args;
  plain.insert(plain.end(), {"--out", path("log")});
  const CliResult r = run(plain);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("[1/3] a ... "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(", ETA "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("\r"), std::string::npos) << r.err;
  const std::size_t last = r.err.find("[3/3] c ... ");
  ASSERT_NE(last, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("ETA", last), std::string::npos) << r.err;
  // A terminal (util-linux `script` gives the command a pseudo-terminal): one line redrawn in
  // place with a bar, finished by a newline.
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "util-linux script is not installed";
  std::string cmd = shellQuote(cliPath().string());
  for (const std::string& x : args) cmd += " " + shellQuote(x);
  cmd += " --out " + shellQuote(path("tty"));
  const std::string typescript = path("tty.txt");
  const int status = std::system(("TERM=xterm script -qec " + shellQuote(cmd) + " /dev/null > " + shellQuote(typescript) +
                                  " 2>&1 < /dev/null")
                                     .c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << readText(typescript);
  const std::string tty = readText(typescript);
  EXPECT_NE(tty.find("\r\033[K[######"), std::string::npos) << tty;
  EXPECT_NE(tty.find("[####################] 3/3  100%  c"), std::string::npos) << tty;
  EXPECT_NE(tty.find("ETA "), std::string::npos) << tty;
  EXPECT_EQ(tty.find("[1/3] a ... "), std::string::npos) << tty;
}

TEST_F(CliVegetation, DetectOnFilesWritesMaskScoreOverlayAndReport) {
  const auto a = writeRgbNir("a"), b = writeRgbNir("b");
  const CliResult r = run({"detect", "vegetation", "--input", a[0], a[1], b[0], b[1], "--layout", "rgb+nir",
                           "--method", "index", "--index", "ndvi", "--threshold", "0.3", "--out", path("out")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.errorLines().empty()) << r.err;
  EXPECT_NE(r.err.find("[2/2]"), std::string::npos) << r.err;  // progress line
  for (const std::string id : {"a", "b"}) {
    const cv::Mat mask = cv::imread(path("out/" + id + "_mask.png"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(mask.type(), CV_8UC1) << id;
    EXPECT_EQ(mask.at<std::uint8_t>(3, 1), 255);
    EXPECT_EQ(mask.at<std::uint8_t>(3, 14), 0);
    EXPECT_EQ(cv::countNonZero(mask), 8 * 12);
    const cv::Mat score = cv::imread(path("out/" + id + "_score.tiff"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(score.type(), CV_32FC1);
    EXPECT_NEAR(score.at<float>(3, 1), kVegNdvi, 1e-6);
    const cv::Mat overlay = cv::imread(path("out/" + id + "_overlay.png"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(overlay.type(), CV_8UC3);
    EXPECT_EQ(overlay.size(), mask.size());
    EXPECT_GT(overlay.at<cv::Vec3b>(3, 1)[1], overlay.at<cv::Vec3b>(3, 1)[2]);  // tinted green
  }
  const nlohmann::json rep = readJson(path("out/report.json"));
  ASSERT_EQ(rep["items"].size(), 2u);
  EXPECT_DOUBLE_EQ(rep["items"][0]["threshold"].get<double>(), 0.3);
  EXPECT_EQ(rep["parameters"]["index"], "ndvi");
  EXPECT_EQ(rep["parameters"]["mode"], "fixed");
  EXPECT_TRUE(rep.contains("timings"));
  EXPECT_FALSE(rep.contains("metrics"));  // no truth given

  // --quiet silences progress.
  const CliResult q = run({"detect", "vegetation", "--input", a[0], a[1], "--layout", "rgb+nir", "--out",
                           path("out-q"), "--quiet"});
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_TRUE(q.err.empty()) << q.err;
}

// A CSV dataset with truth, detected then evaluated; the scene is separable, so every metric is 1.
TEST_F(CliVegetation, DetectThenEvalOnCsvDataset) {
  const std::string spec = writeTwoItemDataset();
  const CliResult d = run({"detect", "vegetation", "--dataset", spec, "--threshold", "otsu", "--out", path("out")});
  ASSERT_EQ(d.code, 0) << d.err;
  const nlohmann::json rep = readJson(path("out/report.json"));
  EXPECT_EQ(rep["parameters"]["mode"], "otsu");
  const double t = rep["items"][0]["threshold"].get<double>();
  EXPECT_GT(t, kSoilNdvi);
  EXPECT_LE(t, kVegNdvi);
  EXPECT_DOUBLE_EQ(rep["metrics"]["pooled"]["iou"].get<double>(), 1.0);

  const CliResult e = run({"eval", "vegetation", "--dataset", spec, "--pred", path("out"), "--out",
                           path("out/eval.json")});
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json ev = readJson(path("out/eval.json"));
  for (const char* key : {"iou", "precision", "recall", "f1", "accuracy"}) {
    EXPECT_DOUBLE_EQ(ev["metrics"]["pooled"][key].get<double>(), 1.0) << key;
    EXPECT_DOUBLE_EQ(ev["metrics"]["mean"][key].get<double>(), 1.0) << key;
  }
  ASSERT_EQ(ev["metrics"]["per_item"].size(), 2u);
  EXPECT_EQ(ev["metrics"]["per_item"][1]["id"], "b");
  EXPECT_EQ(ev["metrics"]["per_group"]["shadow"]["count"].get<int>(), 1);
  EXPECT_EQ(ev["metrics"]["per_item"][0]["tp"].get<int>(), 8 * 12);
  EXPECT_NE(e.out.find("pooled (n=2)"), std::string::npos) << e.out;  // the printed table

  // The seed rule: NDVI >= 0.9 fails everywhere, so nothing is vegetation: IoU 0, precision null.
  const CliResult s = run({"detect", "vegetation", "--dataset", spec, "--seed", "--tau", "0.9", "--out",
                           path("seed")});
  ASSERT_EQ(s.code, 0) << s.err;
  const nlohmann::json sr = readJson(path("seed/report.json"));
  EXPECT_EQ(sr["parameters"]["mode"], "seed");
  EXPECT_DOUBLE_EQ(sr["metrics"]["pooled"]["iou"].get<double>(), 0.0);
  EXPECT_TRUE(sr["metrics"]["pooled"]["precision"].is_null());
}

}  // namespace
}  // namespace sylva::test
