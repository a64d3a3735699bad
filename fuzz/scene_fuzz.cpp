// libFuzzer target: arbitrary bytes as a simulator scene description (sim::parseSceneDescription,
// what `sylva synth scene --yaml FILE` reads). Every outcome must be a description or
// sylva::Error naming the source; building the scene is not fuzzed (it renders, which is slow).
// Build and run: fuzz/README.md.
#include <cstdint>
#include <string_view>

#include "sylva/core/error.hpp"
#include "sylva/sim/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)sylva::sim::parseSceneDescription(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const sylva::Error&) {
  }
  return 0;
}
