// The parameter tables of `sylva map` in docs/cli.md are the ones the code declares.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sylva/mapping/occupancy_grid.hpp"
#include "sylva/mapping/terrain_map.hpp"

namespace sylva::mapping {
namespace {

TEST(MapParamDocs, CliDocHoldsTheDeclaredTables) {
  std::ifstream in(std::string(SYLVA_SOURCE_DIR) + "/docs/cli.md");
  std::stringstream ss;
  ss << in.rdbuf();
  for (const std::string& table :
       {TerrainMapParams::table().markdownTable("map"), OccupancyParams::table().markdownTable("map")})
    EXPECT_NE(ss.str().find(table), std::string::npos) << "regenerate with build/bin/sylva_param_tables:\n" << table;
}

}  // namespace
}  // namespace sylva::mapping
