// libFuzzer target for the model-file loader: sylva::ml::loadClassifierFromBytes (what
// loadClassifier runs on the two files' bytes). The first input byte picks what is fuzzed:
//   0: the JSON sidecar (the model is a fixed valid 3-class RBF SVM)
//   1: the libsvm text model (the sidecar is that SVM's, without its checksum fields, so the
//      bytes reach sylva's libsvm parser)
//   2: the forest's OpenCV YAML (sidecar without checksums; the bytes reach OpenCV's
//      FileStorage and RTrees::read, which are not sylva's code)
// The fixed models are trained once per process. Every input must end in a classifier or a
// sylva::Error; a loaded classifier must then predict a K-column score matrix for a few rows.
// Build and run: see fuzz/README.md. With -DSYLVA_MODEL_FUZZ_SEEDS the file instead builds a
// program that writes seed inputs into the folder given as its argument.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/ml/forest.hpp"
#include "sylva/ml/svm.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sylva::ml;

struct Models {
  std::string svmSide, svmModel, forestSide, forestModel;
};

std::string withoutChecksums(const std::string& side) {
  auto j = nlohmann::json::parse(side);
  j.erase("model_bytes");
  j.erase("model_fnv1a64");
  return j.dump();
}

const Models& models() {
  static const Models m = [] {
    TrainingSet d;
    d.classNames = {"scatter", "linear", "surface"};
    d.featureNames = {"a", "b"};
    std::mt19937 rng(1);
    std::normal_distribution<float> g(0.f, 0.6f);
    d.features.create(60, 2, CV_32F);
    for (int i = 0; i < 60; ++i) {
      const int k = i % 3;
      d.features.at<float>(i, 0) = g(rng) + (k == 1 ? 2.f : 0.f);
      d.features.at<float>(i, 1) = g(rng) + (k == 2 ? 2.f : 0.f);
      d.labels.push_back(k);
    }
    SvmParams sp;
    sp.probability = true;
    SvmClassifier svm(sp);
    svm.train(d);
    ForestParams fp;
    fp.trees = 3;
    fp.maxDepth = 3;
    ForestClassifier forest(fp);
    forest.train(d);
    // The model documents in memory (ml writes no files).
    const Classifier::Files s = svm.toFiles("m.svm"), f = forest.toFiles("m.yml");
    return Models{s.sidecar, s.model, f.sidecar, f.model};
  }();
  return m;
}

void exercise(const std::string& side, const std::string& model) {
  try {
    const auto c = loadClassifierFromBytes(side, model, "fuzz");
    const cv::Mat x = cv::Mat::zeros(3, c->dims(), CV_32F);
    const cv::Mat s = c->predictScores(x);
    if (s.rows != 3 || s.cols != c->classCount() || s.type() != CV_32F) std::abort();
    (void)c->decide(s);
  } catch (const sylva::Error&) {
  }
}

}  // namespace

#ifndef SYLVA_MODEL_FUZZ_SEEDS

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const Models& m = models();
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 3) {
    case 0: exercise(body, m.svmModel); break;
    case 1: exercise(withoutChecksums(m.svmSide), body); break;
    default: exercise(withoutChecksums(m.forestSide), body); break;
  }
  return 0;
}

#else

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const fs::path dir = argv[1];
  fs::create_directories(dir);
  const Models& m = models();
  std::ofstream(dir / "sidecar_svm", std::ios::binary) << '\0' << m.svmSide;
  std::ofstream(dir / "model_svm", std::ios::binary) << '\1' << m.svmModel;
  std::ofstream(dir / "model_forest", std::ios::binary) << '\2' << m.forestModel;
  return 0;
}

#endif
