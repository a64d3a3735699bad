// Structure classifier and Lalonde baseline on synthetic scenes (analytic classes): ground plane =
// surface, vertical pole = linear, random blob = scatter; model files; error paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "sylva/core/error.hpp"
#include "sylva/eval/multiclass_metrics.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"

namespace sylva::terrain {
namespace {

constexpr std::uint32_t kGround = 1202, kPole = 1103, kFoliage = 1300;  // Oakland ids

// A 6 x 6 m ground grid (5 cm), two poles (2 cm steps, 3 m tall) and a 1 m foliage blob.
PointCloud syntheticScene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.004f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  PointCloud c;
  for (int i = 0; i < 120; ++i)
    for (int j = 0; j < 120; ++j) {
      c.push(-3.0f + 0.05f * i + noise(rng), -3.0f + 0.05f * j + noise(rng), noise(rng));
      c.labels.push_back(kGround);
    }
  for (const float px : {1.0f, -1.0f})
    for (int k = 5; k < 150; ++k) {
      c.push(px + noise(rng), 1.0f + noise(rng), 0.02f * k);
      c.labels.push_back(kPole);
    }
  for (int k = 0; k < 3000; ++k) {
    c.push(-2.0f + u(rng), -2.0f + u(rng), 1.5f + u(rng));
    c.labels.push_back(kFoliage);
  }
  return c;
}

double balancedAccuracy(const PointCloud& c, const CloudClassification& r, const io::LabelGrouping& g) {
  std::vector<std::string> names;
  for (const auto& k : g.classes) names.push_back(k.name);
  eval::MulticlassConfusion conf(names);
  conf.add(classesOfLabels(c.labels, g, "test"), r.classOfPoint);
  return conf.balancedAccuracy();
}

TEST(TerrainTraining, DrawCapsEachClassAndIsDeterministic) {
  std::vector<int> cls;
  for (int i = 0; i < 1000; ++i) cls.push_back(i < 900 ? 0 : (i < 990 ? 1 : -1));
  const auto a = drawTrainingRows(cls, 2, 50, 7);
  const auto b = drawTrainingRows(cls, 2, 50, 7);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 100u);
  int zeros = 0;
  for (int r : a) {
    ASSERT_GE(cls[static_cast<std::size_t>(r)], 0);
    zeros += cls[static_cast<std::size_t>(r)] == 0;
  }
  EXPECT_EQ(zeros, 50);
  EXPECT_NE(drawTrainingRows(cls, 2, 50, 8), a);
  EXPECT_EQ(drawTrainingRows(cls, 2, 0, 7).size(), 990u);  // 0 = every labelled point
}

TEST(TerrainTraining, UnmappedLabelIdIsAnError) {
  const io::LabelGrouping g = io::builtinGrouping("oakland-structure");
  EXPECT_THROW(classesOfLabels({1202, 424242}, g, "x"), Error);
  const auto ok = classesOfLabels({1202, 1001}, g, "x");
  EXPECT_EQ(ok[1], -1);  // 1001 undetermined is ignored
}

TEST(TerrainFeatures, HeightAboveGroundIsAnalytic) {
  PointCloud c;
  c.push(0.1f, 0.1f, 5.0f);   // ground of its cell
  c.push(0.2f, 0.3f, 7.5f);   // same cell, 2.5 m up
  c.push(2.2f, 0.3f, 9.0f);   // two cells away: borrows the floor 5.0 (window 3)
  c.push(20.0f, 0.0f, 1.0f);  // alone: its own floor
  const auto h = heightAboveGround(c, usablePoints(c), 1.0f, 3);
  EXPECT_FLOAT_EQ(h[0], 0.0f);
  EXPECT_FLOAT_EQ(h[1], 2.5f);
  EXPECT_FLOAT_EQ(h[2], 4.0f);
  EXPECT_FLOAT_EQ(h[3], 0.0f);
}

TEST(TerrainFeatures, NoReturnPointsGetNoFeaturesAndNamesMatchColumns) {
  PointCloud c = syntheticScene(1);
  c.push(0.0f, 0.0f, 0.0f);  // the "no return" record of KITTI / Ouster files
  c.labels.push_back(kGround);
  StructureFeatureParams p;
  const StructureFeatures f = computeStructureFeatures(c, p);
  ASSERT_EQ(f.matrix.rows, static_cast<int>(c.size()));
  EXPECT_EQ(f.matrix.cols, static_cast<int>(f.names.size()));
  EXPECT_EQ(f.usable.back(), 0);
  EXPECT_EQ(f.segment.back(), -1);
  EXPECT_TRUE(std::isnan(f.matrix.at<float>(f.matrix.rows - 1, 0)));
  // Ground points are planar and horizontal at the first scale.
  const int plan = static_cast<int>(std::find(f.names.begin(), f.names.end(), "plan_0.4") - f.names.begin());
  const int vert = static_cast<int>(std::find(f.names.begin(), f.names.end(), "vert_0.4") - f.names.begin());
  ASSERT_LT(plan, f.matrix.cols);
  EXPECT_GT(f.matrix.at<float>(60 * 120 + 60, plan), 0.9f);
  EXPECT_LT(f.matrix.at<float>(60 * 120 + 60, vert), 0.05f);
  p.ndvier = true;
  EXPECT_THROW(computeStructureFeatures(c, p), Error);  // NDVIER needs an organised scan
}

TEST(StructureClassifier, SeparatesSyntheticClassesAndRoundTripsThroughFiles) {
  const io::LabelGrouping g = io::builtinGrouping("oakland-structure");
  StructureClassifierParams p;
  p.forest.trees = 30;
  StructureClassifier sc(p);
  sc.train({syntheticScene(1)}, g);
  const PointCloud test = syntheticScene(2);
  const CloudClassification r = sc.classify(test);
  EXPECT_GT(balancedAccuracy(test, r, g), 0.9);

  const auto dir = std::filesystem::temp_directory_path() / "sylva_structure_model_test";
  std::filesystem::create_directories(dir);
  sc.save(dir / "m.json");
  EXPECT_EQ(cloudModelMethod(dir / "m.json"), "structure");
  const StructureClassifier back = StructureClassifier::load(dir / "m.json");
  EXPECT_EQ(back.classify(test).classOfPoint, r.classOfPoint);
  EXPECT_THROW(LalondeClassifier::load(dir / "m.json"), Error);  // wrong method
  {
    std::ofstream bad(dir / "bad.json");
    bad << "{\"format\": \"sylva-cloud-model\", \"version\": 1, \"method\": \"structure\"}";
  }
  EXPECT_THROW(StructureClassifier::load(dir / "bad.json"), Error);
  EXPECT_THROW(StructureClassifier::load(dir / "missing.json"), Error);
  std::filesystem::remove_all(dir);
}

TEST(StructureClassifier, UntrainedAndMissingClassesAreErrors) {
  StructureClassifier sc;
  EXPECT_THROW(sc.classify(syntheticScene(1)), Error);
  PointCloud noPole = syntheticScene(1);
  for (auto& l : noPole.labels)
    if (l == kPole) l = kGround;
  // A class without training points: the forest trains and never predicts it; the SVM refuses.
  const io::LabelGrouping g = io::builtinGrouping("oakland-structure");
  StructureClassifierParams sp;
  sp.learner = StructureLearner::Svm;
  StructureClassifier svm(sp);
  EXPECT_THROW(svm.train({noPole}, g), Error);
  StructureClassifierParams fp;
  fp.forest.trees = 10;
  StructureClassifier forest(fp);
  forest.train({noPole}, g);
  const CloudClassification r = forest.classify(syntheticScene(2));
  EXPECT_EQ(std::count(r.classOfPoint.begin(), r.classOfPoint.end(), 1), 0);  // 1 = linear
}

TEST(LalondeClassifier, SaliencyGmmSeparatesSyntheticClassesAndRoundTrips) {
  const io::LabelGrouping g = io::builtinGrouping("oakland-structure");
  LalondeParams lp;
  lp.maxSamplesPerClass = 1500;
  LalondeClassifier lc(lp);
  lc.train({syntheticScene(1)}, g);
  ASSERT_EQ(lc.mixtures().size(), 3u);
  const PointCloud test = syntheticScene(2);
  const CloudClassification r = lc.classify(test);
  EXPECT_GT(balancedAccuracy(test, r, g), 0.85);

  const auto path = std::filesystem::temp_directory_path() / "sylva_lalonde_model_test.json";
  lc.save(path);
  const LalondeClassifier back = LalondeClassifier::load(path);
  EXPECT_EQ(back.classify(test).classOfPoint, r.classOfPoint);
  EXPECT_THROW(StructureClassifier::load(path), Error);
  std::filesystem::remove(path);
}

TEST(LalondeClassifier, MixtureLogLikelihoodIsAnalytic) {
  GaussianMixture3 g;
  g.weights = {1.0};
  g.means = {Eigen::Vector3d(1, 2, 3)};
  g.covs = {Eigen::Matrix3d::Identity() * 4.0};
  g.prepare("test");
  // log N(mu; mu, 4 I) = -1.5 log(2 pi) - 0.5 log(64)
  EXPECT_NEAR(g.logLikelihood(Eigen::Vector3d(1, 2, 3)), -1.5 * std::log(2 * M_PI) - 0.5 * std::log(64.0), 1e-12);
  g.covs[0](2, 2) = -1.0;
  EXPECT_THROW(g.prepare("test"), Error);
}

}  // namespace
}  // namespace sylva::terrain
