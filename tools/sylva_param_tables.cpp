// sylva_param_tables — prints the parameter tables of the methods that declare one
// (core/param_table.hpp) as the markdown of docs/methods.md "### Parameters":
//
//   build/bin/sylva_param_tables
//
// tests/terrain/param_docs_test.cpp, tests/calibration/param_docs_test.cpp,
// tests/vegetation/spreading_params_test.cpp and tests/ml/grid_search_test.cpp check that the docs
// hold exactly this text, so the table in the docs, validate(), JSON, --set and help cannot drift
// apart.
#include <cstdio>

#include "sylva/calibration/coarse_calibration.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/features/texture.hpp"
#include "sylva/mapping/occupancy_grid.hpp"
#include "sylva/mapping/terrain_map.hpp"
#include "sylva/ml/grid_search.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"
#include "sylva/vegetation/fusion_classifier.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

int main() {
  using namespace sylva::terrain;
  std::printf("Structure classifier (`StructureClassifierParams`, model documents' `features` = `structure.features`):\n\n%s\n",
              StructureClassifierParams::table().markdownTable("structure").c_str());
  std::printf("Lalonde baseline (`LalondeParams`):\n\n%s\n", LalondeParams::table().markdownTable("lalonde").c_str());
  std::printf("Spreading detector (`SpreadingParams`, parameter files and `--set spreading.KEY=VALUE`):\n\n%s\n",
              sylva::vegetation::SpreadingParams::table().markdownTable("spreading").c_str());
  std::printf("Vegetation indices (`spectral::IndexParams`):\n\n%s\n",
              sylva::spectral::IndexParams::table().markdownTable("index").c_str());
  std::printf("Gabor bank (`features::GaborBankParams`):\n\n%s\n",
              sylva::features::GaborBankParams::table().markdownTable("gabor").c_str());
  std::printf("Unstructured texture (`features::UnstructuredTextureParams`):\n\n%s\n",
              sylva::features::UnstructuredTextureParams::table().markdownTable("texture").c_str());
  std::printf("Image-grid segmentation (`segmentation::ImageParams`):\n\n%s\n",
              sylva::segmentation::ImageParams::table().markdownTable("segmentation").c_str());
  std::printf("SVM grid search (`ml::GridSearchParams`):\n\n%s",
              sylva::ml::GridSearchParams::table().markdownTable("gridSearch").c_str());
  std::printf("\nProjection (`calibration::ProjectionParams`):\n\n%s",
              sylva::calibration::ProjectionParams::table().markdownTable("projection").c_str());
  std::printf("\nCoarse calibration (`calibration::CoarseCalibrationParams`):\n\n%s",
              sylva::calibration::CoarseCalibrationParams::table().markdownTable("coarse").c_str());
  std::printf("\nFusion classifier (`vegetation::FusionParams`):\n\n%s",
              sylva::vegetation::FusionParams::table().markdownTable("fusion").c_str());
  std::printf("\nTerrain map (`mapping::TerrainMapParams`, docs/cli.md \"sylva map\"):\n\n%s",
              sylva::mapping::TerrainMapParams::table().markdownTable("map").c_str());
  std::printf("\nOccupancy grid (`mapping::OccupancyParams`):\n\n%s",
              sylva::mapping::OccupancyParams::table().markdownTable("map").c_str());
  return 0;
}
