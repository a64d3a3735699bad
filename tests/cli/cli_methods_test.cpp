// Method specs in the CLI: `detect vegetation --method SPEC [--debug-images]` and
// `eval vegetation --methods A,B,... --protocol superpixel|pixel`, success and bad-spec paths.
#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;

class CliMethods : public CliTest {
 protected:
  // `sylva detect vegetation` on the rgb+nir pair `files` with `extra` options, into `out`.
  CliResult detectOn(const std::vector<std::string>& files, const std::vector<std::string>& extra,
                     const std::string& out) const {
    std::vector<std::string> args = {"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir"};
    args.insert(args.end(), extra.begin(), extra.end());
    args.push_back("--out");
    args.push_back(out);
    return run(args);
  }
};

// The failure contract of a bad option or file: exactly one error line containing `words`, exit 64
// (usage) when it names an option, 1 when it names a file, and nothing written at `output`.
void expectUsageError(const CliResult& r, const std::vector<std::string>& words, const fs::path& output) {
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(r.code, lines[0].rfind("sylva: error: -", 0) == 0 ? 64 : 1) << lines[0];
  for (const std::string& w : words) EXPECT_NE(lines[0].find(w), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(output)) << output;
}

TEST_F(CliMethods, DetectWithASpecAndDebugImages) {
  const auto a = writeRgbNir("a");
  const CliResult r = run({"detect", "vegetation", "--input", a[0], a[1], "--layout", "rgb+nir", "--method",
                           "index:ndvi@otsu", "--debug-images", "--out", path("out"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("index:ndvi@otsu"), std::string::npos) << r.out;
  const cv::Mat mask = cv::imread(path("out/a_mask.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(mask), 8 * 12);
  // --debug-images adds the viewable score map.
  const cv::Mat view = cv::imread(path("out/a_score.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(view.type(), CV_8UC3);
  EXPECT_NE(view.at<cv::Vec3b>(3, 1), view.at<cv::Vec3b>(3, 14));
  const nlohmann::json rep = readJson(path("out/report.json"));
  EXPECT_EQ(rep["method"], "index:ndvi@otsu");
  EXPECT_EQ(rep["parameters"]["mode"], "otsu");
  EXPECT_EQ(rep["items"][0]["outputs"]["score_view"], "a_score.png");

  // Without --debug-images there is no score view.
  ASSERT_EQ(run({"detect", "vegetation", "--input", a[0], a[1], "--layout", "rgb+nir", "--method", "index:ndvi",
                 "--out", path("plain"), "--quiet"})
                .code,
            0);
  EXPECT_FALSE(fs::exists(path("plain/a_score.png")));
  EXPECT_TRUE(fs::exists(path("plain/a_score.tiff")));
  EXPECT_EQ(readJson(path("plain/report.json"))["method"], "index:ndvi@0.3");
}

TEST_F(CliMethods, DetectRejectsBadSpecsAndConflictingOptions) {
  const auto a = writeRgbNir("a");
  auto with = [&](const std::vector<std::string>& extra, const std::string& out) { return detectOn(a, extra, out); };
  expectUsageError(with({"--method", "index:foo"}, path("o1")), {"--method", "index:foo", "valid:", "spreading"},
                   path("o1"));
  expectUsageError(with({"--method", "watershed"}, path("o2")), {"--method", "watershed", "valid:"}, path("o2"));
  expectUsageError(with({"--method", "index:ndvi", "--threshold", "0.5"}, path("o3")),
                   {"--threshold", "only applies with --method index"}, path("o3"));
  expectUsageError(with({"--method", "index:vinorm", "--texpo", "3"}, path("o4")), {"--texpo"}, path("o4"));
}

// writeTwoItemDataset: item a (good) and b (shadow), 16x12, left half vegetation.
TEST_F(CliMethods, EvalMethodsSideBySidePerSuperpixel) {
  const std::string spec = writeTwoItemDataset();
  const CliResult r = run({"eval", "vegetation", "--dataset", spec, "--methods", "index:ndvi,seed@0.9/0.9,index:exg",
                           "--protocol", "superpixel", "--sp-sigma", "0", "--sp-min-size", "10", "--out", path("R.json"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json ev = readJson(path("R.json"));
  EXPECT_EQ(ev["protocol"], "superpixel");
  EXPECT_EQ(ev["unit"], "superpixels");
  EXPECT_EQ(ev["superpixel_params"]["min_size"].get<int>(), 10);
  EXPECT_DOUBLE_EQ(ev["superpixel_params"]["sigma"].get<double>(), 0.0);
  ASSERT_EQ(ev["items"].size(), 2u);
  // The halves are uniform and unsmoothed (sigma 0): two superpixels per image, one vegetation.
  for (const auto& it : ev["items"]) {
    EXPECT_EQ(it["superpixels"].get<int>(), 2) << it;
    EXPECT_EQ(it["positives"].get<int>(), 1) << it;
    EXPECT_EQ(it["negatives"].get<int>(), 1) << it;
  }
  ASSERT_EQ(ev["methods"].size(), 3u);
  EXPECT_EQ(ev["methods"][0]["spec"], "index:ndvi");
  EXPECT_EQ(ev["methods"][0]["name"], "index:ndvi@0.3");
  const auto& ndvi = ev["methods"][0]["metrics"]["pooled"];
  EXPECT_EQ(ndvi["tp"].get<int>(), 2);
  EXPECT_EQ(ndvi["tn"].get<int>(), 2);
  EXPECT_EQ(ev["methods"][1]["metrics"]["pooled"]["fn"].get<int>(), 2);  // seed@0.9: nothing found
  // Table 6.1 cells per group, columns in the table's order.
  EXPECT_EQ(ev["table"]["groups"], (nlohmann::json{"good", "shadow", "all"}));
  const auto& cells = ev["table"]["methods"][1]["cells"];
  EXPECT_DOUBLE_EQ(cells["good"]["tpr"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(cells["shadow"]["tnr"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(ev["table"]["methods"][0]["cells"]["all"]["tpr"].get<double>(), 1.0);
  // The printed table: one block per method, Pos / Neg rows.
  EXPECT_NE(r.out.find("index:ndvi@0.3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("seed@0.9/0.9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("100.00"), std::string::npos) << r.out;
  EXPECT_LT(r.out.find("good"), r.out.find("shadow")) << r.out;
}

TEST_F(CliMethods, EvalMethodsPerPixelAndPredPerSuperpixel) {
  const std::string spec = writeTwoItemDataset();
  const CliResult r = run({"eval", "vegetation", "--dataset", spec, "--methods", "index:ndvi", "--protocol", "pixel",
                           "--out", path("P.json"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json ev = readJson(path("P.json"));
  EXPECT_EQ(ev["unit"], "pixels");
  EXPECT_EQ(ev["methods"][0]["metrics"]["pooled"]["tp"].get<int>(), 2 * 8 * 12);

  // --pred keeps working, and can score saved masks per superpixel too.
  ASSERT_EQ(run({"detect", "vegetation", "--dataset", spec, "--out", path("out"), "--quiet"}).code, 0);
  const CliResult e = run({"eval", "vegetation", "--dataset", spec, "--pred", path("out"), "--protocol",
                           "superpixel", "--sp-sigma", "0", "--sp-min-size", "10", "--out", path("S.json"), "--quiet"});
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json sv = readJson(path("S.json"));
  EXPECT_EQ(sv["protocol"], "superpixel");
  EXPECT_EQ(sv["metrics"]["pooled"]["tp"].get<int>(), 2);
  EXPECT_EQ(sv["metrics"]["pooled"]["tn"].get<int>(), 2);
}

TEST_F(CliMethods, EvalBadSpecIsOneLineAndNoOutput) {
  const std::string spec = writeTwoItemDataset();
  auto eval = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"eval", "vegetation", "--dataset", spec};
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args);
  };
  expectUsageError(eval({"--methods", "index:ndvi,index:nope", "--out", path("R.json")}),
                   {"--methods", "index:nope", "valid:"}, path("R.json"));
  expectUsageError(eval({"--methods", "index:ndvi,,seed", "--out", path("R.json")}), {"--methods", "empty"},
                   path("R.json"));
  expectUsageError(eval({"--methods", "index:ndvi", "--protocol", "region", "--out", path("R.json")}),
                   {"--protocol", "region"}, path("R.json"));
  expectUsageError(eval({"--methods", "index:ndvi", "--sp-k", "-5", "--out", path("R.json")}), {"--sp-k"},
                   path("R.json"));
  expectUsageError(eval({"--methods", "index:ndvi"}), {"--out", "required"}, path("R.json"));
  expectUsageError(eval({"--methods", "index:ndvi", "--pred", dir().string(), "--out", path("R.json")}),
                   {"exclude"}, path("R.json"));
  expectUsageError(eval({"--out", path("R.json")}), {"--pred", "--methods"}, path("R.json"));
}

TEST_F(CliMethods, EvalMethodFailingOnAnItemSkipsOnlyThatPair) {
  // An RGB-only item: index:ndvi cannot run on it (no NIR), index:exg can.
  const auto a = writeRgbNir("a");
  writeTruth("a");
  std::ofstream(path("set.csv")) << "id,layout,files,truth,truth_encoding,group\n"
                                 << "a,rgb,a_rgb.png,a_truth.png,veg=255,good\n";
  const CliResult r = run({"eval", "vegetation", "--dataset", "csv:" + path("set.csv"), "--methods",
                           "index:ndvi,index:exg", "--protocol", "pixel", "--out", path("R.json"), "--quiet"});
  EXPECT_EQ(r.code, 2);
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find("nir"), std::string::npos) << lines[0];
  const nlohmann::json ev = readJson(path("R.json"));
  EXPECT_EQ(ev["methods"][0]["count"].get<int>(), 0);
  EXPECT_EQ(ev["methods"][0]["errors"].size(), 1u);
  EXPECT_EQ(ev["methods"][1]["count"].get<int>(), 1);
}

TEST_F(CliMethods, DetectSpreadingWritesIntermediateProducts) {
  ASSERT_EQ(run({"synth", "--out", path("scenes"), "--count", "1", "--lighting", "good", "--size", "96x64",
                 "--active-nir", "--seed", "2", "--quiet"})
                .code,
            0);
  const CliResult r = run({"detect", "vegetation", "--dataset", "synthetic:" + path("scenes"), "--method",
                           "spreading", "--debug-images", "--set", "spreading.spreadScale=1.8", "--set",
                           "autoSpreadScale=false", "--out", path("out"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string id = "good_001";
  for (const char* name : {"mask", "seed", "vision", "spectral"}) {
    const cv::Mat m = cv::imread(path("out/" + id + "_" + name + ".png"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(m.type(), CV_8UC1) << name;
    EXPECT_EQ(m.size(), cv::Size(96, 64)) << name;
    double lo = 0, hi = 0;
    cv::minMaxLoc(m, &lo, &hi);
    EXPECT_TRUE((lo == 0 || lo == 255) && (hi == 0 || hi == 255)) << name;  // 0/255 masks
  }
  // Seeds are part of the final mask (sVeg starts as SEEDS and only grows).
  const cv::Mat seed = cv::imread(path("out/" + id + "_seed.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat mask = cv::imread(path("out/" + id + "_mask.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(seed & ~mask), 0);
  const cv::Mat texture = cv::imread(path("out/" + id + "_texture.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(texture.type(), CV_32FC1);
  EXPECT_EQ(cv::imread(path("out/" + id + "_texture.png"), cv::IMREAD_UNCHANGED).type(), CV_8UC3);
  EXPECT_EQ(cv::imread(path("out/" + id + "_overlay.png"), cv::IMREAD_UNCHANGED).type(), CV_8UC3);
  // The score: 2^-k for a pixel that joined in round k (seeds 1), 0 where it never joined; so
  // the mask is {score > 0} and the seeds are {score == 1}.
  const cv::Mat score = cv::imread(path("out/" + id + "_score.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(score.type(), CV_32FC1);
  ASSERT_EQ(score.size(), mask.size());
  EXPECT_EQ(cv::countNonZero((score > 0.0f) != mask), 0);
  EXPECT_EQ(cv::countNonZero((score == 1.0f) != seed), 0);
  for (int y = 0; y < score.rows; ++y)
    for (int x = 0; x < score.cols; ++x) {
      const float v = score.at<float>(y, x);
      int e = 0;
      ASSERT_TRUE(v == 0.0f || (std::frexp(v, &e) == 0.5f && v <= 1.0f)) << v;  // 0 or a power of two <= 1
    }
  EXPECT_EQ(cv::imread(path("out/" + id + "_score.png"), cv::IMREAD_UNCHANGED).type(), CV_8UC3);

  const nlohmann::json rep = readJson(path("out/report.json"));
  EXPECT_EQ(rep["method"], "spreading");
  EXPECT_EQ(rep["parameters"]["method"], "spreading");
  EXPECT_DOUBLE_EQ(rep["parameters"]["spreading"]["spreadScale"].get<double>(), 1.8);
  const nlohmann::json& item = rep["items"][0];
  EXPECT_GE(item["iterations"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(item["spread_scale"].get<double>(), 1.8);
  for (const char* stage : {"segmentation", "texture", "seeds", "vision_spreading", "spectral_spreading", "total"})
    EXPECT_TRUE(item["stage_ms"][stage].is_number()) << stage;
  EXPECT_TRUE(rep["metrics"]["pooled"]["iou"].is_number());  // synthetic scenes have truth
}

TEST_F(CliMethods, SpreadingParameterErrors) {
  const auto a = writeRgbNir("a");
  auto with = [&](const std::vector<std::string>& extra, const std::string& out) { return detectOn(a, extra, out); };
  expectUsageError(with({"--method", "spreading", "--set", "spreading.noSuchKey=1"}, path("o1")),
                   {"--set", "noSuchKey"}, path("o1"));
  expectUsageError(with({"--method", "spreading", "--set", "spreadScale"}, path("o2")), {"--set", "KEY=VALUE"},
                   path("o2"));
  expectUsageError(with({"--method", "spreading", "--set", "w1=0.9"}, path("o3")), {"--set", "w1"}, path("o3"));
  expectUsageError(with({"--method", "index:ndvi", "--set", "spreadScale=2"}, path("o4")),
                   {"--set", "only applies with --method spreading"}, path("o4"));
  expectUsageError(with({"--method", "spreading", "--params", path("missing.json")}, path("o5")),
                   {"missing.json"}, path("o5"));
  std::ofstream(path("bad.json")) << "{\"spreading\": {\"tauUp\": \"high\"}}";
  expectUsageError(with({"--method", "spreading", "--params", path("bad.json")}, path("o6")),
                   {"bad.json", "tauUp"}, path("o6"));
}

TEST_F(CliMethods, EvalMethodsWithSpreadingAndAParamsFile) {
  ASSERT_EQ(run({"synth", "--out", path("scenes"), "--count", "1", "--lighting", "all", "--size", "96x64",
                 "--active-nir", "--quiet"})
                .code,
            0);
  std::ofstream(path("p.json")) << "{\"spreading\": {\"spreadScale\": 2.0, \"autoSpreadScale\": false}}";
  const CliResult r = run({"eval", "vegetation", "--dataset", "synthetic:" + path("scenes"), "--methods",
                           "index:ndvi,spreading,spreading@useMndvi=false", "--params", path("p.json"), "--out",
                           path("R.json"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json ev = readJson(path("R.json"));
  EXPECT_EQ(ev["protocol"], "superpixel");  // the default with --methods
  ASSERT_EQ(ev["methods"].size(), 3u);
  EXPECT_EQ(ev["methods"][1]["name"], "spreading");
  EXPECT_EQ(ev["methods"][2]["name"], "spreading@useMndvi=false");
  // The inline override sits on top of the file.
  EXPECT_FALSE(ev["methods"][2]["parameters"]["spreading"]["useMndvi"].get<bool>());
  EXPECT_DOUBLE_EQ(ev["methods"][2]["parameters"]["spreading"]["spreadScale"].get<double>(), 2.0);
  EXPECT_TRUE(ev["methods"][1]["parameters"]["spreading"]["useMndvi"].get<bool>());
  EXPECT_DOUBLE_EQ(ev["methods"][1]["parameters"]["spreading"]["spreadScale"].get<double>(), 2.0);
  EXPECT_EQ(ev["methods"][1]["count"].get<int>(), 5);
  EXPECT_EQ(ev["table"]["groups"].size(), 6u);  // five lighting groups + all

  // spreading@params=FILE: a parameter file per column (the path holds '/'); keys before it apply
  // on top of the file, the file on top of --params.
  std::ofstream(path("q.json")) << "{\"spreading\": {\"spreadScale\": 1.5, \"tauLow\": 0.3}}";
  const std::string spec = "spreading@useMndvi=false/params=" + path("q.json");
  const CliResult q = run({"eval", "vegetation", "--dataset", "synthetic:" + path("scenes"), "--methods",
                           "index:ndvi,spreading@params=" + path("q.json") + "," + spec, "--params", path("p.json"),
                           "--out", path("Q.json"), "--quiet"});
  ASSERT_EQ(q.code, 0) << q.err;
  const nlohmann::json qv = readJson(path("Q.json"));
  ASSERT_EQ(qv["methods"].size(), 3u);
  EXPECT_EQ(qv["methods"][1]["name"], "spreading@params=" + path("q.json"));
  EXPECT_EQ(qv["methods"][2]["name"], spec);
  const nlohmann::json& q1 = qv["methods"][1]["parameters"]["spreading"];
  EXPECT_DOUBLE_EQ(q1["spreadScale"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(q1["tauLow"].get<double>(), 0.3);
  EXPECT_FALSE(q1["autoSpreadScale"].get<bool>());  // from --params, under the file
  EXPECT_TRUE(q1["useMndvi"].get<bool>());
  EXPECT_FALSE(qv["methods"][2]["parameters"]["spreading"]["useMndvi"].get<bool>());
  const CliResult missing = run({"eval", "vegetation", "--dataset", "synthetic:" + path("scenes"), "--methods",
                                 "spreading@params=" + path("nope.json"), "--out", path("M.json"), "--quiet"});
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("nope.json"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(path("M.json")));
  EXPECT_NE(r.out.find("spreading"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("over-exposure"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace sylva::test
