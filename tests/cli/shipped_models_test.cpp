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

TEST_F(ShippedModels, ATamperedOrNewerModelIsRefusedNamingTheFile) {
  const auto copyModel = [this](const std::string& to) {
    fs::create_directories(dir() / to);
    for (const char* f : {"model.json", "model.json.classifier", "model.json.classifier.json"})
      fs::copy_file(kModels / "oakland-structure" / f, dir() / to / f);
    return dir() / to;
  };
  const float pts[8] = {1, 1, 0, 0, 2, 2, 0, 0};
  std::ofstream(path("two.bin"), std::ios::binary).write(reinterpret_cast<const char*>(pts), sizeof pts);
  const auto refusal = [this](const fs::path& model, const std::string& out) {
    const CliResult r = run({"classify", "cloud", "--method", "structure", "--model", model.string(), "--input",
                             path("two.bin"), "--out", path(out)});
    EXPECT_NE(r.code, 0);
    EXPECT_EQ(r.errorLines().size(), 1u) << r.err;
    return r.errorLines().empty() ? std::string() : r.errorLines()[0];
  };
  // A model from a newer sylva: the document's version says so.
  const fs::path newer = copyModel("newer");
  nlohmann::json doc = readJson(newer / "model.json");
  doc["version"] = 99;
  std::ofstream(newer / "model.json") << doc.dump(2);
  const std::string v = refusal(newer, "o1");
  EXPECT_EQ(v.rfind("sylva: error: " + (newer / "model.json").string() + ": ", 0), 0u) << v;
  EXPECT_NE(v.find("version 99"), std::string::npos) << v;
  // One changed byte in the forest: the sidecar's checksum catches it, naming the forest file.
  const fs::path tampered = copyModel("tampered");
  std::string bytes = readText(tampered / "model.json.classifier");
  const std::size_t at = bytes.find("value: ") + 7;
  bytes[at] = bytes[at] == '9' ? '8' : '9';
  std::ofstream(tampered / "model.json.classifier", std::ios::binary) << bytes;
  const std::string t = refusal(tampered, "o2");
  EXPECT_EQ(t.rfind("sylva: error: " + (tampered / "model.json.classifier").string() + ": ", 0), 0u) << t;
  EXPECT_NE(t.find("checksum"), std::string::npos) << t;
  EXPECT_FALSE(fs::exists(dir() / "o1" / "two.label"));
  EXPECT_FALSE(fs::exists(dir() / "o2" / "two.label"));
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
