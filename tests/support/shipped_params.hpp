// Test helper: the parameter files shipped in data/params, as the CLI's --params NAME reads them.
#pragma once

#include "test_data.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::test {

// data/params/spreading_cwfid.json: the parameters learned on CWFID.
inline vegetation::SpreadingParams cwfidSpreadingParams() {
  return vegetation::loadSpreadingParams(sourceDir() / "data/params/spreading_cwfid.json");
}

}  // namespace sylva::test
