// SpreadingParams through its parameter table (core/param_table.hpp): the docs table is the
// declared one, errors name the dotted path of nested fields, and the flat JSON form of the
// parameter files reads back to the same document (and reads the nested form alike).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/spreading_detector.hpp"
#include "test_data.hpp"

namespace sylva::vegetation {
namespace {

std::string subjectOf(const SpreadingParams& p) {
  try {
    p.validate();
  } catch (const Error& e) {
    return e.subject();
  }
  return "(valid)";
}

TEST(SpreadingParamTable, MethodsDocHoldsTheDeclaredTable) {
  std::ifstream in(test::sourceDir() / "docs/methods.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string table = SpreadingParams::table().markdownTable("spreading");
  EXPECT_NE(ss.str().find(table), std::string::npos) << "regenerate with build/bin/sylva_param_tables:\n" << table;
  // Nested defaults are the spreading detector's, not the member struct's own (k = 100, not 300).
  EXPECT_NE(table.find("| `spreading.segmentation.k` | 100 |"), std::string::npos) << table;
}

// The member structs' own tables (which the spreading table nests) are documented with their
// modules in docs/methods.md.
TEST(SpreadingParamTable, MethodsDocHoldsTheNestedModulesTables) {
  std::ifstream in(test::sourceDir() / "docs/methods.md");
  std::stringstream ss;
  ss << in.rdbuf();
  for (const std::string& table :
       {spectral::IndexParams::table().markdownTable("index"), features::GaborBankParams::table().markdownTable("gabor"),
        features::UnstructuredTextureParams::table().markdownTable("texture"),
        segmentation::ImageParams::table().markdownTable("segmentation")})
    EXPECT_NE(ss.str().find(table), std::string::npos) << "regenerate with build/bin/sylva_param_tables:\n" << table;
}

TEST(SpreadingParamTable, NestedErrorsNameTheWholePath) {
  SpreadingParams p;
  p.texture.bank.kernelSize = 4;
  EXPECT_EQ(subjectOf(p), "spreading.texture.bank.kernelSize");
  p = {};
  p.texture.bank.omega0 = 0.2;  // 5 linear scales reach 2.0 cycles/pixel
  EXPECT_EQ(subjectOf(p), "spreading.texture.bank.omega0");
  p = {};
  p.indexParams.mndviEpsilon = 0;
  EXPECT_EQ(subjectOf(p), "spreading.indexParams.mndviEpsilon");
  p = {};
  p.colourIndex.bias = std::numeric_limits<double>::infinity();
  EXPECT_EQ(subjectOf(p), "spreading.colourIndex.bias");
  p = {};
  p.segmentation.connectivity = 6;
  EXPECT_EQ(subjectOf(p), "spreading.segmentation.connectivity");
  p = {};
  p.tauLow = 0.5;  // above tauUp
  EXPECT_EQ(subjectOf(p), "spreading.tauLow");
  EXPECT_EQ(subjectOf(SpreadingParams{}), "(valid)");
}

TEST(SpreadingParamTable, EveryKeyIsInTheJsonAndSettable) {
  const nlohmann::json j = toJson(SpreadingParams{});
  const std::vector<std::string> keys = SpreadingParams::overrideKeys();
  EXPECT_EQ(keys.size(), j.size());
  for (const std::string& k : keys) EXPECT_TRUE(j.contains(k)) << k;
  // Only the MNDVI fields of the index parameters belong to spreading.
  EXPECT_TRUE(j.contains("indexParams.mndviEpsilon"));
  EXPECT_FALSE(j.contains("indexParams.saviL"));
  SpreadingParams p;
  p.applyOverride("spreading.texture.bank.scaleLaw", "Geometric");
  EXPECT_EQ(p.texture.bank.scaleLaw, features::GaborScaleLaw::Geometric);
  EXPECT_THROW(p.applyOverride("indexParams.saviL", "0.2"), Error);
}

TEST(SpreadingParamTable, FlatAndNestedDocumentsReadAlike) {
  const nlohmann::json flat = {{"segmentation.k", 250}, {"texture.bank.orientations", 8}, {"tauUp", 0.5}};
  const nlohmann::json nested = {{"segmentation", {{"k", 250}}}, {"texture", {{"bank", {{"orientations", 8}}}}},
                                 {"tauUp", 0.5}};
  const SpreadingParams a = spreadingParamsFromJson(flat);
  const SpreadingParams b = spreadingParamsFromJson(nlohmann::json{{"spreading", nested}});
  EXPECT_DOUBLE_EQ(a.segmentation.k, 250.0);
  EXPECT_EQ(a.texture.bank.orientations, 8);
  EXPECT_EQ(toJson(a), toJson(b));
  try {
    (void)spreadingParamsFromJson(nlohmann::json{{"segmentation.kk", 1}});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "spreading.segmentation.kk");
  }
}

TEST(SpreadingParamTable, ShippedParameterFilesRoundTrip) {
  for (const char* name : {"spreading_cwfid.json", "spreading_rgb.json", "spreading_synthetic.json",
                           "spreading_synthetic_led.json"}) {
    std::ifstream in(test::sourceDir() / "data/params" / name);
    const nlohmann::json file = nlohmann::json::parse(in);
    const nlohmann::json& doc = file.contains("spreading") ? file.at("spreading") : file;
    const nlohmann::json written = toJson(loadSpreadingParams(test::sourceDir() / "data/params" / name));
    for (const auto& [key, value] : doc.items()) {
      ASSERT_TRUE(written.contains(key)) << name << ": " << key;
      EXPECT_EQ(written.at(key), value) << name << ": " << key;
    }
  }
}

}  // namespace
}  // namespace sylva::vegetation

namespace sylva::vegetation {
namespace {

// Parameter files from others (issue 21 part 5): a key this version does not know, e.g. from a
// newer sylva or a typo, is refused naming the file and the field, not ignored.
TEST(SpreadingParamFiles, AnUnknownKeyNamesTheFileAndTheField) {
  const auto file = std::filesystem::temp_directory_path() / ("sylva_params_unknown_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << R"({"tauUp": 0.4, "seedSmoothing": 2})";
  try {
    loadSpreadingParams(file);
    ADD_FAILURE() << "a file with an unknown key was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), file.string());
    EXPECT_NE(e.problem().find("seedSmoothing"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("unknown"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace sylva::vegetation
