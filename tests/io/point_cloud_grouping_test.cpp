// Label groupings: the shipped YAML files, their embedded copies, coverage of every id the real
// datasets hold, and the loader's error paths.
#include <cstdio>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "test_data.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::io {
namespace {

namespace fs = std::filesystem;

TEST(Grouping, EmbeddedCopiesAreIdenticalToTheFiles) {
  const auto names = builtinGroupingNames();
  ASSERT_EQ(names.size(), 10u);
  for (const std::string& n : names) {
    const fs::path file = test::sourceDir() / "data" / "groupings" / builtinGroupingFile(n);
    ASSERT_TRUE(fs::exists(file)) << file;
    EXPECT_EQ(std::string(builtinGroupingYaml(n)), test::readText(file)) << n;
    const LabelGrouping fromFile = loadGrouping(file);
    const LabelGrouping builtin = builtinGrouping(n);
    EXPECT_EQ(fromFile.name, n);
    EXPECT_EQ(fromFile.map, builtin.map);
  }
  EXPECT_THROW(builtinGrouping("oakland"), Error);
}

TEST(Grouping, VegetationGroupingsOfTheCameraLidarDatasets) {
  const LabelGrouping k = builtinGrouping("semantickitti-vegetation");
  ASSERT_EQ(k.classes.size(), 2u);
  EXPECT_EQ(k.classes[0].name, "vegetation");
  EXPECT_EQ(k.classes[1].name, "other");
  EXPECT_EQ(k.classOf(70), 0);
  EXPECT_EQ(k.classOf(71), 1);  // trunk: wood, not foliage
  EXPECT_EQ(k.classOf(72), LabelGrouping::kIgnore);  // terrain: grass and soil under one label
  EXPECT_EQ(k.classOf(40), 1);
  EXPECT_EQ(k.classOf(0), LabelGrouping::kIgnore);
  const LabelGrouping r = builtinGrouping("rellis-vegetation");
  for (std::uint32_t id : {3u, 4u, 19u}) EXPECT_EQ(r.classOf(id), 0) << id;  // grass, tree, bush
  for (std::uint32_t id : {1u, 10u, 15u, 33u}) EXPECT_EQ(r.classOf(id), 1) << id;
  EXPECT_EQ(r.classOf(7), LabelGrouping::kIgnore);  // sky
  // A label image through the grouping: grass, dirt, sky (ignored), 99 (unmapped).
  const cv::Mat ids = (cv::Mat_<std::uint16_t>(1, 4) << 3, 1, 7, 99);
  const GroupedPixels p = groupPixels(ids, r, 0);
  EXPECT_EQ(p.mask.at<std::uint8_t>(0, 0), 255);
  EXPECT_EQ(p.mask.at<std::uint8_t>(0, 1), 0);
  EXPECT_EQ(cv::countNonZero(p.mask), 1);
  EXPECT_EQ(p.counted.at<std::uint8_t>(0, 0), 255);
  EXPECT_EQ(p.counted.at<std::uint8_t>(0, 1), 255);
  EXPECT_EQ(p.counted.at<std::uint8_t>(0, 2), 0);
  EXPECT_EQ(p.counted.at<std::uint8_t>(0, 3), 0);
}

TEST(Grouping, ClassesAndKnownIds) {
  const LabelGrouping s = builtinGrouping("oakland-structure");
  ASSERT_EQ(s.classes.size(), 3u);
  EXPECT_EQ(s.classes[0].name, "scatter");
  EXPECT_EQ(s.classes[1].name, "linear");
  EXPECT_EQ(s.classes[2].name, "surface");
  EXPECT_EQ(s.classOf(1004), 0);
  EXPECT_EQ(s.classOf(1300), 0);
  EXPECT_EQ(s.classOf(1102), 1);
  EXPECT_EQ(s.classOf(1103), 1);
  EXPECT_EQ(s.classOf(1203), 2);
  EXPECT_EQ(s.classOf(1400), 2);
  EXPECT_EQ(s.classOf(1001), LabelGrouping::kIgnore);
  EXPECT_EQ(s.classOf(424242), LabelGrouping::kUnmapped);
  const LabelGrouping m = builtinGrouping("oakland-munoz");
  ASSERT_EQ(m.classes.size(), 5u);
  const std::vector<std::string> names = {"vegetation", "wire", "pole_trunk", "ground", "facade"};
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(m.classes[k].name, names[k]);
  EXPECT_EQ(m.classOf(1300), 0);
  EXPECT_EQ(m.classOf(1101), 1);
  EXPECT_EQ(m.classOf(1303), 2);
  EXPECT_EQ(m.classOf(1200), 3);
  EXPECT_EQ(m.classOf(1401), 4);
  for (std::uint32_t id : {1001u, 1500u, 1501u, 9999u}) EXPECT_EQ(m.classOf(id), LabelGrouping::kIgnore);
  EXPECT_EQ(m.apply({1300, 7, 1101}), (std::vector<int>{0, LabelGrouping::kUnmapped, 1}));
  const Ontology o = m.ontology();
  EXPECT_EQ(o.size(), 5u);
  EXPECT_EQ(o.idOf("wire"), 1);
  const LabelGrouping rs = builtinGrouping("rellis-structure");
  EXPECT_EQ(rs.classOf(3), 0);   // grass
  EXPECT_EQ(rs.classOf(19), 0);  // bush
  EXPECT_EQ(rs.classOf(5), 1);   // pole
  EXPECT_EQ(rs.classOf(10), 2);  // asphalt
  EXPECT_EQ(builtinGrouping("rellis-munoz").classOf(4), 0);  // tree -> vegetation
}

TEST(Grouping, EveryOaklandIdIsMappedOrIgnored) {
  SYLVA_REQUIRE_DATA("oakland");
  std::set<int> ids;
  for (const auto& e : fs::directory_iterator(test::dataPath("oakland"))) {
    std::ifstream in(e.path());
    std::string line;
    while (std::getline(in, line)) {
      int id = 0;
      char name[128];
      long n = 0;
      if (e.path().extension() == ".stats") {
        if (std::sscanf(line.c_str(), " %d -- %127s -- %ld", &id, name, &n) == 3) ids.insert(id);
      } else if (!line.empty() && line[0] == '#') {
        if (std::sscanf(line.c_str(), "# %d -- %127s", &id, name) == 2) ids.insert(id);
      }
    }
    if (e.path().extension() == ".xyz_label_conf")
      for (std::uint32_t l : readOakland(e.path()).cloud.labels) ids.insert(static_cast<int>(l));
  }
  EXPECT_GT(ids.size(), 70u);
  EXPECT_TRUE(ids.count(9999));  // in the data of some files, absent from their headers
  for (const char* g : {"oakland-structure", "oakland-munoz"}) {
    const LabelGrouping grouping = builtinGrouping(g);
    for (int id : ids)
      EXPECT_NE(grouping.classOf(static_cast<std::uint32_t>(id)), LabelGrouping::kUnmapped)
          << g << " lacks id " << id;
    // Every class is reached by some id present in the data.
    std::set<int> used;
    for (int id : ids) used.insert(grouping.classOf(static_cast<std::uint32_t>(id)));
    for (std::size_t k = 0; k < grouping.classes.size(); ++k) EXPECT_TRUE(used.count(static_cast<int>(k))) << g << " class " << k;
  }
}

TEST(Grouping, EveryRellisIdIsMappedOrIgnored) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const fs::path dir = test::dataPath("rellis3d-example");
  std::set<std::uint32_t> ids;
  std::ifstream in(dir / "rellis_ontology.yaml");
  std::string line;
  bool inLabels = false;
  while (std::getline(in, line)) {
    if (line.rfind("labels:", 0) == 0) {
      inLabels = true;
      continue;
    }
    if (inLabels && (line.empty() || line[0] != ' ')) break;
    unsigned id = 0;
    if (inLabels && std::sscanf(line.c_str(), " %u:", &id) == 1) ids.insert(id);
  }
  ASSERT_EQ(ids.size(), 20u);
  for (std::uint32_t raw : readLabelFile(dir / "000104.label")) ids.insert(semanticId(raw));
  for (const char* g : {"rellis-structure", "rellis-munoz", "rellis-terrain"}) {
    const LabelGrouping grouping = builtinGrouping(g);
    for (std::uint32_t id : ids)
      EXPECT_NE(grouping.classOf(id), LabelGrouping::kUnmapped) << g << " lacks id " << id;
  }
}

TEST(Grouping, MalformedFilesThrow) {
  const std::vector<std::string> bad = {
      "classes: [{name: a}]\nmap: {1: b}\n",                     // unknown class
      "classes: [{name: a}, {name: a}]\nmap: {1: a}\n",          // duplicate class
      "classes: [{name: a, color: [1, 2]}]\nmap: {1: a}\n",      // colour size
      "classes: [{name: a, color: [1, 2, 300]}]\nmap: {1: a}\n", // colour range
      "classes: [{name: a}]\nmap: {-1: a}\n",                    // negative id
      "classes: [{name: a}]\nmap: {x: a}\n",                     // non-numeric id
      "classes: [{name: a}]\nmap: {1: a, 01: a}\n",              // same id twice
      "classes: []\nmap: {1: a}\n",                              // no classes
      "classes: [{name: ignore}]\nmap: {}\n",                    // reserved name
      "classes: [{name: a}]\n",                                  // no map
      "classes: [{name: a}\nmap: {1: a}\n",                      // YAML syntax
      "- 1\n- 2\n",                                              // not a mapping
  };
  for (const std::string& y : bad) EXPECT_THROW(parseGrouping(y, "test"), Error) << y;
  const LabelGrouping g = parseGrouping("classes: [{name: a}]\nmap: {5: a, 6: ignore}\n", "t");
  EXPECT_EQ(g.classOf(5), 0);
  EXPECT_EQ(g.classOf(6), LabelGrouping::kIgnore);
}

TEST(Grouping, ResolveByNameOrPath) {
  test::ScratchDir dir;
  test::writeText(dir / "g.yaml", "name: mine\nclasses: [{name: a}]\nmap: {5: a}\n");
  EXPECT_EQ(resolveGrouping((dir / "g.yaml").string()).name, "mine");
  EXPECT_EQ(resolveGrouping("rellis-munoz").name, "rellis-munoz");
  EXPECT_THROW(resolveGrouping((dir / "missing.yaml").string()), Error);
}

}  // namespace
}  // namespace sylva::io
