// Structure classifier and Lalonde baseline on synthetic scenes (analytic classes): ground plane =
// surface, vertical pole = linear, random blob = scatter; model files; error paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/eval/multiclass_metrics.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"
#include "model_files.hpp"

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

double balancedAccuracy(const PointCloud& c, const CloudClassification& r, const LabelGrouping& g) {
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
  const LabelGrouping g = io::builtinGrouping("oakland-structure");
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

// Bitwise row equality with NaN == NaN.
bool sameRow(const cv::Mat& a, int ra, const cv::Mat& b, int rb) {
  for (int c = 0; c < a.cols; ++c) {
    const float x = a.at<float>(ra, c), y = b.at<float>(rb, c);
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
  }
  return true;
}

TEST(TerrainFeatures, VoxelFeaturesDoNotDependOnPointDensity) {
  // Every point twice: a voxel's centroid is unchanged, so every feature must be too (without
  // voxels the radius neighbourhoods double and the density columns change).
  const PointCloud once = syntheticScene(1);
  PointCloud twice = once;
  for (std::size_t i = 0; i < once.size(); ++i) {
    twice.push(once.x[i], once.y[i], once.z[i]);
    twice.labels.push_back(once.labels[i]);
  }
  StructureFeatureParams p;
  ASSERT_GT(p.voxelSize, 0.0f);
  p.neighbourCounts = true;  // the density-dependent columns too
  const StructureFeatures a = computeStructureFeatures(once, p), b = computeStructureFeatures(twice, p);
  ASSERT_EQ(a.names, b.names);
  const int n = static_cast<int>(once.size());
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(sameRow(a.matrix, i, b.matrix, i)) << "point " << i;
    ASSERT_TRUE(sameRow(b.matrix, i, b.matrix, i + n)) << "copy of point " << i;
  }
  p.voxelSize = 0.0f;
  const StructureFeatures c = computeStructureFeatures(once, p), d = computeStructureFeatures(twice, p);
  const int logn = static_cast<int>(std::find(c.names.begin(), c.names.end(), "logn_0.4") - c.names.begin());
  ASSERT_LT(logn, c.matrix.cols);
  EXPECT_NEAR(d.matrix.at<float>(60 * 120 + 60, logn) - c.matrix.at<float>(60 * 120 + 60, logn),
              std::log10(2.0f), 1e-5);
}

TEST(TerrainFeatures, OptionalColumnsAndParameterFiles) {
  StructureFeatureParams p;
  p.contextRadii = {2.4f};
  p.heightContext = true;
  const StructureFeatures f = computeStructureFeatures(syntheticScene(1), p);
  ASSERT_EQ(f.names, structureFeatureNames(p));
  ASSERT_EQ(f.matrix.cols, static_cast<int>(f.names.size()));
  const auto col = [&](const char* name) {
    return static_cast<int>(std::find(f.names.begin(), f.names.end(), name) - f.names.begin());
  };
  ASSERT_LT(col("clin_2.4"), f.matrix.cols);
  ASSERT_LT(col("rel_height"), f.matrix.cols);
  EXPECT_EQ(col("logn_0.4"), f.matrix.cols);  // off by default
  EXPECT_EQ(col("seg_lin"), f.matrix.cols);
  for (int r = 0; r < f.matrix.rows; ++r) {
    const float rel = f.matrix.at<float>(r, col("rel_height")), top = f.matrix.at<float>(r, col("top"));
    ASSERT_GE(rel, 0.0f);
    ASSERT_LE(rel, 1.0f);
    ASSERT_GE(top, 0.0f);
  }
  // The ground grid: planar, horizontal at the context scale, at the bottom of its extent.
  EXPECT_GT(f.matrix.at<float>(60 * 120 + 60, col("cplan_2.4")), 0.9f);
  EXPECT_LT(f.matrix.at<float>(60 * 120 + 60, col("rel_height")), 0.05f);

  const StructureFeatureParams back = StructureFeatureParams::fromJson(p.toJson(), "test");
  EXPECT_EQ(structureFeatureNames(back), structureFeatureNames(p));
  EXPECT_EQ(back.voxelSize, p.voxelSize);
  // A model file from before these options: its columns and its (unvoxelised) behaviour.
  nlohmann::json old = p.toJson();
  for (const char* k : {"voxelSize", "contextRadii", "contextVoxel", "neighbourCounts", "segmentShape",
                        "heightContext"})
    old.erase(k);
  const StructureFeatureParams legacy = StructureFeatureParams::fromJson(old, "test");
  EXPECT_EQ(legacy.voxelSize, 0.0f);
  EXPECT_EQ(structureFeatureNames(legacy).size(), 36u);
  p.voxelSize = -1.0f;
  EXPECT_THROW(p.validate(), Error);
}

TEST(StructureClassifier, FullSegmentFusionGivesOneClassPerSegment) {
  const LabelGrouping g = io::builtinGrouping("oakland-structure");
  StructureClassifierParams p;
  p.forest.trees = 20;
  p.segmentFusion = 1.0;
  StructureClassifier sc(p);
  const PointCloud train = syntheticScene(1), test = syntheticScene(2);
  sc.train({train}, g);
  const StructureFeatures f = computeStructureFeatures(test, p.features);
  const CloudClassification r = sc.classifyFeatures(f);
  std::vector<int> classOfSegment(static_cast<std::size_t>(f.segmentCount), -2);
  for (std::size_t i = 0; i < test.size(); ++i) {
    const int s = f.segment[i];
    if (s < 0) continue;
    int& c = classOfSegment[static_cast<std::size_t>(s)];
    if (c == -2) c = r.classOfPoint[i];
    ASSERT_EQ(c, r.classOfPoint[i]) << "segment " << s;
  }
  p.segmentFusion = 1.5;
  EXPECT_THROW(p.validate(), Error);
}

TEST(StructureClassifier, SeparatesSyntheticClassesAndRoundTripsThroughFiles) {
  const LabelGrouping g = io::builtinGrouping("oakland-structure");
  StructureClassifierParams p;
  p.forest.trees = 30;
  StructureClassifier sc(p);
  sc.train({syntheticScene(1)}, g);
  const PointCloud test = syntheticScene(2);
  const CloudClassification r = sc.classify(test);
  EXPECT_GT(balancedAccuracy(test, r, g), 0.9);

  const auto dir = std::filesystem::temp_directory_path() / "sylva_structure_model_test";
  std::filesystem::create_directories(dir);
  model_files::saveModel(sc, dir / "m.json");
  EXPECT_EQ(cloudModelMethod(io::readJsonFile(dir / "m.json"), "m.json"), "structure");
  const StructureClassifier back = model_files::loadStructure(dir / "m.json");
  EXPECT_EQ(back.classify(test).classOfPoint, r.classOfPoint);
  EXPECT_THROW(model_files::loadLalonde(dir / "m.json"), Error);  // wrong method
  // The factory dispatches on the document's method and checks an expected one.
  const std::unique_ptr<CloudClassifier> any = model_files::loadAny(dir / "m.json");
  EXPECT_STREQ(any->method(), "structure");
  EXPECT_EQ(any->classify(test).classOfPoint, r.classOfPoint);
  EXPECT_THROW(model_files::loadAny(dir / "m.json", "lalonde"), Error);
  std::filesystem::remove(dir / "m.json.classifier");
  EXPECT_THROW(model_files::loadAny(dir / "m.json"), Error);  // a companion is missing
  {
    std::ofstream bad(dir / "bad.json");
    bad << "{\"format\": \"sylva-cloud-model\", \"version\": 1, \"method\": \"structure\"}";
  }
  EXPECT_THROW(model_files::loadStructure(dir / "bad.json"), Error);
  EXPECT_THROW(model_files::loadStructure(dir / "missing.json"), Error);
  std::filesystem::remove_all(dir);
}

// Rows of (class, score0, score1), repeated.
void addRows(cv::Mat& scores, std::vector<int>& cls, int c, float s0, float s1, int times) {
  for (int i = 0; i < times; ++i) {
    const float row[2] = {s0, s1};
    scores.push_back(cv::Mat(1, 2, CV_32F, const_cast<float*>(row)).clone());
    cls.push_back(c);
  }
}

TEST(DecisionTuning, ScalesFollowTheGridAndRespectThePrecisionFloor) {
  // Class 1 is under-scored: half its rows lose at scale 1. Grid values below 1.75 do not help
  // (1.5 * 0.4 = 0.6 ties, and ties go to class 0), 1.75 recovers every class-1 row at the cost
  // of the 5 class-0 rows scored (0.52, 0.48): balanced (100/105 + 1) / 2, precision 10/15.
  cv::Mat scores(0, 2, CV_32F);
  std::vector<int> cls;
  addRows(scores, cls, 0, 0.9f, 0.1f, 100);
  addRows(scores, cls, 0, 0.52f, 0.48f, 5);
  addRows(scores, cls, 1, 0.6f, 0.4f, 5);
  addRows(scores, cls, 1, 0.3f, 0.7f, 5);
  addRows(scores, cls, -1, 0.0f, 1.0f, 50);  // ignored rows never count
  double after = 0, before = 0;
  ml::DecisionRule r = tuneDecisionScales(scores, cls, &after, &before);
  ASSERT_EQ(r.scale.size(), 2u);
  EXPECT_EQ(r.scale[0], 1.0);
  EXPECT_EQ(r.scale[1], 1.75);
  EXPECT_DOUBLE_EQ(before, 0.75);
  EXPECT_DOUBLE_EQ(after, (100.0 / 105.0 + 1.0) / 2.0);
  // Class 1's precision would fall from 1 to 2/3: allowed at keep 0.6, refused at keep 0.8.
  r = tuneDecisionScales(scores, cls, &after, &before, 0.6);
  EXPECT_EQ(r.scale[1], 1.75);
  r = tuneDecisionScales(scores, cls, &after, &before, 0.8);
  EXPECT_EQ(r.scale[1], 1.0);
  EXPECT_DOUBLE_EQ(after, 0.75);
  EXPECT_THROW(tuneDecisionScales(scores, std::vector<int>(3, 0)), Error);
}

TEST(StructureClassifier, DecisionTuningByLeaveOneCloudOutRoundTrips) {
  const LabelGrouping g = io::builtinGrouping("oakland-structure");
  StructureClassifierParams p;
  p.forest.trees = 10;
  p.tuneDecision = true;
  StructureClassifier one(p);
  EXPECT_THROW(one.train({syntheticScene(1)}, g), Error);  // leave-one-out needs two clouds
  StructureClassifier sc(p);
  sc.train({syntheticScene(1), syntheticScene(3)}, g);
  const DecisionTuning& t = sc.decisionTuning();
  ASSERT_TRUE(t.tuned);
  ASSERT_EQ(t.scale.size(), 3u);
  EXPECT_EQ(t.scale[0], 1.0);
  EXPECT_GE(t.balancedAfter, t.balancedBefore);
  EXPECT_EQ(sc.model().decisionRule().scale, t.scale);
  const PointCloud test = syntheticScene(2);
  const CloudClassification r = sc.classify(test);
  EXPECT_GT(balancedAccuracy(test, r, g), 0.9);
  const auto dir = std::filesystem::temp_directory_path() / "sylva_structure_tuning_test";
  std::filesystem::create_directories(dir);
  model_files::saveModel(sc, dir / "m.json");
  const StructureClassifier back = model_files::loadStructure(dir / "m.json");
  EXPECT_EQ(back.decisionTuning().scale, t.scale);
  EXPECT_EQ(back.classify(test).classOfPoint, r.classOfPoint);
  std::filesystem::remove_all(dir);
  p.tunePrecisionKeep = 1.5;
  EXPECT_THROW(p.validate(), Error);
}

TEST(StructureClassifier, UntrainedAndMissingClassesAreErrors) {
  StructureClassifier sc;
  EXPECT_THROW(sc.classify(syntheticScene(1)), Error);
  PointCloud noPole = syntheticScene(1);
  for (auto& l : noPole.labels)
    if (l == kPole) l = kGround;
  // A class without training points: the forest trains and never predicts it; the SVM refuses.
  const LabelGrouping g = io::builtinGrouping("oakland-structure");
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
  const LabelGrouping g = io::builtinGrouping("oakland-structure");
  LalondeParams lp;
  lp.maxSamplesPerClass = 1500;
  LalondeClassifier lc(lp);
  lc.train({syntheticScene(1)}, g);
  ASSERT_EQ(lc.mixtures().size(), 3u);
  const PointCloud test = syntheticScene(2);
  const CloudClassification r = lc.classify(test);
  EXPECT_GT(balancedAccuracy(test, r, g), 0.85);

  const auto path = std::filesystem::temp_directory_path() / "sylva_lalonde_model_test.json";
  model_files::saveModel(lc, path);
  const LalondeClassifier back = model_files::loadLalonde(path);
  EXPECT_EQ(back.classify(test).classOfPoint, r.classOfPoint);
  EXPECT_THROW(model_files::loadStructure(path), Error);
  EXPECT_STREQ(model_files::loadAny(path)->method(), "lalonde");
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
