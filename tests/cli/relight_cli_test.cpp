// `sylva relight` as a user runs it: datasets per effect that io and `sylva eval` read, truth
// unchanged, determinism, and the error paths (one line, exit 1, nothing written).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include <opencv2/core.hpp>

#include "cli_support.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/dataset.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;

class RelightCli : public CliTest {
 protected:
  // Every file under `root`, relative path -> bytes.
  static std::map<std::string, std::string> tree(const fs::path& root) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (e.is_regular_file()) files[fs::relative(e.path(), root).generic_string()] = readText(e.path());
    return files;
  }
  std::string cwfid() const { return "cwfid:" + dataPath("cwfid").string(); }
};

TEST_F(RelightCli, WritesOneDatasetPerEffectWithTruthCopiedBitExactly) {
  SYLVA_REQUIRE_DATA("cwfid");
  const std::string out = path("relit");
  const CliResult r = run({"relight", "--dataset", cwfid(), "--effects", "all", "--seed", "3", "--limit", "1",
                           "--out", out, "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("csv:" + out + "/manifest.csv"), std::string::npos) << r.out;

  const io::Dataset source = io::openDataset(cwfid());
  const io::Dataset all = io::openDataset("csv:" + out + "/manifest.csv");
  ASSERT_EQ(all.items.size(), 5u);
  std::set<std::string> groups;
  for (const io::DatasetItem& item : all.items) groups.insert(item.group);
  EXPECT_EQ(groups, (std::set<std::string>{"good", "under-exposure", "over-exposure", "shadow", "shining"}));

  for (const std::string group : {"good", "under-exposure", "over-exposure", "shadow", "shining"}) {
    const io::Dataset ds = io::openDataset("csv:" + out + "/" + group + "/manifest.csv");
    ASSERT_EQ(ds.items.size(), 1u) << group;
    for (std::size_t i = 0; i < 1; ++i) {
      const io::DatasetItem& item = ds.items[i];
      const io::DatasetItem& orig = source.items[i];
      EXPECT_EQ(item.id, orig.id);
      EXPECT_EQ(item.layout, "red+nir");
      EXPECT_EQ(item.group, group);
      const MultispectralImage img = io::loadItemImage(item);
      const MultispectralImage ref = io::loadItemImage(orig);
      EXPECT_EQ(img.size(), ref.size());
      EXPECT_EQ(img.sourceMax(), 255.0);
      // Truth: the same bytes and the same decoded mask.
      EXPECT_EQ(readText(item.truth), readText(orig.truth)) << item.truth;
      const cv::Mat t = io::loadItemTruth(item, img.size()), t0 = io::loadItemTruth(orig, ref.size());
      EXPECT_EQ(cv::countNonZero(t != t0), 0);
      const double meanRatio = cv::mean(img.band(Band::Red))[0] / cv::mean(ref.band(Band::Red))[0];
      if (group == "good") {
        EXPECT_EQ(cv::countNonZero(img.band(Band::Nir) != ref.band(Band::Nir)), 0);
      } else if (group == "under-exposure") {
        EXPECT_NEAR(meanRatio, 0.25, 0.02);
      } else if (group == "over-exposure") {
        EXPECT_GT(meanRatio, 1.8);
      }
    }
  }
  const nlohmann::json report = readJson(out + "/relight.json");
  EXPECT_EQ(report["seed"], 3);
  EXPECT_EQ(report["effects"].size(), 5u);
  EXPECT_TRUE(filesStartingWith(dir(), ".relit").empty());
}

TEST_F(RelightCli, RealRgbImagesStayRgbWithTheirTruth) {
  SYLVA_REQUIRE_DATA("weednet-rgb");
  const fs::path w = dataPath("weednet-rgb");
  std::ofstream(path("weed.csv")) << "id,layout,files,truth,truth_encoding,group\n"
                                  << "0000_crop,rgb," << (w / "images/0000_rgb_crop.png").string() << ","
                                  << (w / "labels/0000_crop.png").string() << ",veg=nonzero,\n";
  const std::string out = path("relit");
  const CliResult r = run({"relight", "--dataset", "csv:" + path("weed.csv"), "--effects", "under,shadow", "--out",
                           out, "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Dataset ds = io::openDataset("csv:" + out + "/manifest.csv");
  ASSERT_EQ(ds.items.size(), 2u);
  for (const io::DatasetItem& item : ds.items) {
    EXPECT_EQ(item.layout, "rgb");
    EXPECT_EQ(item.truthEncoding, io::TruthEncoding::VegIsNonzero);
    EXPECT_EQ(readText(item.truth), readText(w / "labels/0000_crop.png"));
    const MultispectralImage img = io::loadItemImage(item);
    EXPECT_TRUE(img.has(Band::Green));
    EXPECT_FALSE(img.has(Band::Nir));
  }
  // auto transfer: RGB-only images are decoded as sRGB, so a quarter of the light keeps about half
  // of the code values (0.25^(1/2.4) = 0.56 above the curve's linear toe), not a quarter.
  const MultispectralImage dark = io::loadItemImage(ds.items.front());  // sorted: shadow_, under-exposure_
  const MultispectralImage under = io::loadItemImage(ds.items.back());
  const MultispectralImage ref = io::readImage("rgb", {w / "images/0000_rgb_crop.png"});
  const double ratio = cv::mean(under.band(Band::Green))[0] / cv::mean(ref.band(Band::Green))[0];
  EXPECT_GT(ratio, 0.4);
  EXPECT_LT(ratio, 0.65);
  EXPECT_LT(cv::mean(dark.band(Band::Red))[0], cv::mean(ref.band(Band::Red))[0]);
  EXPECT_EQ(readJson(out + "/relight.json")["transfer"], "auto");
}

TEST_F(RelightCli, SameSeedSameBytesOtherSeedOtherBytesAndEvalReadsIt) {
  const std::string spec = writeTwoItemDataset();
  const auto once = run({"relight", "--dataset", spec, "--effects", "under,shadow,shining", "--seed", "5", "--out",
                         path("a"), "--quiet"});
  ASSERT_EQ(once.code, 0) << once.err;
  ASSERT_EQ(run({"relight", "--dataset", spec, "--effects", "under,shadow,shining", "--seed", "5", "--out",
                 path("b"), "--quiet"})
                .code,
            0);
  ASSERT_EQ(run({"relight", "--dataset", spec, "--effects", "under,shadow,shining", "--seed", "6", "--out",
                 path("c"), "--quiet"})
                .code,
            0);
  auto a = tree(path("a")), b = tree(path("b")), c = tree(path("c"));
  for (auto* t : {&a, &b, &c}) {  // the reports carry timestamps and timings; the data must not differ
    t->erase("relight.json");
    t->erase("report.json");
  }
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(a.count("under-exposure/a_rgb.png") + a.count("under-exposure/a_nir.png"), 2u);

  const CliResult e = run({"eval", "vegetation", "--dataset", "csv:" + path("a") + "/manifest.csv", "--methods",
                           "index:ndvi@0.3", "--protocol", "pixel", "--out", path("eval.json"), "--quiet"});
  ASSERT_EQ(e.code, 0) << e.err;
  for (const char* group : {"under-exposure", "shadow", "shining"})
    EXPECT_NE(e.out.find(group), std::string::npos) << e.out;
}

TEST_F(RelightCli, SixteenBitInputStaysSixteenBit) {
  cv::Mat red(12, 16, CV_16UC1, cv::Scalar(20000)), nir(12, 16, CV_16UC1, cv::Scalar(40000));
  ASSERT_TRUE(cv::imwrite(path("p_red.png"), red));
  ASSERT_TRUE(cv::imwrite(path("p_nir.png"), nir));
  std::ofstream(path("p.csv")) << "id,layout,files\np,red+nir,p_red.png;p_nir.png\n";
  const CliResult r = run({"relight", "--dataset", "csv:" + path("p.csv"), "--effects", "over", "--out", path("o"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Dataset ds = io::openDataset("csv:" + path("o") + "/over-exposure/manifest.csv");
  ASSERT_EQ(ds.items.size(), 1u);
  EXPECT_TRUE(ds.items[0].truth.empty());
  const MultispectralImage img = io::loadItemImage(ds.items[0]);
  EXPECT_EQ(img.sourceMax(), 65535.0);
  EXPECT_NEAR(cv::mean(img.band(Band::Red))[0], 2.5 * 20000, 1.0);  // gain 2.5, below full scale
  EXPECT_EQ(cv::mean(img.band(Band::Nir))[0], 65535.0);              // 2.5 x 40000 clips
}

TEST_F(RelightCli, ReplacesAnEarlierOutputOnlyWithOverwriteAndNoOtherFolder) {
  const std::string spec = writeTwoItemDataset();
  ASSERT_EQ(run({"relight", "--dataset", spec, "--effects", "under,over", "--out", path("o"), "-q"}).code, 0);
  const CliResult refused = run({"relight", "--dataset", spec, "--effects", "shadow", "--out", path("o"), "-q"});
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("--overwrite"), std::string::npos) << refused.err;
  EXPECT_TRUE(fs::exists(path("o") + "/under-exposure/manifest.csv"));  // the refused run changed nothing
  ASSERT_EQ(run({"relight", "--dataset", spec, "--effects", "shadow", "--out", path("o"), "--overwrite", "-q"}).code, 0);
  EXPECT_TRUE(fs::exists(path("o") + "/report.json"));
  EXPECT_FALSE(fs::exists(path("o") + "/under-exposure"));
  EXPECT_TRUE(fs::exists(path("o") + "/shadow/manifest.csv"));
  fs::create_directories(path("mine"));
  std::ofstream(path("mine") + "/notes.txt") << "keep";
  const CliResult r = run({"relight", "--dataset", spec, "--out", path("mine"), "-q"});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("not a sylva relight output"), std::string::npos) << r.err;
  EXPECT_EQ(readText(path("mine") + "/notes.txt"), "keep");
}

TEST_F(RelightCli, BadInputIsOneErrorLineAndNoOutput) {
  const std::string spec = writeTwoItemDataset();
  // A missing dataset is a failure (exit 1); a bad option value is a usage error (exit 64, docs/cli.md).
  struct Case {
    std::vector<std::string> args;
    std::string needle;
    int code = 64;
  };
  const std::vector<Case> cases = {
      {{"--dataset", "cwfid:" + path("nowhere")}, "folder not found", 1},
      {{"--dataset", spec, "--effects", "under,sunset"}, "unknown effect 'sunset' (known: good, under, over, shadow, "
                                                         "shining, all)"},
      {{"--dataset", spec, "--strength", "under=1.5"}, "--strength: under (underGain): must be in (0, 1)"},
      {{"--dataset", spec, "--strength", "over=bright"}, "--strength"},
      {{"--dataset", spec, "--strength", "good=2"}, "unknown effect 'good'"},
      {{"--dataset", spec, "--effects", "under", "--strength", "over=3"}, "'over' is not in --effects"},
      {{"--dataset", spec, "--transfer", "gamma"}, "unknown transfer curve"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"relight"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"--out", path("out"), "-q"});
    const CliResult r = run(args);
    EXPECT_EQ(r.code, c.code) << c.needle;
    ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(path("out"))) << c.needle;
    EXPECT_TRUE(filesStartingWith(dir(), ".out").empty()) << c.needle;
  }
}

TEST_F(RelightCli, ABadItemIsSkippedAndReported) {
  const std::string spec = writeTwoItemDataset();
  std::ofstream(path("b_nir.png"), std::ios::trunc) << "not a png";
  const CliResult r = run({"relight", "--dataset", spec, "--effects", "under", "--out", path("o"), "-q"});
  EXPECT_EQ(r.code, 2) << r.err;
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("b_nir.png"), std::string::npos) << r.err;
  const io::Dataset ds = io::openDataset("csv:" + path("o") + "/manifest.csv");
  ASSERT_EQ(ds.items.size(), 1u);
  EXPECT_EQ(ds.items[0].id, "under-exposure_a");
}

TEST_F(RelightCli, HelpHasExamples) {
  const CliResult r = run({"relight", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("sylva relight --dataset cwfid:../shared/data/cwfid"), std::string::npos);
  EXPECT_NE(r.out.find("--strength"), std::string::npos);
}

}  // namespace
}  // namespace sylva::test
