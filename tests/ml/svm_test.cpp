// SVM behaviour on problems with known answers, and parity with libsvm's own predictor.
#include <gtest/gtest.h>
#include <libsvm/svm.h>

#include <filesystem>

#include "synthetic.hpp"
#include "sylva/core/error.hpp"
#include "sylva/ml/svm.hpp"
#include "classifier_files.hpp"

namespace fs = std::filesystem;
using namespace sylva;
using namespace sylva::ml;

namespace {

SvmParams linearParams() {
  SvmParams p;
  p.kernel = SvmKernel::Linear;
  p.C = 10;
  return p;
}

SvmParams rbfParams(double gamma = 2.0) {
  SvmParams p;
  p.kernel = SvmKernel::Rbf;
  p.C = 10;
  p.gamma = gamma;
  return p;
}

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sylva_ml_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Svm, LinearKernelSeparatesSeparableDataPerfectly) {
  const TrainingSet train = test::linearlySeparable(300, 1), probe = test::linearlySeparable(300, 2);
  SvmClassifier svm(linearParams());
  svm.train(train);
  EXPECT_EQ(test::accuracy(train.labels, svm.predict(train.features)), 1.0);
  EXPECT_EQ(test::accuracy(probe.labels, svm.predict(probe.features)), 1.0);
  EXPECT_EQ(svm.scoreKind(), ScoreKind::DecisionValue);
  // Binary scores are [f, -f] with f > 0 meaning class 0.
  const cv::Mat s = svm.predictScores(probe.features);
  ASSERT_EQ(s.cols, 2);
  for (int r = 0; r < s.rows; ++r) EXPECT_FLOAT_EQ(s.at<float>(r, 0), -s.at<float>(r, 1));
}

TEST(Svm, CirclesAndXorNeedTheRbfKernel) {
  for (const auto& [train, probe] :
       {std::pair{test::circles(400, 3), test::circles(400, 4)},
        std::pair{test::xorProblem(400, 5), test::xorProblem(400, 6)}}) {
    SvmClassifier linear(linearParams()), rbf(rbfParams());
    linear.train(train);
    rbf.train(train);
    const double accLinear = test::accuracy(probe.labels, linear.predict(probe.features));
    const double accRbf = test::accuracy(probe.labels, rbf.predict(probe.features));
    EXPECT_LT(accLinear, 0.75) << "a line cannot separate a ring from its disc or XOR";
    EXPECT_GT(accRbf, 0.97);
  }
}

TEST(Svm, ClassWeightsShiftTheBoundaryTowardsTheLighterClass) {
  // Overlapping blobs: with a heavy weight on class 1, more points are called class 1.
  const TrainingSet d = test::blobs({{0.f, 0.f}, {1.f, 0.f}}, {300, 300}, 0.6f, 2, 7);
  SvmParams p = rbfParams(1.0);
  p.C = 1;
  SvmClassifier plain(p);
  plain.train(d);
  p.classWeights = {1.0, 8.0};
  SvmClassifier weighted(p);
  weighted.train(d);
  auto countOnes = [](const std::vector<int>& v) { return std::count(v.begin(), v.end(), 1); };
  const auto a = countOnes(plain.predict(d.features)), b = countOnes(weighted.predict(d.features));
  EXPECT_GT(b, a + 60) << "plain " << a << " weighted " << b;
  SvmParams negative;
  negative.classWeights = {1.0, -1.0};
  EXPECT_THROW(SvmClassifier{negative}, Error);
  p.classWeights = {1.0, 2.0, 3.0};
  SvmClassifier wrong(p);
  EXPECT_THROW(wrong.train(d), Error);
}

TEST(Svm, OneVsOneAndOneVsAllBothSolveThreeBlobs) {
  const std::vector<std::vector<float>> centres{{0.f, 0.f}, {3.f, 0.f}, {0.f, 3.f}};
  const TrainingSet train = test::blobs(centres, {150, 150, 150}, 0.5f, 2, 8);
  const TrainingSet probe = test::blobs(centres, {150, 150, 150}, 0.5f, 2, 9);
  for (auto strategy : {MultiClassStrategy::OneVsOne, MultiClassStrategy::OneVsAll})
    for (bool probability : {false, true}) {
      SvmParams p = rbfParams(1.0);
      p.strategy = strategy;
      p.probability = probability;
      SvmClassifier svm(p);
      svm.train(train);
      EXPECT_GT(test::accuracy(probe.labels, svm.predict(probe.features)), 0.97)
          << toString(strategy) << " probability " << probability;
      const cv::Mat s = svm.predictScores(probe.features);
      ASSERT_EQ(s.cols, 3);
      if (probability) {
        EXPECT_EQ(svm.scoreKind(), ScoreKind::Probability);
        for (int r = 0; r < s.rows; ++r) EXPECT_NEAR(cv::sum(s.row(r))[0], 1.0, 1e-4);
      } else if (strategy == MultiClassStrategy::OneVsOne) {
        EXPECT_EQ(svm.scoreKind(), ScoreKind::VoteFraction);
        for (int r = 0; r < s.rows; ++r) EXPECT_NEAR(cv::sum(s.row(r))[0], 1.5, 1e-6);  // 3 votes / 2
      } else {
        EXPECT_EQ(svm.scoreKind(), ScoreKind::DecisionValue);
        EXPECT_EQ(svm.supportVectorCount() > 0, true);
      }
    }
}

TEST(Svm, ProbabilityTrainingIsDeterministicForASeed) {
  const TrainingSet d = test::blobs({{0.f, 0.f}, {1.5f, 0.f}, {0.f, 1.5f}}, {80, 80, 80}, 0.6f, 3, 10);
  SvmParams p = rbfParams(1.0);
  p.probability = true;
  p.seed = 42;
  SvmClassifier a(p), b(p);
  a.train(d);
  std::srand(12345);  // unrelated use of rand() between trainings must not matter
  (void)std::rand();
  b.train(d);
  const cv::Mat sa = a.predictScores(d.features), sb = b.predictScores(d.features);
  EXPECT_EQ(cv::norm(sa, sb, cv::NORM_INF), 0.0);
}

TEST(Svm, MatchesLibsvmsOwnPredictorOnTheSavedModel) {
  // Our dense evaluator and libsvm's svm_predict must agree on every label, and svm_load_model
  // must read the file we write (libsvm text format compatibility).
  const TrainingSet train = test::blobs({{0.f, 0.f, 0.f}, {1.f, 1.f, 0.f}, {0.f, 1.f, 1.f}, {1.f, 0.f, 1.f}},
                                    {60, 60, 60, 60}, 0.5f, 5, 11);
  const TrainingSet probe = test::blobs({{0.f, 0.f, 0.f}, {1.f, 1.f, 0.f}, {0.f, 1.f, 1.f}, {1.f, 0.f, 1.f}},
                                    {50, 50, 50, 50}, 0.5f, 5, 12);
  const fs::path dir = tempDir("parity");
  for (auto kernel : {SvmKernel::Rbf, SvmKernel::Linear}) {
    SvmParams p = rbfParams(0.5);
    p.kernel = kernel;
    SvmClassifier svm(p);
    svm.train(train);
    const fs::path path = dir / "m.svm";
    test::saveClassifier(svm, path);
    svm_model* ref = svm_load_model(path.c_str());
    ASSERT_NE(ref, nullptr);
    const cv::Mat scaled = svm.scaler().transform(probe.features);
    const std::vector<int> ours = svm.predict(probe.features);
    std::vector<svm_node> nodes(static_cast<std::size_t>(scaled.cols) + 1);
    int disagree = 0;
    for (int r = 0; r < scaled.rows; ++r) {
      for (int c = 0; c < scaled.cols; ++c) nodes[static_cast<std::size_t>(c)] = {c + 1, scaled.at<double>(r, c)};
      nodes.back().index = -1;
      disagree += static_cast<int>(svm_predict(ref, nodes.data())) != ours[static_cast<std::size_t>(r)];
    }
    svm_free_and_destroy_model(&ref);
    EXPECT_EQ(disagree, 0) << toString(kernel);
  }
  fs::remove_all(dir);
}

TEST(Svm, GammaDefaultsToOneOverDimsAndValidatesParameters) {
  const TrainingSet d = test::blobs({{0.f, 0.f}, {2.f, 2.f}}, {30, 30}, 0.3f, 4, 13);
  SvmClassifier svm(SvmParams{});
  svm.train(d);
  EXPECT_DOUBLE_EQ(svm.effectiveGamma(), 0.25);
  SvmParams bad;
  bad.C = 0;
  EXPECT_THROW(SvmClassifier{bad}, Error);
  bad = SvmParams{};
  bad.eps = -1;
  EXPECT_THROW(SvmClassifier{bad}, Error);
  TrainingSet missing = d;
  missing.classNames.push_back("empty");
  EXPECT_THROW(svm.train(missing), Error);
  EXPECT_THROW(svm.predict(cv::Mat::zeros(3, 5, CV_32F)), Error);  // wrong width
}

TEST(Svm, PredictionIsIdenticalForAnyThreadCount) {
  const TrainingSet d = test::blobs({{0.f, 0.f}, {1.f, 0.f}, {0.f, 1.f}}, {200, 200, 200}, 0.5f, 3, 14);
  for (bool probability : {false, true}) {
    SvmParams p = rbfParams(1.0);
    p.probability = probability;
    p.strategy = MultiClassStrategy::OneVsAll;
    SvmClassifier svm(p);
    svm.train(d);
    const int old = cv::getNumThreads();
    cv::setNumThreads(1);
    const cv::Mat one = svm.predictScores(d.features);
    cv::setNumThreads(4);
    const cv::Mat four = svm.predictScores(d.features);
    cv::setNumThreads(old);
    EXPECT_EQ(cv::norm(one, four, cv::NORM_INF), 0.0);
  }
}
