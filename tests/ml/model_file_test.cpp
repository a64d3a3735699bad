// Model files: save -> load gives identical predictions; every kind of damage is a clean error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "synthetic.hpp"
#include "sylva/core/error.hpp"
#include "sylva/ml/forest.hpp"
#include "sylva/ml/svm.hpp"
#include "classifier_files.hpp"

namespace fs = std::filesystem;
using namespace sylva;
using namespace sylva::ml;


namespace {

class ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sylva_ml_files_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const std::vector<std::vector<float>> centres{{0.f, 0.f}, {2.f, 0.f}, {0.f, 2.f}};
    train_ = test::blobs(centres, {80, 80, 80}, 0.6f, 4, 21);
    probe_ = test::blobs(centres, {100, 100, 100}, 0.6f, 4, 22);
    train_.featureNames = {"height", "scatter", "linear", "surface"};
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void spit(const fs::path& p, const std::string& s) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << s;
  }
  void expectLoadError(const fs::path& p, const std::string& fragment) {
    try {
      loadClassifier(p);
      ADD_FAILURE() << "loaded a damaged model; expected an error containing '" << fragment << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_EQ(e.subject(), p.string());
    }
  }

  fs::path dir_;
  TrainingSet train_, probe_;
};

void expectSamePredictions(const Classifier& a, const Classifier& b, const cv::Mat& x) {
  EXPECT_EQ(a.predict(x), b.predict(x));
  EXPECT_EQ(cv::norm(a.predictScores(x), b.predictScores(x), cv::NORM_INF), 0.0);
}

}  // namespace

TEST_F(ModelFile, SvmRoundTripsExactlyForEveryStrategy) {
  for (auto strategy : {MultiClassStrategy::OneVsOne, MultiClassStrategy::OneVsAll})
    for (auto kernel : {SvmKernel::Rbf, SvmKernel::Linear})
      for (bool probability : {false, true}) {
        SvmParams p;
        p.strategy = strategy;
        p.kernel = kernel;
        p.probability = probability;
        p.classWeights = {1.0, 2.0, 0.5};
        SvmClassifier svm(p);
        svm.train(train_);
        DecisionRule rule;
        rule.bias = {0.0, 0.1, -0.1};
        rule.minScore = {-std::numeric_limits<double>::infinity(), 0.2, -1.0};
        rule.fallback = 0;
        svm.setDecisionRule(rule);
        const fs::path path = dir_ / "model.svm";
        test::saveClassifier(svm, path);
        ASSERT_TRUE(fs::exists(fs::path(path.string() + ".json")));
        const auto loaded = loadClassifier(path);
        ASSERT_EQ(std::string(loaded->kind()), "svm");
        EXPECT_EQ(loaded->classNames(), svm.classNames());
        EXPECT_EQ(loaded->featureNames(), train_.featureNames);
        EXPECT_EQ(loaded->decisionRule().fallback, 0);
        EXPECT_EQ(loaded->scoreKind(), svm.scoreKind());
        expectSamePredictions(svm, *loaded, probe_.features);
        // Loaded -> saved again gives the same bytes.
        test::saveClassifier(*loaded, dir_ / "again.svm");
        EXPECT_EQ(slurp(path), slurp(dir_ / "again.svm"));
      }
}

TEST_F(ModelFile, ForestRoundTripsExactly) {
  ForestParams p;
  p.trees = 30;
  p.classPriors = {1.0, 1.0, 2.0};
  ForestClassifier forest(p);
  forest.train(train_);
  const fs::path path = dir_ / "model.yml";
  test::saveClassifier(forest, path);
  const auto loaded = loadClassifier(path);
  ASSERT_EQ(std::string(loaded->kind()), "forest");
  expectSamePredictions(forest, *loaded, probe_.features);
  const auto side = nlohmann::json::parse(slurp(fs::path(path.string() + ".json")));
  EXPECT_EQ(side["format"], "sylva-ml-1");
  EXPECT_EQ(side["kind"], "forest");
  EXPECT_EQ(side["params"]["class_priors"].size(), 3u);
}

TEST_F(ModelFile, DamagedFilesGiveCleanErrors) {
  SvmClassifier svm;
  svm.train(train_);
  const fs::path path = dir_ / "m.svm", side = dir_ / "m.svm.json";
  test::saveClassifier(svm, path);
  const std::string model = slurp(path), sidecar = slurp(side);

  fs::remove(side);
  expectLoadError(path, "missing model sidecar");
  spit(side, sidecar);

  fs::remove(path);
  expectLoadError(path, "model file not found");

  spit(path, model.substr(0, model.size() / 2));
  expectLoadError(path, "truncated");

  std::string flipped = model;
  flipped[flipped.size() / 2] = flipped[flipped.size() / 2] == '1' ? '2' : '1';
  spit(path, flipped);
  expectLoadError(path, "checksum");
  spit(path, model);

  auto j = nlohmann::json::parse(sidecar);
  j["format"] = "sylva-ml-0";
  spit(side, j.dump());
  expectLoadError(path, "format");

  j = nlohmann::json::parse(sidecar);
  j["kind"] = "boosting";
  spit(side, j.dump());
  expectLoadError(path, "unknown model kind");

  spit(side, sidecar.substr(0, sidecar.size() / 3));
  expectLoadError(path, "malformed sidecar");

  // Without checksums the libsvm parser itself must catch the damage.
  j = nlohmann::json::parse(sidecar);
  j.erase("model_bytes");
  j.erase("model_fnv1a64");
  spit(side, j.dump());
  spit(path, model.substr(0, model.size() / 2));
  expectLoadError(path, "shorter than");
  std::string garbled = model;
  garbled[garbled.find(':', garbled.find("\nSV\n")) + 1] = 'x';  // same length, bad number
  spit(path, garbled);
  expectLoadError(path, "libsvm model line");
  std::string bad = model;
  bad.replace(bad.find("nr_class"), 8, "nr_klass");
  spit(path, bad);
  expectLoadError(path, "unknown keyword");
  j["scaling"]["features"].push_back("extra");
  spit(side, j.dump());
  spit(path, model);
  expectLoadError(path, "scaling.min");

  // A forest sidecar pointing at SVM text.
  ForestParams fiveTrees;
  fiveTrees.trees = 5;
  ForestClassifier forest(fiveTrees);
  forest.train(train_);
  test::saveClassifier(forest, dir_ / "f.yml");
  spit(dir_ / "f.yml", model);
  auto fj = nlohmann::json::parse(slurp(dir_ / "f.yml.json"));
  fj.erase("model_bytes");
  fj.erase("model_fnv1a64");
  spit(dir_ / "f.yml.json", fj.dump());
  expectLoadError(dir_ / "f.yml", "forest model");
}

TEST_F(ModelFile, UntrainedSaveIsAnError) {
  SvmClassifier svm;
  EXPECT_THROW(test::saveClassifier(svm, dir_ / "x.svm"), Error);
  EXPECT_FALSE(fs::exists(dir_ / "x.svm"));
}

namespace {

// A small trained forest (3 classes, 2 features) and its sidecar without the checksum fields, so
// that any model bytes given with it reach the YAML parser (as in fuzz/model_fuzz.cpp).
struct UncheckedForest {
  Classifier::Files files;
  std::string sidecar;
};
UncheckedForest uncheckedForest() {
  TrainingSet d = test::blobs({{0.f, 0.f}, {2.f, 0.f}, {0.f, 2.f}}, {30, 30, 30}, 0.5f, 2, 5);
  ForestParams p;
  p.trees = 3;
  p.maxDepth = 3;
  ForestClassifier forest(p);
  forest.train(d);
  UncheckedForest u{forest.toFiles("m.yml"), {}};
  auto side = nlohmann::json::parse(u.files.sidecar);
  side.erase("model_bytes");
  side.erase("model_fnv1a64");
  u.sidecar = side.dump();
  return u;
}

// Found by fuzz/model_fuzz.cpp: a forest model whose YAML makes OpenCV's parser throw
// std::length_error (not a cv::Exception). It must be a clean "malformed forest model" error.
TEST(ModelFileFuzzRegression, ForestYamlThatMakesOpenCvThrowAStandardException) {
  std::ifstream in("tests/ml/data/fuzz_forest_length_error.yml", std::ios::binary);
  ASSERT_TRUE(in) << "run from the source folder";
  const std::string model{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  try {
    loadClassifierFromBytes(uncheckedForest().sidecar, model, "regression");
    ADD_FAILURE() << "the damaged forest model loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("malformed forest model"), std::string::npos) << e.what();
  }
}


// Found by fuzz/model_fuzz.cpp: OpenCV's RTrees::read dereferences null on this YAML (a forest
// that is a string); and a node list that is not a full binary tree. Both are refused before it.
TEST(ModelFileFuzzRegression, ForestYamlThatIsNotAForestIsRefusedBeforeOpenCvReadsIt) {
  const UncheckedForest forest = uncheckedForest();
  std::string cut = forest.files.model;  // the last node of the last tree removed: not a tree any more
  cut.erase(cut.rfind("-\n"));
  for (const std::string& model : {std::string("%YAML:1.\nforest:var_all:"), cut}) {
    try {
      loadClassifierFromBytes(forest.sidecar, model, "regression");
      ADD_FAILURE() << "loaded: " << model.substr(0, 80);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("forest model"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(loadClassifierFromBytes(forest.sidecar, forest.files.model, "regression"));
}

}  // namespace
