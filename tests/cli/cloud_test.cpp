// sylva train structure / classify cloud / eval cloud on a tiny synthetic Oakland-format dataset
// (two files: the first trains, the second is the held-out test file).
#include "cli_support.hpp"

namespace sylva::test {
namespace {

using CloudCli = CliTest;

TEST_F(CloudCli, TrainClassifyEvalRoundTrip) {
  std::filesystem::create_directories(dir() / "oak");
  writeOakland("a_train.xyz_label_conf", 1);
  writeOakland("b_test.xyz_label_conf", 2);
  const std::string ds = "oakland:" + path("oak");
  for (const std::string method : {"structure", "lalonde"}) {
    SCOPED_TRACE(method);
    const std::string model = path(method + ".json"), out = path("out_" + method);
    CliResult r = run({"train", "structure", "--dataset", ds, "--grouping", "structure", "--method", method,
                       "--samples-per-class", "1500", "--out", model, "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
    r = run({"classify", "cloud", "--method", method, "--model", model, "--dataset", ds, "--out", out, "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / "b_test.ply"));
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(out) / "a_train.label"));  // test split only
    EXPECT_EQ(std::filesystem::file_size(std::filesystem::path(out) / "b_test.label"), 4u * (6400 + 290 + 2500));
    r = run({"eval", "cloud", "--dataset", ds, "--grouping", "structure", "--pred", out, "--out", out + "/eval.json",
             "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = readJson(out + "/eval.json");
    ASSERT_TRUE(j.contains("metrics"));
    const auto& m = j["metrics"];
    EXPECT_EQ(m["classes"], nlohmann::json({"scatter", "linear", "surface"}));
    EXPECT_EQ(m["confusion"].size(), 3u);
    EXPECT_EQ(m["per_class"].size(), 3u);
    EXPECT_GT(m["balanced_accuracy"].get<double>(), 0.8);
    // Scored against the wrong grouping: the report's classes differ -> error, exit 1.
    r = run({"eval", "cloud", "--dataset", ds, "--grouping", "munoz", "--pred", out, "-q"});
    EXPECT_EQ(r.code, 1);
  }
  // The model's method must match --method.
  const CliResult r = run({"classify", "cloud", "--method", "lalonde", "--model", path("structure.json"),
                           "--dataset", ds, "--out", path("x"), "-q"});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u);
  EXPECT_NE(r.errorLines()[0].find("--method structure"), std::string::npos) << r.err;
}

TEST_F(CloudCli, DecisionTuningOptionsAreChecked) {
  std::filesystem::create_directories(dir() / "oak");
  writeOakland("a_train.xyz_label_conf", 1);
  writeOakland("b_test.xyz_label_conf", 2);
  const std::string ds = "oakland:" + path("oak");
  // One training cloud: leave-one-cloud-out is impossible (auto would skip it; cv must refuse).
  CliResult r = run({"train", "structure", "--dataset", ds, "--tune-decision", "cv", "--out", path("m.json"), "-q"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("tuneDecision"), std::string::npos) << r.err;
  r = run({"train", "structure", "--dataset", ds, "--tune-decision", "maybe", "--out", path("m.json"), "-q"});
  EXPECT_EQ(r.code, 64);  // an option error
  EXPECT_NE(r.err.find("--tune-decision"), std::string::npos) << r.err;
  r = run({"train", "structure", "--dataset", ds, "--tune-precision-keep", "2", "--out", path("m.json"), "-q"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("tunePrecisionKeep"), std::string::npos) << r.err;
}

TEST_F(CloudCli, OrganisedOptionsRefuseUnorganisedDatasets) {
  std::filesystem::create_directories(dir() / "oak");
  writeOakland("a_train.xyz_label_conf", 1);
  const std::string ds = "oakland:" + path("oak");
  // Azimuth sectors need an organised dataset: one error line naming --sectors, no model file.
  CliResult r = run({"train", "structure", "--dataset", ds, "--sectors", "8", "--out", path("m.json"), "-q"});
  EXPECT_EQ(r.code, 64);  // an option error
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("--sectors"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("m.json")));
  // Grid features need a range-image grid.
  r = run({"train", "structure", "--dataset", ds, "--neighbourhood", "grid", "--out", path("g.json"), "-q"});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("features.neighbourhood"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("g.json")));
  r = run({"train", "structure", "--dataset", ds, "--neighbourhood", "knn", "--out", path("k.json"), "-q"});
  EXPECT_EQ(r.code, 1);
  r = run({"eval", "cloud", "--dataset", ds, "--pred", path("oak"), "--sectors", "4", "-q"});
  EXPECT_EQ(r.code, 64);  // an option error
  // bench structure: a missing model is one clean error.
  r = run({"bench", "structure", "--input", path("oak/a_train.xyz_label_conf"), "--model", path("none.json")});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.errorLines().size(), 1u) << r.err;
}

}  // namespace
}  // namespace sylva::test
