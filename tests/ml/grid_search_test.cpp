// Grid search: sensible gamma on circles, determinism, stratified folds.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "synthetic.hpp"
#include "sylva/core/error.hpp"
#include "sylva/ml/grid_search.hpp"
#include "test_data.hpp"

using namespace sylva;
using namespace sylva::ml;

TEST(GridSearch, StratifiedFoldsBalanceEveryClass) {
  std::vector<int> labels;
  for (int i = 0; i < 103; ++i) labels.push_back(i < 90 ? 0 : (i < 100 ? 1 : 2));
  const auto fold = stratifiedFolds(labels, 3, 5, 1);
  for (int k = 0; k < 3; ++k) {
    std::vector<int> perFold(5, 0);
    int n = 0;
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i] == k) {
        ++perFold[static_cast<std::size_t>(fold[i])];
        ++n;
      }
    for (int f = 0; f < 5; ++f) {
      EXPECT_GE(perFold[static_cast<std::size_t>(f)], n / 5);
      EXPECT_LE(perFold[static_cast<std::size_t>(f)], (n + 4) / 5);
    }
  }
  EXPECT_EQ(stratifiedFolds(labels, 3, 5, 1), fold);
  EXPECT_NE(stratifiedFolds(labels, 3, 5, 2), fold);
  EXPECT_THROW(stratifiedFolds(labels, 3, 1, 1), Error);
  EXPECT_THROW(stratifiedFolds({0, 1}, 2, 3, 1), Error);
}

TEST(GridSearch, FindsAWorkingGammaOnCirclesAndIsDeterministic) {
  const TrainingSet d = test::circles(200, 51);
  SvmParams base;
  GridSearchParams g;
  g.log2C = {-1, 7, 4};       // 0.5, 8, 128
  g.log2Gamma = {-9, 5, 2};   // 2^-9 .. 2^5
  g.folds = 4;
  g.seed = 3;
  const GridSearchResult a = gridSearchSvm(d, base, g);
  ASSERT_EQ(a.grid.size(), 3u * 8u);
  EXPECT_GT(a.bestScore, 0.97);
  // Scaled circles have radius ~1: a very small gamma is nearly linear, a huge one memorises.
  EXPECT_GE(a.bestGamma, std::exp2(-5));
  EXPECT_LE(a.bestGamma, std::exp2(5));
  double worst = 1;
  for (const auto& p : a.grid) worst = std::min(worst, p.score);
  EXPECT_LT(worst, 0.8) << "the grid must contain bad points, or the search shows nothing";
  g.parallel = false;
  const GridSearchResult b = gridSearchSvm(d, base, g);
  ASSERT_EQ(b.grid.size(), a.grid.size());
  for (std::size_t i = 0; i < a.grid.size(); ++i) EXPECT_EQ(a.grid[i].score, b.grid[i].score) << i;
  EXPECT_EQ(a.bestC, b.bestC);
  EXPECT_EQ(a.bestGamma, b.bestGamma);
  const auto j = a.toJson();
  EXPECT_EQ(j["grid"].size(), a.grid.size());
  EXPECT_EQ(j["best"]["score"].get<double>(), a.bestScore);
}

TEST(GridSearch, LinearKernelSearchesOnlyC) {
  const TrainingSet d = test::linearlySeparable(120, 52);
  SvmParams base;
  base.kernel = SvmKernel::Linear;
  GridSearchParams g;
  g.log2C = {-3, 3, 3};
  g.folds = 3;
  const auto r = gridSearchSvm(d, base, g);
  EXPECT_EQ(r.grid.size(), 3u);
  EXPECT_EQ(r.bestScore, 1.0);
  EXPECT_EQ(r.bestGamma, 0.0);
}

TEST(GridSearch, CrossValidationSeparatesGoodFromBadKernels) {
  const TrainingSet d = test::xorProblem(200, 53);
  SvmParams rbf;
  rbf.gamma = 2;
  rbf.C = 10;
  SvmParams linear = rbf;
  linear.kernel = SvmKernel::Linear;
  EXPECT_GT(crossValidate(d, rbf, 5, 1), 0.95);
  EXPECT_LT(crossValidate(d, linear, 5, 1), 0.75);
  EXPECT_LT(crossValidate(d, linear, 5, 1, CvMetric::Accuracy), 0.75);
  GridSearchParams bad;
  bad.folds = 1;
  EXPECT_THROW(gridSearchSvm(d, rbf, bad), Error);
}

TEST(GridSearchParams, TableValidatesAndNamesTheAxisField) {
  auto subjectOf = [](const GridSearchParams& g) {
    try {
      g.validate();
    } catch (const Error& e) {
      return e.subject();
    }
    return std::string("(valid)");
  };
  GridSearchParams g;
  EXPECT_EQ(subjectOf(g), "(valid)");
  g.log2C.end = g.log2C.begin - 1;
  EXPECT_EQ(subjectOf(g), "gridSearch.log2C.end");
  g = {};
  g.log2Gamma.step = 0;
  EXPECT_EQ(subjectOf(g), "gridSearch.log2Gamma.step");
  g = {};
  g.folds = 1;
  EXPECT_EQ(subjectOf(g), "gridSearch.folds");
  // --set style overrides and JSON come from the same table.
  GridSearchParams h;
  GridSearchParams::table().set(h, "log2C.step", "1", "gridSearch");
  GridSearchParams::table().set(h, "metric", "accuracy", "gridSearch");
  EXPECT_DOUBLE_EQ(h.log2C.step, 1.0);
  EXPECT_EQ(h.metric, CvMetric::Accuracy);
  GridSearchParams back;
  GridSearchParams::table().readJson(back, GridSearchParams::table().toJson(h), "gridSearch");
  EXPECT_EQ(GridSearchParams::table().toJson(back), GridSearchParams::table().toJson(h));
  // docs/methods.md holds the declared table (build/bin/sylva_param_tables prints it).
  std::ifstream in(test::sourceDir() / "docs/methods.md");
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string table = GridSearchParams::table().markdownTable("gridSearch");
  EXPECT_NE(doc.str().find(table), std::string::npos) << table;
}
