#include "sylva/core/stage_timings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "sylva/core/error.hpp"

namespace {

using sylva::StageTimings;

TEST(StageTimings, KeepsInsertionOrderAndSeparatesNotRunFromZero) {
  StageTimings t;
  t.record("segmentation", 4.0);
  t.declare("texture");
  t.record("classify", 0.0);
  t.record("segmentation", 5.0);  // re-recording keeps the position
  ASSERT_EQ(t.stages().size(), 3u);
  EXPECT_EQ(t.stages()[0].name, "segmentation");
  EXPECT_EQ(t.stages()[1].name, "texture");
  EXPECT_EQ(t.stages()[2].name, "classify");
  EXPECT_FALSE(t.ran("texture"));
  EXPECT_TRUE(t.contains("texture"));
  EXPECT_TRUE(t.ran("classify"));
  EXPECT_EQ(t.ms("classify"), 0.0);
  EXPECT_FALSE(t.ms("texture").has_value());
  EXPECT_FALSE(t.ms("unknown").has_value());
  EXPECT_DOUBLE_EQ(t.totalMs(), 5.0);
}

TEST(StageTimings, AddAccumulatesAndExplicitTotalWins) {
  StageTimings t;
  t.declare("eigen");
  t.add("eigen", 1.5);
  t.add("eigen", 2.5);
  EXPECT_DOUBLE_EQ(*t.ms("eigen"), 4.0);
  t.setTotalMs(10.0);
  EXPECT_DOUBLE_EQ(t.totalMs(), 10.0);
}

TEST(StageTimings, JsonHasTheSharedReportShape) {
  StageTimings t;
  t.record("segmentation", 4.1);
  t.declare("texture");
  t.setTotalMs(12.3);
  const auto j = t.toJson();
  const auto expected = nlohmann::json::parse(
      R"({"total_ms": 12.3, "stages": [{"name": "segmentation", "ms": 4.1}, {"name": "texture", "ms": null}]})");
  EXPECT_EQ(j, expected);
  const auto back = StageTimings::fromJson(j, "report.json");
  EXPECT_EQ(back.toJson(), expected);
  EXPECT_FALSE(back.ran("texture"));
}

TEST(StageTimings, AppendMergesByNameInOrder) {
  StageTimings a;
  a.record("organise", 1.0);
  a.declare("texture");
  StageTimings b;
  b.record("segmentation", 2.0);
  b.declare("texture");
  b.record("organise", 0.5);
  a.append(b);
  ASSERT_EQ(a.stages().size(), 3u);
  EXPECT_EQ(a.stages()[2].name, "segmentation");
  EXPECT_DOUBLE_EQ(*a.ms("organise"), 1.5);
  EXPECT_FALSE(a.ran("texture"));
  EXPECT_DOUBLE_EQ(a.totalMs(), 3.5);
}

TEST(StageTimings, BadValuesAndDocumentsThrow) {
  StageTimings t;
  EXPECT_THROW(t.record("x", -1.0), sylva::Error);
  EXPECT_THROW(t.record("x", std::numeric_limits<double>::quiet_NaN()), sylva::Error);
  EXPECT_THROW(t.record("", 1.0), sylva::Error);
  EXPECT_THROW(StageTimings::fromJson(nlohmann::json::parse(R"({"stages": {}})"), "r.json"), sylva::Error);
  EXPECT_THROW(StageTimings::fromJson(nlohmann::json::parse(R"({"stages": [{"name": "a"}]})"), "r.json"),
               sylva::Error);
  EXPECT_THROW(StageTimings::fromJson(
                   nlohmann::json::parse(R"({"stages": [{"name": "a", "ms": 1}, {"name": "a", "ms": 2}]})"), "r.json"),
               sylva::Error);
  try {
    StageTimings::fromJson(nlohmann::json::parse(R"({"stages": [{"name": "a", "ms": -3}]})"), "r.json");
    FAIL() << "negative ms accepted";
  } catch (const sylva::Error& e) {
    EXPECT_EQ(e.subject(), "r.json");
  }
}

TEST(StageTimings, ScopedStageRecordsOnceAndToleratesNull) {
  StageTimings t;
  {
    sylva::ScopedStage s(&t, "work");
    const double ms = s.stop();
    EXPECT_GE(ms, 0.0);
    EXPECT_DOUBLE_EQ(s.stop(), ms);
  }
  EXPECT_TRUE(t.ran("work"));
  ASSERT_EQ(t.stages().size(), 1u);
  { sylva::ScopedStage none(nullptr, "ignored"); }
  EXPECT_EQ(t.stages().size(), 1u);
}

TEST(StageTimings, MedianPerStageOverTheRunsThatRanIt) {
  std::vector<StageTimings> runs(3);
  const double a[] = {5.0, 1.0, 3.0}, total[] = {10.0, 2.0, 7.0};
  for (int i = 0; i < 3; ++i) {
    runs[static_cast<std::size_t>(i)].record("a", a[i]);
    runs[static_cast<std::size_t>(i)].declare("never");
    runs[static_cast<std::size_t>(i)].setTotalMs(total[i]);
  }
  runs[1].record("late", 4.0);  // ran in one run only
  const StageTimings m = StageTimings::median(runs);
  ASSERT_EQ(m.stages().size(), 3u);
  EXPECT_EQ(m.stages()[0].name, "a");
  EXPECT_EQ(m.stages()[2].name, "late");
  EXPECT_DOUBLE_EQ(*m.ms("a"), 3.0);
  EXPECT_DOUBLE_EQ(*m.ms("late"), 4.0);
  EXPECT_FALSE(m.ran("never"));
  EXPECT_DOUBLE_EQ(m.totalMs(), 7.0);
  EXPECT_TRUE(StageTimings::median({}).empty());
}

TEST(StageTimings, MsObjectIsTheFlatItemShape) {
  StageTimings t;
  t.record("seeds", 2.5);
  t.declare("texture");
  t.setTotalMs(9.0);
  const nlohmann::json o = t.toMsObject();
  EXPECT_EQ(o, (nlohmann::json{{"seeds", 2.5}, {"texture", 0.0}, {"total", 9.0}}));
}

}  // namespace
