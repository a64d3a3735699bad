// The parameter tables in docs/methods.md are the ones the code declares (core/param_table.hpp),
// and the tables drive validation with dotted parameter paths.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"

namespace sylva::terrain {
namespace {

std::string methodsDoc() {
  std::ifstream in(std::string(SYLVA_SOURCE_DIR) + "/docs/methods.md");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ParamDocs, MethodsDocHoldsTheDeclaredTables) {
  const std::string doc = methodsDoc();
  const std::string structure = StructureClassifierParams::table().markdownTable("structure");
  const std::string lalonde = LalondeParams::table().markdownTable("lalonde");
  EXPECT_NE(doc.find(structure), std::string::npos) << "regenerate with build/bin/sylva_param_tables:\n" << structure;
  EXPECT_NE(doc.find(lalonde), std::string::npos) << "regenerate with build/bin/sylva_param_tables:\n" << lalonde;
}

std::string subjectOf(const StructureClassifierParams& p) {
  try {
    p.validate();
  } catch (const Error& e) {
    return e.subject();
  }
  return "(valid)";
}

TEST(ParamDocs, ErrorsNameTheDottedPath) {
  StructureClassifierParams p;
  EXPECT_EQ(subjectOf(p), "(valid)");
  p.features.segmentation.knn = 0;
  EXPECT_EQ(subjectOf(p), "structure.features.segmentation.knn");
  p = {};
  p.features.radii = {};
  EXPECT_EQ(subjectOf(p), "structure.features.radii");
  p = {};
  p.svm.C = -1;
  EXPECT_EQ(subjectOf(p), "structure.svm.C");
  p = {};
  p.segmentFusion = 2;
  EXPECT_EQ(subjectOf(p), "structure.segmentFusion");
  StructureFeatureParams f;
  f.groundWindow = 99;
  try {
    f.validate();
    FAIL() << "groundWindow 99 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "features.groundWindow");
  }
}

TEST(ParamDocs, FeatureJsonUsesOneCasingAndReadsEarlierDocuments) {
  StructureFeatureParams p;
  p.radii = {0.3f, 0.6f};
  p.segmentation.knn = 12;
  const nlohmann::json j = p.toJson();
  EXPECT_TRUE(j.contains("minPoints"));
  EXPECT_TRUE(j.at("segmentation").contains("featureWeight"));
  EXPECT_EQ(StructureFeatureParams::fromJson(j, "m.json").toJson(), j);
  // A document of the first model files: snake_case keys, no newer options.
  const auto old = nlohmann::json::parse(R"({"radii": [0.4, 0.8], "min_points": 4, "conditional_radius": 0.8,
      "ground_cell": 1.0, "ground_window": 3, "ndvier": false,
      "segmentation": {"range_k": 1.5, "range_min_size": 100, "knn": 8, "graph_k": 1.0,
                       "graph_min_size": 100, "feature_weight": 0.5}})");
  const StructureFeatureParams back = StructureFeatureParams::fromJson(old, "old.json");
  EXPECT_EQ(back.minPoints, 4);
  EXPECT_EQ(back.voxelSize, 0.0f);  // absent: the behaviour before the option
  EXPECT_TRUE(back.neighbourCounts);
  auto bad = old;
  bad.erase("radii");
  EXPECT_THROW(StructureFeatureParams::fromJson(bad, "bad.json"), Error);
  bad = old;
  bad["segmentation"]["knn"] = "eight";
  EXPECT_THROW(StructureFeatureParams::fromJson(bad, "bad.json"), Error);
}

TEST(ParamDocs, SetOverridesByDottedKey) {
  StructureClassifierParams p;
  const auto& t = StructureClassifierParams::table();
  t.set(p, "features.segmentation.knn", "16", "structure");
  t.set(p, "features.windows", "1x2,3x7", "structure");
  t.set(p, "learner", "svm", "structure");
  EXPECT_EQ(p.features.segmentation.knn, 16);
  ASSERT_EQ(p.features.windows.size(), 2u);
  EXPECT_EQ(p.features.windows[1].halfCols, 7);
  EXPECT_EQ(p.learner, StructureLearner::Svm);
  EXPECT_THROW(t.set(p, "features.nope", "1", "structure"), Error);
}

}  // namespace
}  // namespace sylva::terrain
