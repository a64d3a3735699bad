// libFuzzer target: arbitrary bytes as a spreading parameter file (vegetation::loadSpreadingParams,
// what `--params FILE` and `spreading@params=FILE` read). Every outcome must be parameters that
// validate or sylva::Error; accepted parameters must survive toJson -> spreadingParamsFromJson
// unchanged (the file format round trip). Build and run: fuzz/README.md.
#include <cstdint>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "fuzz_temp.hpp"
#include "sylva/core/error.hpp"
#include "sylva/vegetation/spreading_params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = sylva::fuzz::writeInput("params.json", data, size);
  sylva::vegetation::SpreadingParams params;
  try {
    params = sylva::vegetation::loadSpreadingParams(file);
  } catch (const sylva::Error&) {
    return 0;  // refused with a clear error: fine
  }
  params.validate();  // accepted parameters are valid (throws -> uncaught -> a finding)
  const nlohmann::json once = sylva::vegetation::toJson(params);
  const nlohmann::json twice = sylva::vegetation::toJson(sylva::vegetation::spreadingParamsFromJson(once));
  if (once != twice) std::abort();
  return 0;
}
