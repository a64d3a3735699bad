// Bad input: one "sylva: error: <file>: <problem>" line naming the file, a non-zero exit code, no
// output for the bad item, and the rest of a batch still done.
#include "cli_support.hpp"

namespace sylva::test {
namespace {

using CliErrors = CliTest;
namespace fs = std::filesystem;

// The failure contract of one bad item: non-zero exit, exactly one error line, naming `culprit`.
void expectOneItemError(const CliResult& r, const std::string& culprit) {
  EXPECT_NE(r.code, 0);
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("sylva: error: " + culprit + ": ", 0), 0u) << lines[0];
}

TEST_F(CliErrors, TruncatedPngInABatchSkipsOnlyThatItem) {
  const auto good = writeRgbNir("good"), bad = writeRgbNir("bad");
  const std::string png = readText(bad[1]);
  std::ofstream(bad[1], std::ios::binary | std::ios::trunc) << png.substr(0, png.size() / 2);

  const CliResult r = run({"detect", "vegetation", "--input", bad[0], bad[1], good[0], good[1], "--layout",
                           "rgb+nir", "--out", path("out")});
  expectOneItemError(r, bad[1]);
  EXPECT_TRUE(filesStartingWith(path("out"), "bad").empty());
  // The good item after the bad one is complete.
  for (const char* suffix : {"_mask.png", "_score.tiff", "_overlay.png"})
    EXPECT_TRUE(fs::exists(path("out/good") + suffix)) << suffix;
  const nlohmann::json rep = readJson(path("out/report.json"));
  ASSERT_EQ(rep["items"].size(), 2u);
  EXPECT_EQ(rep["items"][0]["id"], "bad");
  EXPECT_TRUE(rep["items"][0]["error"].is_string());
  EXPECT_TRUE(rep["items"][1]["error"].is_null());
  EXPECT_EQ(rep["summary"]["failed"], 1);
}

TEST_F(CliErrors, MissingNirFile) {
  const auto files = writeRgbNir("a");
  const std::string missing = path("nowhere_nir.png");
  const CliResult r = run({"detect", "vegetation", "--input", files[0], missing, "--layout", "rgb+nir",
                           "--out", path("out")});
  expectOneItemError(r, missing);
  EXPECT_TRUE(filesStartingWith(path("out"), "a_").empty());
}

TEST_F(CliErrors, MismatchedBandSizes) {
  const auto files = writeRgbNir("a", {16, 12});
  cv::imwrite(files[1], cv::Mat(12, 20, CV_8UC1, cv::Scalar(100)));
  const CliResult r = run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir",
                           "--out", path("out")});
  expectOneItemError(r, files[1]);
  EXPECT_TRUE(filesStartingWith(path("out"), "a_").empty());

  const CliResult idx = run({"index", "--input", files[0], files[1], "--layout", "rgb+nir", "--out", path("idx")});
  expectOneItemError(idx, files[1]);
  EXPECT_TRUE(filesStartingWith(path("idx"), "a_").empty());
}

TEST_F(CliErrors, UnknownLayoutListsTheKnownOnes) {
  const auto files = writeRgbNir("a");
  for (const std::string cmd : {"detect", "index"}) {
    std::vector<std::string> args = {cmd};
    if (cmd == "detect") args.push_back("vegetation");
    // Strings, not c_str() of temporaries: those would die before the loop body runs.
    const std::vector<std::string> rest = {"--input", files[0], "--layout", "bgrx",
                                           "--out", path("out")};
    args.insert(args.end(), rest.begin(), rest.end());
    const CliResult r = run(args);
    EXPECT_NE(r.code, 0);
    const auto lines = r.errorLines();
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_NE(lines[0].find("--layout"), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find("bgrx"), std::string::npos) << lines[0];
    for (const char* known : {"cwfid", "rgbn", "rgb+nir", "rgb"})
      EXPECT_NE(lines[0].find(known), std::string::npos) << lines[0];
    EXPECT_FALSE(fs::exists(path("out")));
  }
}

TEST_F(CliErrors, EmptyDirectoryAsCwfidDataset) {
  fs::create_directories(path("empty"));
  const CliResult r = run({"detect", "vegetation", "--dataset", "cwfid:" + path("empty"), "--out", path("out")});
  EXPECT_NE(r.code, 0);
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find(path("empty")), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(path("out")));
}

TEST_F(CliErrors, IndexNeedingAbsentBandNamesTheFile) {
  const auto files = writeRgbNir("a");
  const CliResult r = run({"index", "--input", files[0], "--layout", "rgb", "--index", "ndvi", "--out", path("idx")});
  expectOneItemError(r, files[0]);
  EXPECT_NE(r.errorLines()[0].find("nir"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("idx/a_ndvi.tiff")));
}

TEST_F(CliErrors, EvalWithMissingPredictionSkipsThatItem) {
  const std::string spec = writeTwoItemDataset();
  ASSERT_EQ(run({"detect", "vegetation", "--dataset", spec, "--out", path("out")}).code, 0);
  fs::remove(path("out/b_mask.png"));
  const CliResult r = run({"eval", "vegetation", "--dataset", spec, "--pred", path("out"), "--out",
                           path("out/eval.json")});
  expectOneItemError(r, path("out/b_mask.png"));
  const nlohmann::json ev = readJson(path("out/eval.json"));
  EXPECT_EQ(ev["count"].get<int>(), 1);
  ASSERT_EQ(ev["metrics"]["per_item"].size(), 1u);
  EXPECT_EQ(ev["metrics"]["per_item"][0]["id"], "a");
}

}  // namespace
}  // namespace sylva::test
