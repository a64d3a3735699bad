// The shipped models of data/models/: each manifest describes its files (sizes), names resolve
// with `--model NAME`, classification without training reproduces the manifest's held-out numbers,
// and the manifest's regeneration command reproduces them too (within 0.01: forest training is
// seeded, so on one machine it is byte-identical; other compilers may round differently).
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;

const fs::path kModels = fs::path(SYLVA_SOURCE_DIR) / "data" / "models";
const std::vector<std::string> kNames = {"oakland-structure", "oakland-munoz", "rellis-ouster-structure"};

nlohmann::json manifestOf(const std::string& name) { return readJson(kModels / name / "manifest.json"); }

// The dataset folder a manifest's command reads ("oakland" for oakland:../shared/data/oakland).
std::string datasetFolder(const nlohmann::json& args) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--dataset") {
      const std::string spec = args[i + 1];
      return fs::path(spec.substr(spec.find(':') + 1)).filename().string();
    }
  return {};
}

class ShippedModels : public CliTest {
 protected:
  // Balanced accuracy of `classify_args --out OUT` then `eval_args --pred OUT`, with `model` in
  // place of the manifest's model name; -1 with `failure` holding the failed run.
  double heldOutBalancedAccuracy(const nlohmann::json& m, const std::string& model, const std::string& out,
                                 CliResult& failure) const {
    std::vector<std::string> classify = m["held_out"]["classify_args"].get<std::vector<std::string>>();
    classify.back() = model;  // the args end with "--model", NAME
    classify.insert(classify.end(), {"--out", out, "-q"});
    failure = run(classify);
    if (failure.code != 0) return -1;
    std::vector<std::string> eval = m["held_out"]["eval_args"].get<std::vector<std::string>>();
    eval.insert(eval.end(), {"--pred", out, "-q"});
    failure = run(eval);
    if (failure.code != 0) return -1;
    return readJson(fs::path(out) / "eval.json")["metrics"]["balanced_accuracy"].get<double>();
  }
};

TEST_F(ShippedModels, ManifestsDescribeTheirFilesAndNamesResolve) {
  for (const std::string& name : kNames) {
    SCOPED_TRACE(name);
    const nlohmann::json m = manifestOf(name);
    EXPECT_EQ(m["name"], name);
    std::uintmax_t total = 0;
    for (const auto& [file, bytes] : m["files"].items()) {
      ASSERT_TRUE(fs::exists(kModels / name / file)) << file;
      EXPECT_EQ(fs::file_size(kModels / name / file), bytes.get<std::uintmax_t>()) << file;
      total += bytes.get<std::uintmax_t>();
    }
    EXPECT_LT(total, 3u * 1024 * 1024) << "keep shipped models small";
    EXPECT_TRUE(m["held_out"]["balanced_accuracy"].is_number());
    EXPECT_EQ(m["regenerate"]["args"].back(), "data/models/" + name);
  }
  // An unknown bare name is refused with the list of shipped ones.
  const CliResult r = run({"classify", "cloud", "--method", "structure", "--model", "no-such-model", "--input", "x.bin", "--out", path("o")});
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("oakland-structure"), std::string::npos) << r.err;
}

TEST_F(ShippedModels, ClassifyWithoutTrainingGivesTheHeldOutNumbers) {
  for (const std::string& name : kNames) {
    SCOPED_TRACE(name);
    const nlohmann::json m = manifestOf(name);
    const std::string folder = datasetFolder(m["held_out"]["classify_args"]);
    if (!fs::is_directory(dataPath(folder))) {
      std::printf("[ SKIPPED  ] %s: ../shared/data/%s is missing\n", name.c_str(), folder.c_str());
      continue;
    }
    CliResult failure;
    const double ba = heldOutBalancedAccuracy(m, name, path(name), failure);
    ASSERT_GE(ba, 0.0) << failure.err;
    EXPECT_NEAR(ba, m["held_out"]["balanced_accuracy"].get<double>(), 0.002);
  }
}

TEST_F(ShippedModels, RegenerationReproducesTheHeldOutNumbers) {
  for (const std::string& name : kNames) {
    SCOPED_TRACE(name);
    const nlohmann::json m = manifestOf(name);
    const std::string folder = datasetFolder(m["regenerate"]["args"]);
    if (!fs::is_directory(dataPath(folder))) {
      std::printf("[ SKIPPED  ] %s: ../shared/data/%s is missing\n", name.c_str(), folder.c_str());
      continue;
    }
    std::vector<std::string> train = m["regenerate"]["args"].get<std::vector<std::string>>();
    train.back() = path(name + "-model");
    train.push_back("-q");
    const CliResult t = run(train);
    ASSERT_EQ(t.code, 0) << t.err;
    CliResult failure;
    const double ba = heldOutBalancedAccuracy(m, path(name + "-model"), path(name + "-eval"), failure);
    ASSERT_GE(ba, 0.0) << failure.err;
    EXPECT_NEAR(ba, m["held_out"]["balanced_accuracy"].get<double>(), 0.01);
  }
}

}  // namespace
}  // namespace sylva::test
