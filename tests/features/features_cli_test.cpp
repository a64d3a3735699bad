// The `sylva features` and `sylva bench texture` commands, run as a user would.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun runCli(const std::string& args, const fs::path& dir) {
  const fs::path errFile = dir / "stderr.txt";
  const std::string cmd = sylva::test::cliPath().string() + " " + args + " 2>" + errFile.string();
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p)) r.out += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(errFile);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  return r;
}

class FeaturesCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sylva_features_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(FeaturesCli, TextureOnCwfidWritesMapsAndReport) {
  SYLVA_REQUIRE_DATA("cwfid");
  const fs::path img = sylva::test::dataPath("cwfid") / "images" / "002_image.png";
  const fs::path out = dir_ / "tex";
  const CliRun r = runCli("features texture --input " + img.string() + " --layout cwfid --band nir --out " +
                           out.string(), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"intensity.png", "orientation.png", "turbulence.png", "confidence.png",
                        "turbulence.tiff", "confidence.tiff", "report.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const cv::Mat conf = cv::imread((out / "confidence.png").string());
  EXPECT_EQ(conf.cols, 1296);
  std::ifstream in(out / "report.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["command"], "features texture");
  EXPECT_EQ(j["regions"]["kind"], "fh_superpixels");
  EXPECT_GT(j["regions"]["count"].get<int>(), 50);
  EXPECT_EQ(j["analysis_levels"].get<int>(), 1);  // 1296 px wide: analysed at half size
  const double mean = j["texture"]["mean_confidence"].get<double>();
  EXPECT_GE(mean, 0.0);
  EXPECT_LE(mean, 1.0);
}

TEST_F(FeaturesCli, TextureBlocksAtFullSizeOnRequest) {
  SYLVA_REQUIRE_DATA("cwfid");
  const fs::path img = sylva::test::dataPath("cwfid") / "images" / "002_image.png";
  const fs::path out = dir_ / "blocks";
  const CliRun r = runCli("features texture --input " + img.string() +
                           " --layout cwfid --band nir --regions blocks --cell 16 --levels 0 --out " + out.string(),
                          dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out / "report.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["regions"]["kind"], "blocks");
  EXPECT_EQ(j["regions"]["count"].get<int>(), 81 * 61);  // ceil(1296/16) x ceil(966/16)
  EXPECT_EQ(j["analysis_levels"].get<int>(), 0);
  EXPECT_EQ(cv::imread((out / "turbulence.png").string()).cols, 1296);
}

TEST_F(FeaturesCli, TextureRejectsUnknownRegionsAndBadLevels) {
  cv::Mat bgr(40, 40, CV_8UC3, cv::Scalar(10, 20, 30));
  const fs::path img = dir_ / "small.png";
  cv::imwrite(img.string(), bgr);
  for (const char* bad : {"--regions hexagons", "--levels 9"}) {
    const fs::path out = dir_ / "bad";
    const CliRun r = runCli("features texture --input " + img.string() + " " + bad + " --out " + out.string(), dir_);
    EXPECT_NE(r.code, 0) << bad;
    EXPECT_NE(r.err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "report.json")) << bad;
  }
}

TEST_F(FeaturesCli, Chapter5MethodWritesUtexf) {
  SYLVA_REQUIRE_DATA("cwfid");
  const fs::path img = sylva::test::dataPath("cwfid") / "images" / "005_image.png";
  const CliRun r = runCli("features texture --method ch5 --input " + img.string() +
                           " --layout cwfid --out " + (dir_ / "t5").string(), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "t5" / "utexf.png"));
  EXPECT_TRUE(fs::exists(dir_ / "t5" / "unstructured.png"));
}

TEST_F(FeaturesCli, ColorOnRgbImage) {
  cv::Mat bgr(60, 80, CV_8UC3);
  cv::RNG rng(1);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  const fs::path img = dir_ / "rgb.png";
  ASSERT_TRUE(cv::imwrite(img.string(), bgr));
  const CliRun r = runCli("features color --input " + img.string() + " --layout rgb --out " +
                           (dir_ / "col").string(), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"opponent_o1.png", "opponent_o2.png", "opponent_o3.png", "opponent.tiff",
                        "hsv_quantised.png", "report.json"})
    EXPECT_TRUE(fs::exists(dir_ / "col" / f)) << f;
  std::ifstream in(dir_ / "col" / "report.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["hsv"]["histogram"].size(), 240u);
}

TEST_F(FeaturesCli, ColorNeedsGreenAndBlue) {
  SYLVA_REQUIRE_DATA("cwfid");
  const fs::path img = sylva::test::dataPath("cwfid") / "images" / "002_image.png";
  const CliRun r = runCli("features color --input " + img.string() + " --layout cwfid --out " +
                           (dir_ / "col").string(), dir_);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("features color needs red, green and blue"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "col" / "report.json"));
}

TEST_F(FeaturesCli, MissingInputAndBadOptionsFailCleanly) {
  const fs::path missing = dir_ / "nope.png";
  CliRun r = runCli("features texture --input " + missing.string() + " --out " + (dir_ / "o").string(), dir_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("sylva: error: " + missing.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o" / "report.json"));
  cv::imwrite((dir_ / "g.png").string(), cv::Mat(20, 20, CV_8UC3, cv::Scalar(9, 99, 199)));
  r = runCli("features texture --input " + (dir_ / "g.png").string() + " --omega0 0.2 --out " +
                 (dir_ / "o").string(), dir_);
  EXPECT_EQ(r.code, 64);  // an option error
  EXPECT_NE(r.err.find("--omega0"), std::string::npos) << r.err;
  r = runCli("features texture --input " + (dir_ / "g.png").string() + " --band nir --out " +
                 (dir_ / "o").string(), dir_);
  EXPECT_EQ(r.code, 64);  // an option error
  EXPECT_NE(r.err.find("--band"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o" / "report.json"));
}

TEST_F(FeaturesCli, BenchTexturePrintsOneJsonObject) {
  cv::Mat bgr(96, 128, CV_8UC3);
  cv::RNG rng(2);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  const fs::path img = dir_ / "frame.png";
  ASSERT_TRUE(cv::imwrite(img.string(), bgr));
  const CliRun r = runCli("bench texture --input " + img.string() + " --repeat 2 --threads 1 --json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["stage"], "texture");
  EXPECT_EQ(j["width"], 128);
  EXPECT_EQ(j["height"], 96);
  EXPECT_EQ(j["threads"], 1);
  EXPECT_GT(j["median_ms"].get<double>(), 0.0);
  EXPECT_EQ(j["reference"]["name"], "opencv_filter2d_gabor_bank");
  EXPECT_GT(j["reference"]["median_ms"].get<double>(), 0.0);
}

}  // namespace
