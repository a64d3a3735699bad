// End-to-end runs: CWFID (real data, metric floor), synth -> detect, and the demo.
#include "cli_support.hpp"

namespace sylva::test {
namespace {

using CliData = CliTest;
namespace fs = std::filesystem;

// Issue 2: NDVI > 0.3 reaches mean IoU >= 0.82 on the 40 CWFID images, via the documented
// command pair.
TEST_F(CliData, CwfidNdviDetectThenEvalReachesIouFloor) {
  SYLVA_REQUIRE_DATA("cwfid");
  const std::string spec = "cwfid:" + dataPath("cwfid").string();
  const CliResult d = run({"detect", "vegetation", "--dataset", spec, "--method", "index", "--index", "ndvi",
                           "--threshold", "0.3", "--out", path("OUT"), "--quiet"});
  ASSERT_EQ(d.code, 0) << d.err;
  const CliResult e = run({"eval", "vegetation", "--dataset", spec, "--pred", path("OUT"), "--out", path("OUT")});
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json ev = readJson(path("OUT/eval.json"));
  EXPECT_EQ(ev["count"].get<int>(), 40);
  ASSERT_EQ(ev["metrics"]["per_item"].size(), 40u);
  const double meanIou = ev["metrics"]["mean"]["iou"].get<double>();
  EXPECT_GE(meanIou, 0.82) << e.out;
  // detect's own report carries the same metrics (in-process, before the masks are re-read).
  const nlohmann::json rep = readJson(path("OUT/report.json"));
  EXPECT_NEAR(rep["metrics"]["mean"]["iou"].get<double>(), meanIou, 1e-12);
  EXPECT_EQ(rep["items"].size(), 40u);
}

TEST_F(CliData, SynthOutputIsADataset) {
  const CliResult s = run({"synth", "--out", path("scenes"), "--count", "2", "--lighting", "shadow", "--size",
                           "96x64", "--active-nir", "--seed", "3"});
  ASSERT_EQ(s.code, 0) << s.err;
  ASSERT_TRUE(fs::exists(path("scenes/manifest.csv")));
  const CliResult d = run({"detect", "vegetation", "--dataset", "synthetic:" + path("scenes"), "--out",
                           path("out"), "--quiet"});
  ASSERT_EQ(d.code, 0) << d.err;
  const nlohmann::json rep = readJson(path("out/report.json"));
  ASSERT_EQ(rep["items"].size(), 2u);
  EXPECT_EQ(rep["items"][0]["group"], "shadow");
  EXPECT_EQ(rep["metrics"]["per_group"]["shadow"]["count"].get<int>(), 2);
  const cv::Mat mask = cv::imread(path("out/shadow_001_mask.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(mask.size(), cv::Size(96, 64));

  // Same seed, same scenes: the manifests and band files match byte for byte.
  ASSERT_EQ(run({"synth", "--out", path("again"), "--count", "2", "--lighting", "shadow", "--size", "96x64",
                 "--active-nir", "--seed", "3"})
                .code,
            0);
  EXPECT_EQ(readText(path("scenes/manifest.csv")), readText(path("again/manifest.csv")));
  for (const auto& f : fs::directory_iterator(path("scenes"))) {
    if (f.path().filename() == "report.json") continue;  // its created_utc and timings differ
    EXPECT_EQ(readText(f.path()), readText(path("again") / f.path().filename())) << f.path();
  }
}

// `sylva demo --out DIR` from a folder where no ../shared exists: baked spectra only.
TEST_F(CliData, DemoRunsWithoutSharedData) {
  fs::create_directories(path("fresh/clone"));
  const CliResult r = run({"demo", "--out", "demo-out"}, path("fresh/clone"));
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path out = path("fresh/clone/demo-out");
  const std::string summary = readText(out / "summary.txt");
  for (const char* group : {"good", "under-exposure", "over-exposure", "shining", "shadow"})
    EXPECT_NE(summary.find(group), std::string::npos) << summary;
  EXPECT_NE(r.out.find("IoU"), std::string::npos) << r.out;
  const nlohmann::json ev = readJson(out / "eval.json");
  EXPECT_EQ(ev["count"].get<int>(), 5);
  EXPECT_TRUE(ev["metrics"]["mean"]["iou"].is_number());
  EXPECT_EQ(ev["metrics"]["per_group"].size(), 5u);
  for (const char* run : {"sun/ndvi", "sun/mndvi", "sun/spreading", "led/ndvi", "led/mndvi", "led/spreading"}) {
    ASSERT_TRUE(ev["runs"].contains(run)) << run;
    EXPECT_EQ(ev["runs"][run]["metrics"]["per_item"].size(), 5u) << run;
    for (const char* id : {"good_001", "shadow_001"})
      for (const char* suffix : {"_mask.png", "_score.tiff", "_overlay.png"})
        EXPECT_TRUE(fs::exists(out / run / (std::string(id) + suffix))) << run << " " << id << suffix;
    EXPECT_TRUE(fs::exists(out / run / "eval.json")) << run;
  }
  EXPECT_TRUE(fs::exists(out / "led" / "scenes" / "manifest.csv"));
  EXPECT_TRUE(fs::exists(out / "report.json"));
  // The tour's point: the spreading detector beats the NDVI threshold on the same scenes, and the
  // one page of it all is where the summary says.
  EXPECT_GT(ev["runs"]["sun/spreading"]["metrics"]["mean"]["iou"].get<double>(),
            ev["runs"]["sun/ndvi"]["metrics"]["mean"]["iou"].get<double>());
  const std::string html = readText(out / "report.html");
  EXPECT_NE(html.find("spreading"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(r.out.find("open " + fs::absolute(out / "report.html").string()), std::string::npos) << r.out;
}

}  // namespace
}  // namespace sylva::test
