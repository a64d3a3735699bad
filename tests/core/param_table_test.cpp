#include "sylva/core/param_table.hpp"

#include <gtest/gtest.h>

namespace {

using sylva::Bounds;
using sylva::Error;
using sylva::ParamTable;

enum class Mode { Fast, Exact };

struct Inner {
  int k = 8;
  double weight = 0.5;
  static const ParamTable<Inner>& table() {
    static const ParamTable<Inner> t = ParamTable<Inner>()
                                           .integer("k", &Inner::k, Bounds::between(1, 64), "neighbours")
                                           .real("weight", &Inner::weight, Bounds::atLeast(0), "feature weight");
    return t;
  }
};

struct Outer {
  float radius = 0.8f;
  bool on = false;
  Mode mode = Mode::Fast;
  std::vector<float> radii{0.4f, 0.8f};
  Inner inner;
  static const ParamTable<Outer>& table() {
    static const ParamTable<Outer> t =
        ParamTable<Outer>()
            .real("radius", &Outer::radius, Bounds::above(0), "metres")
            .flag("on", &Outer::on, "switch")
            .choice("mode", &Outer::mode, {{"fast", Mode::Fast}, {"exact", Mode::Exact}}, "how")
            .reals("radii", &Outer::radii, 1, 4, Bounds::above(0), "scales")
            .nested("inner", &Outer::inner, Inner::table())
            .rule("radius", [](const Outer& o) { return o.radii.empty() || o.radius <= o.radii.back() * 4; },
                  "must be at most 4 x the largest radius");
    return t;
  }
};

std::string subjectOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.subject();
  }
  return "(no error)";
}

TEST(ParamTable, ValidateNamesTheDottedPath) {
  Outer o;
  EXPECT_NO_THROW(Outer::table().validate(o, "structure.features"));
  o.inner.k = 0;
  EXPECT_EQ(subjectOf([&] { Outer::table().validate(o, "structure.features"); }), "structure.features.inner.k");
  o.inner.k = 8;
  o.radius = 0.0f;  // open lower bound
  EXPECT_EQ(subjectOf([&] { Outer::table().validate(o, "x"); }), "x.radius");
  o.radius = 100.0f;  // passes its range, fails the rule
  EXPECT_EQ(subjectOf([&] { Outer::table().validate(o, "x"); }), "x.radius");
  o.radius = 0.8f;
  o.radii = {};
  EXPECT_EQ(subjectOf([&] { Outer::table().validate(o, "x"); }), "x.radii");
  o.radii = {0.4f, std::numeric_limits<float>::quiet_NaN()};
  EXPECT_EQ(subjectOf([&] { Outer::table().validate(o, "x"); }), "x.radii");
}

TEST(ParamTable, JsonRoundTripsAndKeepsAbsentFields) {
  Outer o;
  o.radius = 1.5f;
  o.on = true;
  o.mode = Mode::Exact;
  o.radii = {0.2f};
  o.inner.weight = 2.0;
  const nlohmann::json j = Outer::table().toJson(o);
  EXPECT_EQ(j["mode"], "exact");
  EXPECT_EQ(j["inner"]["weight"], 2.0);
  Outer back;
  Outer::table().readJson(back, j, "p");
  EXPECT_EQ(Outer::table().toJson(back), j);
  Outer partial;
  Outer::table().readJson(partial, nlohmann::json::parse(R"({"inner": {"k": 3}})"), "p");
  EXPECT_EQ(partial.inner.k, 3);
  EXPECT_EQ(partial.inner.weight, 0.5);  // absent: kept
  EXPECT_EQ(subjectOf([&] { Outer::table().readJson(partial, nlohmann::json::parse(R"({"inner": {"q": 3}})"), "p"); }),
            "p.inner.q");
  EXPECT_EQ(subjectOf([&] { Outer::table().readJson(partial, nlohmann::json::parse(R"({"on": 3})"), "p"); }), "p.on");
}

TEST(ParamTable, SetParsesTextByKind) {
  Outer o;
  const auto& t = Outer::table();
  t.set(o, "radius", "2.5", "p");
  t.set(o, "on", "yes", "p");
  t.set(o, "mode", "EXACT", "p");
  t.set(o, "radii", "0.1, 0.2,0.3", "p");
  t.set(o, "inner.k", "12", "p");
  EXPECT_FLOAT_EQ(o.radius, 2.5f);
  EXPECT_TRUE(o.on);
  EXPECT_EQ(o.mode, Mode::Exact);
  EXPECT_EQ(o.radii, (std::vector<float>{0.1f, 0.2f, 0.3f}));
  EXPECT_EQ(o.inner.k, 12);
  EXPECT_EQ(subjectOf([&] { t.set(o, "inner.k", "1.5", "p"); }), "p.inner.k");
  EXPECT_EQ(subjectOf([&] { t.set(o, "mode", "slow", "p"); }), "p.mode");
  EXPECT_EQ(subjectOf([&] { t.set(o, "nope", "1", "p"); }), "p.nope");
  EXPECT_EQ(subjectOf([&] { t.set(o, "radius", "inf", "p"); }), "p.radius");
}

TEST(ParamTable, DocsListEveryLeafWithDefaultsAndRanges) {
  const auto& t = Outer::table();
  EXPECT_EQ(t.keys(), (std::vector<std::string>{"radius", "on", "mode", "radii", "inner.k", "inner.weight"}));
  const std::string help = t.helpText("structure");
  EXPECT_NE(help.find("structure.inner.k = 8  ([1, 64])  neighbours"), std::string::npos) << help;
  const std::string md = t.markdownTable("structure");
  EXPECT_NE(md.find("| `structure.mode` | fast | fast, exact | how |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `structure.radius` | 0.8 | > 0 | metres |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `structure.radii` | 0.4, 0.8 |"), std::string::npos) << md;
}

TEST(ParamTable, BoundsText) {
  EXPECT_EQ(Bounds::any().text(), "any");
  EXPECT_EQ(Bounds::atLeast(0).text(), ">= 0");
  EXPECT_EQ(Bounds::above(0).text(), "> 0");
  EXPECT_EQ(Bounds::between(0, 1).text(), "[0, 1]");
  EXPECT_TRUE(Bounds::between(0, 1).contains(1));
  EXPECT_FALSE(Bounds::above(0).contains(0));
}

}  // namespace
