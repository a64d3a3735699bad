// The calibration parameter tables in docs/methods.md are the ones the code declares
// (regenerate with build/bin/sylva_param_tables), and errors name the dotted parameter.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sylva/calibration/coarse_calibration.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/core/error.hpp"

namespace sylva::calibration {
namespace {

TEST(CalibrationParamDocs, MethodsDocHoldsTheDeclaredTables) {
  std::ifstream in(std::string(SYLVA_SOURCE_DIR) + "/docs/methods.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const std::string projection = ProjectionParams::table().markdownTable("projection");
  const std::string coarse = CoarseCalibrationParams::table().markdownTable("coarse");
  EXPECT_NE(doc.find(projection), std::string::npos)
      << "regenerate with build/bin/sylva_param_tables:\n"
      << projection;
  EXPECT_NE(doc.find(coarse), std::string::npos)
      << "regenerate with build/bin/sylva_param_tables:\n"
      << coarse;
}

TEST(CalibrationParamDocs, ErrorsNameTheDottedPath) {
  ProjectionParams p;
  p.minDepthM = 0;
  try {
    p.validate();
    FAIL() << "minDepthM 0 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "projection.minDepthM");
  }
  CoarseCalibrationParams c;
  c.cameraHfovDeg = 180;
  try {
    c.validate();
    FAIL() << "cameraHfovDeg 180 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "coarse.cameraHfovDeg");
  }
}

}  // namespace
}  // namespace sylva::calibration
