// `sylva train spreading` and `sylva bench spreading` run as a user would: success paths, the
// parameter file round trip, and bad-input paths (exit code, one error line, no output).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

class SpreadingCli : public CliTest {
 protected:
  // 64x48 RGB + NIR of 16x16 blocks: the left half plant blocks of slightly different colours,
  // the right half soil blocks (flat blocks stay separate superpixels); truth 255 on the left.
  std::string writeBlockDataset() const {
    cv::Mat rgb(48, 64, CV_8UC3), nir(48, 64, CV_8UC1), truth(48, 64, CV_8UC1, cv::Scalar(0));
    for (int by = 0; by < 3; ++by)
      for (int bx = 0; bx < 4; ++bx) {
        const cv::Rect r(bx * 16, by * 16, 16, 16);
        const int v = 8 * ((bx + by) % 3);
        if (bx < 2) {
          rgb(r).setTo(cv::Scalar(30 + v, 120 + v, 40 + v));  // BGR
          nir(r).setTo(200 + v);
          truth(r).setTo(255);
        } else {
          rgb(r).setTo(cv::Scalar(80 + v, 90 + v, 100 + v));
          nir(r).setTo(110 + v);
        }
      }
    EXPECT_TRUE(cv::imwrite(path("s_rgb.png"), rgb));
    EXPECT_TRUE(cv::imwrite(path("s_nir.png"), nir));
    EXPECT_TRUE(cv::imwrite(path("s_truth.png"), truth));
    std::ofstream(path("set.csv")) << "id,layout,files,truth,truth_encoding,group\n"
                                   << "s,rgb+nir,s_rgb.png;s_nir.png,s_truth.png,veg=255,good\n";
    return "csv:" + path("set.csv");
  }
};

TEST_F(SpreadingCli, TrainWritesParamsThatBenchLoads) {
  const std::string ds = writeBlockDataset();
  const CliResult t = run({"train", "spreading", "--dataset", ds, "--set", "spreading.segmentation.minSize=10",
                           "--out", path("p.json"), "--quiet"});
  ASSERT_EQ(t.code, 0) << t.err;
  const nlohmann::json j = readJson(path("p.json"));
  const double w1 = j.at("spreading").at("w1").get<double>(), w2 = j.at("spreading").at("w2").get<double>();
  EXPECT_NEAR(w1 + w2, 1.0, 1e-9);
  EXPECT_GT(j.at("training").at("positives").get<int>(), 0);
  EXPECT_GT(j.at("training").at("negatives").get<int>(), 0);
  EXPECT_EQ(j.at("spreading").at("segmentation.minSize").get<int>(), 10) << "--set is copied into the file";
  EXPECT_EQ(j.at("training").at("items").size(), 1u);
  // Thresholds learned too (default --learn weights,thresholds): the file holds the winner. The
  // plant blocks have NDVI >= 0.6, the soil blocks <= 0.13, so the best candidate is perfect.
  const nlohmann::json& th = j.at("training").at("thresholds");
  EXPECT_DOUBLE_EQ(th.at("best").at("meanIou").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j.at("spreading").at("tauUp").get<double>(), th.at("best").at("tauUp").get<double>());
  EXPECT_DOUBLE_EQ(j.at("spreading").at("tauLow").get<double>(), th.at("best").at("tauLow").get<double>());
  EXPECT_GT(th.at("candidates").size(), 100u);
  const nlohmann::json& light = j.at("training").at("lighting").at("by_group").at("good");
  EXPECT_EQ(light.at("good").get<int>() + light.at("harsh").get<int>(), 1);
  const CliResult bad = run({"train", "spreading", "--dataset", ds, "--learn", "colour", "--out", path("q.json")});
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--learn"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(path("q.json")));
  const CliResult grid = run({"train", "spreading", "--dataset", ds, "--learn", "thresholds", "--tau-up", "0.5,x",
                              "--out", path("q.json")});
  EXPECT_NE(grid.code, 0);
  EXPECT_NE(grid.err.find("--tau-up"), std::string::npos) << grid.err;
  EXPECT_FALSE(std::filesystem::exists(path("q.json")));

  const CliResult b = run({"bench", "spreading", "--input", path("s_rgb.png"), path("s_nir.png"), "--layout",
                           "rgb+nir", "--params", path("p.json"), "--repeat", "2", "--threads", "1", "--json"});
  ASSERT_EQ(b.code, 0) << b.err;
  const nlohmann::json o = nlohmann::json::parse(b.out);
  EXPECT_EQ(o.at("stage"), "spreading");
  EXPECT_EQ(o.at("width"), 64);
  EXPECT_EQ(o.at("height"), 48);
  EXPECT_EQ(o.at("threads"), 1);
  for (const char* k : {"segmentation", "texture", "seeds", "vision_spreading", "spectral_spreading", "total"})
    EXPECT_GE(o.at("stages").at(k).get<double>(), 0.0) << k;
  EXPECT_EQ(o.at("reference").at("name"), "index_detector_seed_ndvi_mndvi");
  EXPECT_GE(o.at("reference").at("median_ms").get<double>(), 0.0);
}

TEST_F(SpreadingCli, BadSplitIsOneErrorLineAndNoOutput) {
  const std::string ds = writeBlockDataset();
  const CliResult t = run({"train", "spreading", "--dataset", ds, "--split", "half", "--out", path("p.json")});
  EXPECT_EQ(t.code, 64);  // an option error
  ASSERT_EQ(t.errorLines().size(), 1u) << t.err;
  EXPECT_NE(t.errorLines()[0].find("--split"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path("p.json")));
}

TEST_F(SpreadingCli, UnknownParameterNamesTheField) {
  writeBlockDataset();
  const CliResult b = run({"bench", "spreading", "--input", path("s_rgb.png"), path("s_nir.png"), "--layout",
                           "rgb+nir", "--set", "spreading.nope=1", "--json"});
  EXPECT_EQ(b.code, 1);
  ASSERT_EQ(b.errorLines().size(), 1u) << b.err;
  EXPECT_NE(b.errorLines()[0].find("spreading.nope"), std::string::npos);
  EXPECT_TRUE(b.out.empty());
  const CliResult bad = run({"bench", "spreading", "--input", path("s_rgb.png"), path("s_nir.png"), "--layout",
                             "rgb+nir", "--set", "spreading.tauLow=0.9", "--json"});
  EXPECT_EQ(bad.code, 1);
  ASSERT_EQ(bad.errorLines().size(), 1u) << bad.err;
  EXPECT_NE(bad.errorLines()[0].find("spreading.tauLow"), std::string::npos);
}

TEST_F(SpreadingCli, TrainIsAGroup) {
  const CliResult h = run({"train", "--help"});
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("spreading"), std::string::npos);
  const CliResult none = run({"train"});
  EXPECT_NE(none.code, 0);
}

}  // namespace
}  // namespace sylva::test
