// Oakland 3-D (real data): the structure classifier against the Lalonde 2006 baseline on the
// documented split (even files train, odd files test), 3 and 5 classes, in one run.
// Runtime: one feature pass over the 10 files (~1.0 M points) serves both groupings.
#include <gtest/gtest.h>

#include <cstdio>

#include "sylva/eval/multiclass_metrics.hpp"
#include "sylva/io/cloud_dataset.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"
#include "test_data.hpp"

namespace sylva::terrain {
namespace {

struct Split {
  std::vector<PointCloud> train, test;
};

const Split& oakland() {
  static const Split split = [] {
    Split s;
    const io::CloudDataset ds = io::openCloudDataset("oakland:" + test::dataPath("oakland").string());
    for (const auto& it : io::splitItems(ds, io::CloudSplit::Train)) s.train.push_back(io::loadCloudItem(it));
    for (const auto& it : io::splitItems(ds, io::CloudSplit::Test)) s.test.push_back(io::loadCloudItem(it));
    return s;
  }();
  return split;
}

eval::MulticlassConfusion score(const std::vector<PointCloud>& clouds, const std::vector<CloudClassification>& res,
                                const io::LabelGrouping& g) {
  std::vector<std::string> names;
  for (const auto& c : g.classes) names.push_back(c.name);
  eval::MulticlassConfusion conf(names);
  for (std::size_t i = 0; i < clouds.size(); ++i)
    conf.add(classesOfLabels(clouds[i].labels, g, "test"), res[i].classOfPoint);
  return conf;
}

void print(const char* what, const eval::MulticlassConfusion& c) {
  std::printf("%s: balanced %.4f overall %.4f |", what, c.balancedAccuracy(), c.overallAccuracy());
  for (int k = 0; k < c.classCount(); ++k)
    std::printf(" %s P %.3f R %.3f", c.classNames()[static_cast<std::size_t>(k)].c_str(), c.precision(k), c.recall(k));
  std::printf("\n");
}

TEST(OaklandStructure, BeatsLalondeOnHeldOutFilesForThreeAndFiveClasses) {
  SYLVA_REQUIRE_DATA("oakland");
  const Split& s = oakland();
  StructureClassifierParams p;
  p.maxSamplesPerClass = 10000;
  p.forest.trees = 50;  // half the CLI default, to keep the test short
  std::vector<StructureFeatures> trainF, testF;
  for (const auto& c : s.train) trainF.push_back(computeStructureFeatures(c, p.features));
  for (const auto& c : s.test) testF.push_back(computeStructureFeatures(c, p.features));
  std::vector<const StructureFeatures*> fp;
  std::vector<const std::vector<std::uint32_t>*> lp;
  for (std::size_t i = 0; i < s.train.size(); ++i) {
    fp.push_back(&trainF[i]);
    lp.push_back(&s.train[i].labels);
  }
  for (const char* name : {"oakland-structure", "oakland-munoz"}) {
    SCOPED_TRACE(name);
    const io::LabelGrouping g = io::builtinGrouping(name);
    StructureClassifier sc(p);
    sc.trainFeatures(fp, lp, g);
    std::vector<CloudClassification> ours;
    for (const auto& f : testF) ours.push_back(sc.classifyFeatures(f));
    LalondeParams lp2;
    lp2.maxSamplesPerClass = 5000;
    LalondeClassifier lc(lp2);
    lc.train(s.train, g);
    std::vector<CloudClassification> base;
    for (const auto& c : s.test) base.push_back(lc.classify(c));
    const auto a = score(s.test, ours, g), b = score(s.test, base, g);
    print((std::string(name) + " structure").c_str(), a);
    print((std::string(name) + " lalonde").c_str(), b);
    EXPECT_GT(a.balancedAccuracy(), b.balancedAccuracy());
    // Floors from the dissertation's own Table 8.1 (other data, 3 classes): mean recall
    // (58.2 + 68.8 + 85.1) / 3 = 70.7 %, lowest per-class recall 58.2 %.
    EXPECT_GE(a.balancedAccuracy(), 0.707);
    // The targets (3 classes >= 0.93, 5 classes >= 0.91) less a 0.03 margin for this
    // test's smaller forest (50 trees) and seed-to-seed spread.
    EXPECT_GE(a.balancedAccuracy(), g.classes.size() == 3 ? 0.93 - 0.03 : 0.91 - 0.03);
    if (g.classes.size() == 3) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(a.recall(k), 0.582) << g.classes[static_cast<std::size_t>(k)].name;
      }
    } else {
      // Honest small-class precision: at least the plain eigen-feature forest's wire
      // precision (0.33), i.e. recall is not bought with a flood of false wires.
      ASSERT_EQ(g.classes[1].name, "wire");
      EXPECT_GE(a.precision(1), 0.33);
    }
  }
}

}  // namespace
}  // namespace sylva::terrain
