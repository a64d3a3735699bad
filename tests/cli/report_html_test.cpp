// `sylva report`: one self-contained HTML page from real run folders — tables and pictures inline,
// no script, no external URL — that renders in headless Chromium (a screenshot that is not blank,
// the tables in the rendered DOM); a folder that is not a run is one error line naming it.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using HtmlReportCli = CliTest;

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST_F(HtmlReportCli, RunsBecomeOneSelfContainedPageThatRenders) {
  // A detect + eval run and a map run.
  const std::string dataset = writeTwoItemDataset();
  ASSERT_EQ(run({"detect", "vegetation", "--dataset", dataset, "--method", "index:ndvi@0.3", "--out", path("det"), "-q"}).code, 0);
  ASSERT_EQ(run({"eval", "vegetation", "--dataset", dataset, "--pred", path("det"), "-q"}).code, 0);
  const float pts[12] = {1, 1, -1, 0, 1.2f, 1.1f, -1, 0, 1.1f, 1.2f, 0.5f, 0};
  std::ofstream(path("scan.bin"), std::ios::binary).write(reinterpret_cast<const char*>(pts), sizeof pts);
  ASSERT_EQ(run({"map", "--cloud", path("scan.bin"), "--resolution", "0.5", "--length", "4", "--out", path("map"), "-q"}).code, 0);

  const CliResult r = run({"report", "--runs", path("det"), path("map"), "--out", path("rep")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("report.html"), std::string::npos) << r.err;  // it says where to look
  const std::string html = readText(dir() / "rep" / "report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_GE(occurrences(html, "<table"), 4u);
  EXPECT_GE(occurrences(html, "src=\"data:image/png;base64,"), 3u);  // overlays and map layers
  EXPECT_NE(html.find("detect vegetation"), std::string::npos);
  EXPECT_NE(html.find(">pooled<"), std::string::npos);  // the eval.json table
  EXPECT_NE(html.find("occupancy_picture"), std::string::npos);
  // Self-contained: no script, no URL that would need a network.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex(R"((https?:|src=["']//|href=["']//|url\())")));
  const nlohmann::json rep = readJson(dir() / "rep" / "report.json");
  EXPECT_EQ(rep["command"], "report");
  EXPECT_GE(rep["items"][0]["pictures"].get<int>(), 3);

  // Rendered by headless Chromium: the screenshot is not blank and the DOM holds the tables.
  if (std::system("command -v chromium >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "chromium is not installed (scripts/setup-debian.sh installs it): the page was not rendered";
  const std::string flags =
      "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking "
      "--disable-component-update --disable-sync --user-data-dir=" + shellQuote(path("chromium-profile")) +
      " --window-size=1000,1400 ";
  const std::string url = "file://" + fs::absolute(dir() / "rep" / "report.html").string();
  ASSERT_EQ(std::system((flags + "--screenshot=" + shellQuote(path("shot.png")) + " " + shellQuote(url) + " >/dev/null 2>&1").c_str()), 0);
  const cv::Mat shot = cv::imread(path("shot.png"), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(shot.empty());
  cv::Scalar mean, stddev;
  cv::meanStdDev(shot, mean, stddev);
  EXPECT_GT(stddev[0], 20.0) << "blank page (mean grey " << mean[0] << ")";
  ASSERT_EQ(std::system((flags + "--dump-dom " + shellQuote(url) + " >" + shellQuote(path("dom.html")) + " 2>/dev/null").c_str()), 0);
  const std::string dom = readText(dir() / "dom.html");
  EXPECT_GE(occurrences(dom, "<table"), 4u);
  EXPECT_GE(occurrences(dom, "<img"), 3u);
}

TEST_F(HtmlReportCli, AFolderThatIsNotARunIsOneErrorLine) {
  fs::create_directories(dir() / "empty");
  const CliResult r = run({"report", "--runs", path("empty"), "--out", path("rep")});
  EXPECT_EQ(r.code, 1) << r.err;
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_EQ(r.errorLines()[0].rfind("sylva: error: " + path("empty") + ": ", 0), 0u) << r.errorLines()[0];
  EXPECT_FALSE(fs::exists(dir() / "rep" / "report.html"));
}

}  // namespace
}  // namespace sylva::test
