// sylva depth correct / eval depth / bench depth as a user runs them: products and reports on the
// Cones pair, bad input (one error line naming the file, nothing written), usage errors (64).
#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using DepthCli = CliTest;

const std::string kCones = "middlebury-cones/";

std::string depthDataFile(const std::string& sub) { return dataPath(sub).string(); }

// No file at all in `folder` (it may exist, created empty by the folder check).
bool depthNothingWritten(const fs::path& folder) { return !fs::exists(folder) || fs::is_empty(folder); }

TEST_F(DepthCli, CorrectsTheConesPairAndEvaluatesWithBaselines) {
  SYLVA_REQUIRE_DATA("middlebury-cones");
  const CliResult r = run({"depth", "correct", "--left", depthDataFile(kCones + "left_rgb.tif"), "--right",
                           depthDataFile(kCones + "right_rgb.tif"), "--threads", "2", "--out", path("out"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"disparity.tiff", "raw_disparity.tiff", "depth_colour.png", "regions.png", "before_after.png", "report.json"})
    EXPECT_TRUE(fs::exists(dir() / "out" / f)) << f;
  const cv::Mat d = cv::imread(path("out/disparity.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(d.type(), CV_32FC1);
  EXPECT_EQ(d.size(), cv::Size(450, 375));
  const nlohmann::json rep = readJson(dir() / "out" / "report.json");
  EXPECT_EQ(rep["command"], "depth correct");
  const auto& c = rep["items"][0]["correction"];
  EXPECT_GT(c["textured"].get<int>(), 100);
  EXPECT_GT(c["filled_pixels"].get<int>(), 0);
  EXPECT_EQ(rep["parameters"]["stereo"]["matcher"], "bm");

  const CliResult e = run({"eval", "depth", "--pred", path("out/disparity.tiff"), "--truth", depthDataFile(kCones + "disp_left.tif"),
                           "--mask", depthDataFile(kCones + "occlusion.png"), "--baselines", "--left", depthDataFile(kCones + "left_rgb.tif"),
                           "--right", depthDataFile(kCones + "right_rgb.tif"), "-q"});
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json ev = readJson(dir() / "out" / "eval.json");
  EXPECT_EQ(ev["command"], "eval depth");
  for (const char* k : {"bad1", "bad2", "bad1_nonocc", "mae", "facets_within_tolerance", "coverage"})
    EXPECT_TRUE(ev["metrics"][k].is_number()) << k;
  for (const char* b : {"bm", "sgbm", "bm_wls", "sgbm_wls"}) EXPECT_TRUE(ev["baselines"][b]["bad1"].is_number()) << b;
  // The correction of BM fills its holes: far better than raw BM with holes counted bad.
  EXPECT_LT(ev["metrics"]["bad1"].get<double>(), ev["baselines"]["bm"]["bad1"].get<double>() - 0.05);
  EXPECT_NE(e.out.find("sgbm_wls"), std::string::npos);
}

TEST_F(DepthCli, CorrectsAReducedPairOnTheInputGrid) {
  // --scale 0.5 matches and corrects Cones at 225 x 188 and writes the disparity back on the
  // 450 x 375 input grid in input pixels: scored against the full-size truth it must still beat raw
  // full-size BM (holes counted bad) at the 2 px threshold, which a map left in half-size pixels
  // (every value halved) could not.
  SYLVA_REQUIRE_DATA("middlebury-cones");
  const std::string left = depthDataFile(kCones + "left_rgb.tif"), right = depthDataFile(kCones + "right_rgb.tif");
  const CliResult r = run({"depth", "correct", "--left", left, "--right", right, "--matcher", "sgbm", "--scale", "0.5",
                           "--threads", "2", "--out", path("half"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat d = cv::imread(path("half/disparity.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(d.type(), CV_32FC1);
  EXPECT_EQ(d.size(), cv::Size(450, 375));
  const cv::Mat regions = cv::imread(path("half/regions.png"));
  EXPECT_EQ(regions.size(), cv::Size(450, 375));
  const nlohmann::json rep = readJson(dir() / "half" / "report.json");
  EXPECT_DOUBLE_EQ(rep["parameters"]["stereo"]["scale"].get<double>(), 0.5);
  EXPECT_EQ(rep["parameters"]["stereo"]["processingWidth"], 225);
  EXPECT_EQ(rep["parameters"]["stereo"]["numDisparities"], 32);
  EXPECT_EQ(rep["items"][0]["width"], 450);
  const CliResult e = run({"eval", "depth", "--pred", path("half/disparity.tiff"), "--truth",
                           depthDataFile(kCones + "disp_left.tif"), "--baselines", "--left", left, "--right", right, "-q"});
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json ev = readJson(dir() / "half" / "eval.json");
  EXPECT_GT(ev["metrics"]["coverage"].get<double>(), 0.95);
  EXPECT_LT(ev["metrics"]["bad2"].get<double>(), ev["baselines"]["bm"]["bad2"].get<double>());
}

TEST_F(DepthCli, CorrectsAGivenDisparityWithItsInvalidValue) {
  SYLVA_REQUIRE_DATA("middlebury-stereo");
  // Teddy's 8-bit truth (s = 4) with the 0 = unknown pixels: a given disparity with holes.
  const std::string teddy = "middlebury-stereo/teddy/";
  const CliResult r = run({"depth", "correct", "--image", depthDataFile(teddy + "imL.png"), "--disparity",
                           depthDataFile(teddy + "groundtruth.png"), "--scale", "4", "--invalid", "255", "--out", path("t"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat raw = cv::imread(path("t/raw_disparity.tiff"), cv::IMREAD_UNCHANGED);
  const cv::Mat cor = cv::imread(path("t/disparity.tiff"), cv::IMREAD_UNCHANGED);
  EXPECT_GT(cv::countNonZero(cor == cor), cv::countNonZero(raw == raw));  // NaN != NaN: fewer unknowns
  // An 8-bit disparity without its scale is refused, naming the file.
  const CliResult noScale = run({"depth", "correct", "--image", depthDataFile(teddy + "imL.png"), "--disparity",
                                 depthDataFile(teddy + "groundtruth.png"), "--out", path("t2")});
  EXPECT_EQ(noScale.code, 1);
  ASSERT_EQ(noScale.errorLines().size(), 1u) << noScale.err;
  EXPECT_NE(noScale.errorLines()[0].find("groundtruth.png"), std::string::npos);
  EXPECT_TRUE(depthNothingWritten(dir() / "t2"));
}

TEST_F(DepthCli, CorrectsADepthMapAsInverseDepth) {
  SYLVA_REQUIRE_DATA("middlebury-cones");
  // Cones' truth as a metric depth map Z = fB / d (fB = 3740 px x 0.16 m, made up), a third removed.
  const cv::Mat d = cv::imread(depthDataFile(kCones + "disp_left.tif"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(d.type(), CV_32FC1);
  cv::Mat z(d.size(), CV_32FC1, cv::Scalar(0.0f));
  int known = 0;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      if (d.at<float>(y, x) > 0 && (x + 2 * y) % 3 != 0) z.at<float>(y, x) = 598.4f / d.at<float>(y, x), ++known;
  ASSERT_TRUE(cv::imwrite(path("depth_in.tiff"), z));
  const CliResult r = run({"depth", "correct", "--image", depthDataFile(kCones + "left_rgb.tif"), "--depth",
                           path("depth_in.tiff"), "--out", path("z"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat out = cv::imread(path("z/depth.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(out.type(), CV_32FC1);
  EXPECT_TRUE(fs::exists(dir() / "z" / "raw_depth.tiff"));
  // Holes filled, and the filled depths are metric depths of the scene (Cones: about 10..120 m
  // for this made-up fB): within 5 % of the truth on most of the removed pixels.
  int filled = 0, close = 0;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      if (!(d.at<float>(y, x) > 0) || (x + 2 * y) % 3 != 0) continue;
      const float v = out.at<float>(y, x);
      if (!std::isfinite(v)) continue;
      ++filled;
      const float truth = 598.4f / d.at<float>(y, x);
      close += std::abs(v - truth) <= 0.05f * truth;
    }
  EXPECT_GT(filled, known / 3);
  EXPECT_GT(close, 0.9 * filled);
  EXPECT_GT(readJson(dir() / "z" / "report.json")["parameters"]["focalBaseline"].get<double>(), 0.0);
  // --fb is for depth maps only.
  EXPECT_EQ(run({"depth", "correct", "--image", depthDataFile(kCones + "left_rgb.tif"), "--disparity",
                 path("depth_in.tiff"), "--fb", "500", "--out", path("z2")})
                .code,
            64);
}

TEST_F(DepthCli, BadInputGivesOneErrorLineAndWritesNothing) {
  SYLVA_REQUIRE_DATA("middlebury-cones");
  SYLVA_REQUIRE_DATA("middlebury-stereo");
  const std::string left = depthDataFile(kCones + "left_rgb.tif");
  const auto expectRefused = [&](const std::vector<std::string>& args, const std::string& file, const std::string& out) {
    std::vector<std::string> full = {"depth", "correct"};
    full.insert(full.end(), args.begin(), args.end());
    full.insert(full.end(), {"--out", path(out)});
    const CliResult r = run(full);
    SCOPED_TRACE(out);
    EXPECT_EQ(r.code, 1) << r.err;
    ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
    EXPECT_EQ(r.errorLines()[0].rfind("sylva: error: " + file + ": ", 0), 0u) << r.errorLines()[0];
    EXPECT_TRUE(depthNothingWritten(dir() / out));
  };
  // Views of different sizes (tsukuba's right view is 384x288).
  const std::string smallRight = depthDataFile("middlebury-stereo/tsukuba/imR.png");
  expectRefused({"--left", left, "--right", smallRight}, smallRight, "sizes");
  // A colour image given as disparity.
  const std::string colour = depthDataFile("middlebury-stereo/teddy/imL.png");
  expectRefused({"--image", left, "--disparity", colour, "--scale", "4"}, colour, "colour");
  // A disparity of another size.
  const std::string tsukubaTruth = depthDataFile("middlebury-stereo/tsukuba/groundtruth.bmp");
  expectRefused({"--image", left, "--disparity", tsukubaTruth, "--scale", "16"}, tsukubaTruth, "size");
  // All invalid.
  const std::string zeros = path("zeros.tiff");
  ASSERT_TRUE(cv::imwrite(zeros, cv::Mat(375, 450, CV_32FC1, cv::Scalar(0.0f))));
  expectRefused({"--image", left, "--disparity", zeros}, zeros, "zeros");
  // A processing scale that leaves too few pixels to match.
  expectRefused({"--left", left, "--right", depthDataFile(kCones + "right_rgb.tif"), "--scale", "0.02"}, left, "tiny");
  // A corrupt file.
  const std::string junk = path("junk.tiff");
  { std::ofstream(junk) << "not a tiff"; }
  expectRefused({"--image", left, "--disparity", junk}, junk, "junk");
}

TEST_F(DepthCli, UsageErrorsExit64) {
  SYLVA_REQUIRE_DATA("middlebury-cones");
  const std::string left = depthDataFile(kCones + "left_rgb.tif"), right = depthDataFile(kCones + "right_rgb.tif");
  EXPECT_EQ(run({"depth", "correct", "--left", left, "--right", right, "--matcher", "census", "--out", path("a")}).code, 64);
  EXPECT_EQ(run({"depth", "correct", "--left", left, "--out", path("b")}).code, 64);
  EXPECT_EQ(run({"depth", "correct", "--left", left, "--right", right, "--image", left, "--disparity", left, "--out",
                 path("c")})
                .code,
            64);
  EXPECT_EQ(run({"depth", "correct", "--left", left, "--right", right, "--num-disparities", "40", "--out", path("d")}).code,
            64);
  EXPECT_EQ(run({"depth", "correct", "--left", left, "--right", right, "--set", "depth.texturedFraction=3", "--out",
                 path("e")})
                .code,
            64);
  EXPECT_EQ(run({"depth", "correct", "--left", left, "--right", right, "--scale", "1.5", "--out", path("f")}).code, 64);
  EXPECT_EQ(run({"depth", "correct", "--left", left, "--right", right, "--invalid", "0", "--out", path("g")}).code, 64);
  for (const char* f : {"a", "b", "c", "d", "e", "f", "g"}) EXPECT_TRUE(depthNothingWritten(dir() / f)) << f;
}

TEST_F(DepthCli, RerunNeedsOverwrite) {
  SYLVA_REQUIRE_DATA("middlebury-cones");
  const std::vector<std::string> args = {"depth", "correct", "--image", depthDataFile(kCones + "left_rgb.tif"), "--disparity",
                                         depthDataFile(kCones + "disp_left.tif"), "--out", path("o"), "-q"};
  ASSERT_EQ(run(args).code, 0);
  EXPECT_NE(run(args).code, 0);
  std::vector<std::string> again = args;
  again.push_back("--overwrite");
  EXPECT_EQ(run(again).code, 0);
}

TEST_F(DepthCli, BenchPrintsOneJsonObjectWithTheStageTimes) {
  SYLVA_REQUIRE_DATA("middlebury-cones");
  const CliResult r = run({"bench", "depth", "--left", depthDataFile(kCones + "left_rgb.tif"), "--right", depthDataFile(kCones + "right_rgb.tif"),
                           "--repeat", "2", "--threads", "2", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* k : {"median_ms", "matcher_ms", "correction_ms", "median_cpu_ms"})
    EXPECT_GT(j[k].get<double>(), 0.0) << k;
  for (const char* s : {"segmentation", "denoise_fit", "uniform", "fill"}) EXPECT_TRUE(j["stages"][s].is_number()) << s;
  EXPECT_EQ(j["reference"]["name"], "opencv_wls_filter");
}

}  // namespace
}  // namespace sylva::test
