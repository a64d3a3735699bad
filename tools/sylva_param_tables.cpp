// sylva_param_tables — prints the parameter tables of the methods that declare one
// (core/param_table.hpp) as the markdown of docs/methods.md "### Parameters":
//
//   build/bin/sylva_param_tables
//
// tests/terrain/param_docs_test.cpp and tests/calibration/param_docs_test.cpp check that the docs hold exactly this text, so the table in
// the docs, validate(), JSON, --set and help cannot drift apart.
#include <cstdio>

#include "sylva/calibration/coarse_calibration.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"
#include "sylva/vegetation/fusion_classifier.hpp"

int main() {
  using namespace sylva::terrain;
  std::printf("Structure classifier (`StructureClassifierParams`, model documents' `features` = `structure.features`):\n\n%s\n",
              StructureClassifierParams::table().markdownTable("structure").c_str());
  std::printf("Lalonde baseline (`LalondeParams`):\n\n%s", LalondeParams::table().markdownTable("lalonde").c_str());
  std::printf("\nProjection (`calibration::ProjectionParams`):\n\n%s",
              sylva::calibration::ProjectionParams::table().markdownTable("projection").c_str());
  std::printf("\nCoarse calibration (`calibration::CoarseCalibrationParams`):\n\n%s",
              sylva::calibration::CoarseCalibrationParams::table().markdownTable("coarse").c_str());
  std::printf("\nFusion classifier (`vegetation::FusionParams`):\n\n%s",
              sylva::vegetation::FusionParams::table().markdownTable("fusion").c_str());
  return 0;
}
