// Random forest: accuracy on blobs, determinism for a seed, priors, parameter validation.
#include <gtest/gtest.h>

#include <opencv2/ml.hpp>
#include <unistd.h>

#include <filesystem>

#include "synthetic.hpp"
#include "sylva/core/error.hpp"
#include "sylva/ml/forest.hpp"
#include "classifier_files.hpp"

using namespace sylva;
using namespace sylva::ml;

namespace {
sylva::ml::ForestParams withTrees(int trees) {
  sylva::ml::ForestParams p;
  p.trees = trees;
  return p;
}
[[maybe_unused]] sylva::ml::ForestParams withDepth(int depth) {
  sylva::ml::ForestParams p;
  p.maxDepth = depth;
  return p;
}
}  // namespace

namespace {
const std::vector<std::vector<float>> kCentres{{0.f, 0.f}, {1.5f, 0.f}, {0.f, 1.5f}};
}

TEST(Forest, SolvesBlobsAndXor) {
  ForestClassifier forest(withTrees(50));
  const TrainingSet train = test::blobs({{0.f, 0.f}, {4.f, 0.f}, {0.f, 4.f}}, {100, 100, 100}, 0.5f, 3, 31);
  const TrainingSet probe = test::blobs({{0.f, 0.f}, {4.f, 0.f}, {0.f, 4.f}}, {100, 100, 100}, 0.5f, 3, 32);
  forest.train(train);
  EXPECT_GT(test::accuracy(probe.labels, forest.predict(probe.features)), 0.98);
  const cv::Mat s = forest.predictScores(probe.features);
  for (int r = 0; r < s.rows; ++r) EXPECT_NEAR(cv::sum(s.row(r))[0], 1.0, 1e-5);
  ForestClassifier xorForest(withTrees(50));
  xorForest.train(test::xorProblem(400, 33));
  const TrainingSet xp = test::xorProblem(400, 34);
  EXPECT_GT(test::accuracy(xp.labels, xorForest.predict(xp.features)), 0.97);
}

TEST(Forest, DeterministicForASeedAndSeedMatters) {
  const TrainingSet d = test::blobs(kCentres, {150, 150, 150}, 0.8f, 6, 35);
  const TrainingSet probe = test::blobs(kCentres, {150, 150, 150}, 0.8f, 6, 36);
  ForestParams p;
  p.trees = 20;
  p.seed = 7;
  ForestClassifier a(p), b(p);
  a.train(d);
  cv::theRNG().state = 999;  // unrelated draws from OpenCV's RNG must not matter
  (void)cv::theRNG().uniform(0, 10);
  b.train(d);
  EXPECT_EQ(cv::norm(a.predictScores(probe.features), b.predictScores(probe.features), cv::NORM_INF), 0.0);
  const int old = cv::getNumThreads();
  cv::setNumThreads(1);  // training must not depend on the thread count either
  ForestClassifier single(p);
  single.train(d);
  cv::setNumThreads(old);
  EXPECT_EQ(cv::norm(a.predictScores(probe.features), single.predictScores(probe.features), cv::NORM_INF), 0.0);
  p.seed = 8;
  ForestClassifier c(p);
  c.train(d);
  EXPECT_GT(cv::norm(a.predictScores(probe.features), c.predictScores(probe.features), cv::NORM_INF), 0.0)
      << "a different seed should give a different forest";
}

TEST(Forest, PriorsFavourTheUpweightedClass) {
  const TrainingSet d = test::blobs({{0.f, 0.f}, {1.f, 0.f}}, {300, 300}, 0.7f, 2, 37);
  ForestParams p;
  p.trees = 40;
  p.maxDepth = 4;  // shallow trees: leaves stay mixed so priors can move them
  ForestClassifier plain(p);
  plain.train(d);
  p.classPriors = {1.0, 6.0};
  ForestClassifier weighted(p);
  weighted.train(d);
  auto ones = [](const std::vector<int>& v) { return std::count(v.begin(), v.end(), 1); };
  EXPECT_GT(ones(weighted.predict(d.features)), ones(plain.predict(d.features)) + 30);
}

TEST(Forest, ValidatesParameters) {
  EXPECT_THROW(ForestClassifier(withTrees(0)), Error);
  EXPECT_THROW(ForestClassifier(withDepth(0)), Error);
  ForestParams p;
  p.classPriors = {1.0, 2.0};
  ForestClassifier f(p);
  EXPECT_THROW(f.train(test::blobs(kCentres, {10, 10, 10}, 0.5f, 2, 38)), Error);
  p.classPriors.clear();
  p.activeVarCount = 5;
  ForestClassifier g(p);
  EXPECT_THROW(g.train(test::blobs(kCentres, {10, 10, 10}, 0.5f, 2, 38)), Error);
}

TEST(Forest, VotesEqualOpenCVsOwnGetVotes) {
  // Our flat evaluator must reproduce cv::ml::RTrees::getVotes exactly on the saved model.
  const TrainingSet d = test::blobs(kCentres, {200, 200, 200}, 0.9f, 5, 39);
  const TrainingSet probe = test::blobs(kCentres, {300, 300, 300}, 0.9f, 5, 40);
  ForestClassifier forest(withTrees(25));
  forest.train(d);
  const auto path = std::filesystem::temp_directory_path() /
                    ("sylva_forest_votes_" + std::to_string(::getpid()) + ".yml");
  test::saveClassifier(forest, path);
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  auto rt = cv::ml::RTrees::create();
  rt->read(fs["forest"]);
  std::filesystem::remove(path);
  std::filesystem::remove(path.string() + ".json");
  cv::Mat samples;
  forest.scaler().transform(probe.features).convertTo(samples, CV_32F);
  cv::Mat votes;
  rt->getVotes(samples, votes, 0);
  const cv::Mat ours = forest.predictScores(probe.features);
  ASSERT_EQ(votes.rows, ours.rows + 1);
  int mismatches = 0;
  for (int r = 0; r < ours.rows; ++r)
    for (int c = 0; c < votes.cols; ++c) {
      const int cls = votes.at<int>(0, c);
      mismatches += std::lround(ours.at<float>(r, cls) * 25.0f) != votes.at<int>(r + 1, c);
    }
  EXPECT_EQ(mismatches, 0);
}

TEST(Forest, PredictionIsIdenticalForAnyThreadCount) {
  const TrainingSet d = test::blobs(kCentres, {300, 300, 300}, 0.9f, 4, 45);
  ForestClassifier forest(withTrees(20));
  forest.train(d);
  const int old = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat one = forest.predictScores(d.features);
  cv::setNumThreads(4);
  const cv::Mat four = forest.predictScores(d.features);
  cv::setNumThreads(old);
  EXPECT_EQ(cv::norm(one, four, cv::NORM_INF), 0.0);
}

TEST(Forest, FlatForestEqualsOpenCVWithAnAbsentClass) {
  // Three named classes, samples of classes 0 and 2 only (as RELLIS 000104 has no linear points):
  // the forest trains, never votes for class 1, and its votes equal OpenCV's getVotes exactly.
  TrainingSet d = test::blobs({{0.f, 0.f}, {2.f, 0.f}}, {300, 300}, 0.9f, 4, 46);
  for (int& l : d.labels) l = l == 1 ? 2 : 0;
  d.classNames = {"a", "b", "c"};
  ForestParams p;
  p.trees = 30;
  p.maxDepth = 12;
  ForestClassifier forest(p);
  forest.train(d);
  const TrainingSet probe = test::blobs({{0.f, 0.f}, {2.f, 0.f}}, {400, 400}, 1.2f, 4, 47);
  const auto path = std::filesystem::temp_directory_path() /
                    ("sylva_forest_absent_" + std::to_string(::getpid()) + ".yml");
  test::saveClassifier(forest, path);
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  auto rt = cv::ml::RTrees::create();
  rt->read(fs["forest"]);
  const auto loaded = loadClassifier(path);
  std::filesystem::remove(path);
  std::filesystem::remove(path.string() + ".json");
  cv::Mat samples;
  forest.scaler().transform(probe.features).convertTo(samples, CV_32F);
  cv::Mat votes;
  rt->getVotes(samples, votes, 0);
  const cv::Mat ours = forest.predictScores(probe.features);
  const cv::Mat reloaded = loaded->predictScores(probe.features);
  EXPECT_EQ(cv::norm(ours, reloaded, cv::NORM_INF), 0.0);
  int mismatches = 0;
  for (int r = 0; r < ours.rows; ++r) {
    EXPECT_EQ(ours.at<float>(r, 1), 0.0f);
    for (int c = 0; c < votes.cols; ++c)
      mismatches += std::lround(ours.at<float>(r, votes.at<int>(0, c)) * 30.0f) != votes.at<int>(r + 1, c);
  }
  EXPECT_EQ(mismatches, 0);
  // A dataset with a single populated class is still refused.
  TrainingSet one = d;
  for (int& l : one.labels) l = 0;
  ForestClassifier f1(p);
  EXPECT_THROW(f1.train(one), Error);
}
