// `sylva segment` and `sylva bench segment`, run as a user would run them.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class SegmentCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sylva-segment-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = "\"" + sylva::test::cliPath().string() + "\" " + args + " >\"" +
                            out.string() + "\" 2>\"" + err.string() + "\"";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  }

  // Three flat colour pieces side by side, 60x20.
  fs::path writePieces(const std::string& name) {
    cv::Mat img(20, 60, CV_8UC3, cv::Scalar(10, 200, 30));
    img.colRange(20, 40).setTo(cv::Scalar(200, 20, 40));
    img.colRange(40, 60).setTo(cv::Scalar(30, 40, 220));
    const fs::path p = dir_ / name;
    EXPECT_TRUE(cv::imwrite(p.string(), img));
    return p;
  }

  fs::path dir_;
};

TEST_F(SegmentCli, WritesLabelsBoundariesAndReport) {
  const fs::path in = writePieces("pieces.png");
  const fs::path out = dir_ / "out";
  const CliRun r = run("--quiet segment --input \"" + in.string() + "\" --sigma 0 --k 10 --min-size 0 --out \"" +
                    out.string() + "\"");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat labels = cv::imread((out / "pieces_labels.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat bounds = cv::imread((out / "pieces_boundaries.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(labels.empty());
  ASSERT_FALSE(bounds.empty());
  EXPECT_EQ(labels.size(), cv::Size(60, 20));
  EXPECT_EQ(bounds.size(), cv::Size(60, 20));
  // Three pieces -> three distinct colours, constant inside each piece.
  EXPECT_EQ(labels.at<cv::Vec3b>(5, 5), labels.at<cv::Vec3b>(15, 15));
  EXPECT_NE(labels.at<cv::Vec3b>(5, 5), labels.at<cv::Vec3b>(5, 25));
  EXPECT_NE(labels.at<cv::Vec3b>(5, 25), labels.at<cv::Vec3b>(5, 45));
  // Boundary overlay: red at the piece border, the image elsewhere.
  EXPECT_EQ(bounds.at<cv::Vec3b>(10, 19), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(bounds.at<cv::Vec3b>(10, 5), cv::Vec3b(10, 200, 30));
  const nlohmann::json report = nlohmann::json::parse(slurp(out / "report.json"));
  ASSERT_EQ(report["items"].size(), 1u);
  EXPECT_EQ(report["items"][0]["segments"], 3);
  EXPECT_EQ(report["parameters"]["segmentation"]["k"], 10.0);
  EXPECT_EQ(report["items"][0]["timings"]["stages"][1]["name"], "segment");
}

TEST_F(SegmentCli, MissingInputIsOneErrorLineAndNoOutput) {
  const fs::path missing = dir_ / "nope.png";
  const fs::path out = dir_ / "out";
  const CliRun r = run("segment --input \"" + missing.string() + "\" --out \"" + out.string() + "\"");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.err.rfind("sylva: error: " + missing.string() + ": ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out / "report.json"));
  EXPECT_FALSE(fs::exists(out / "nope_labels.png"));
}

TEST_F(SegmentCli, BatchSkipsTheBadImageAndFinishesTheRest) {
  const fs::path good = writePieces("good.png");
  const fs::path bad = dir_ / "bad.png";
  std::ofstream(bad) << "not a png";
  const fs::path out = dir_ / "out";
  const CliRun r = run("--quiet segment --input \"" + bad.string() + "\" --input \"" + good.string() +
                    "\" --out \"" + out.string() + "\"");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("sylva: error: " + bad.string() + ": ", 0), 0u) << r.err;
  EXPECT_TRUE(fs::exists(out / "good_labels.png"));
  EXPECT_FALSE(fs::exists(out / "bad_labels.png"));
  const nlohmann::json report = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(report["summary"]["failed"], 1);
}

TEST_F(SegmentCli, BadParameterNamesTheOption) {
  const fs::path in = writePieces("p.png");
  const CliRun r = run("segment --input \"" + in.string() + "\" --connectivity 6 --out \"" +
                    (dir_ / "o").string() + "\"");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.err.rfind("sylva: error: --connectivity: ", 0), 0u) << r.err;
}

TEST_F(SegmentCli, BenchPrintsOneJsonObject) {
  const fs::path in = writePieces("b.png");
  const CliRun r = run("bench segment --input \"" + in.string() + "\" --repeat 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // throws if not exactly one object
  EXPECT_EQ(j["stage"], "segment");
  EXPECT_EQ(j["width"], 60);
  EXPECT_EQ(j["height"], 20);
  EXPECT_GE(j["threads"].get<int>(), 1);  // --threads 0 (default) = all cores
  EXPECT_GT(j["median_ms"].get<double>(), 0.0);
  EXPECT_EQ(j["reference"]["name"], "opencv_ximgproc_graphsegmentation");
  EXPECT_GT(j["reference"]["median_ms"].get<double>(), 0.0);
  EXPECT_EQ(j["segments"], j["reference"]["segments"]);  // same algorithm, same parameters
}

TEST_F(SegmentCli, CwfidLayoutSegmentsRedAndNir) {
  SYLVA_REQUIRE_DATA("cwfid");
  const fs::path in = sylva::test::dataPath("cwfid") / "images" / "002_image.png";
  const fs::path out = dir_ / "out";
  const CliRun r = run("--quiet segment --input \"" + in.string() + "\" --layout cwfid --pyramid-levels 1 --out \"" +
                    out.string() + "\"");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(report["items"][0]["channels"], nlohmann::json({"red", "nir"}));
  EXPECT_GT(report["items"][0]["segments"].get<int>(), 10);
  const cv::Mat labels = cv::imread((out / "002_labels.png").string());
  EXPECT_EQ(labels.size(), cv::Size(1296, 966));  // pyramid labels come back at full size
}

}  // namespace
