// The shared run of `sylva passable` and `sylva bench passable`: options, reading the blow window
// (one progress line per frame), the MDV (vegetation mask of the window's first frame), the jet
// map of a simulator run, and the library call.
//
// - MDV: --vegetation SPEC (vegetation/detector.hpp grammar); default index:vinorm when the frames
//   have NIR (simulator runs: VI_norm of §7.2.3), spreading (its RGB-only mode) for colour frames;
//   a pixel is in the MDV when the detector finds vegetation there in the window's first frame and
//   in at least 90 % of the frames after the blow (things passing through are not vegetation).
// - Jet map (simulator runs, unless --no-jet): g of passability/blower_jet.hpp at the surface of each
//   pixel of the first frame (its depth, camera pose and motion.yaml's blower pose).
// - Bad input: mixed frame sizes (Error naming the file that differs), fewer frames than M + N
//   (naming the folder), an IMU file with the wrong count (naming the file).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "passable_input.hpp"
#include "sylva/passability/passability_estimator.hpp"

namespace sylva::cli {

struct PassableRunOptions {
  std::string frames;
  std::optional<int> before, after, blowStart;
  std::string compensate = "ls", background = "mog2", flow = "farneback";
  std::string imu, vegetation;
  bool noJet = false;
  std::vector<std::string> sets;
  int threads = 0;
};

struct PassableRun {
  BlowFolder folder;
  BlowWindow window;
  passability::PassabilityParams params;
  passability::BlowSequence sequence;
  passability::PassabilityResult result;
  std::string vegetationSpec;
  std::string imuFile;
  int threads = 1;
};

void addPassableRunOptions(CLI::App& cmd, PassableRunOptions& o);
std::string passableFooter();

// Parses options, reads the window's frames, the MDV, the IMU file and the jet map.
PassableRun preparePassableRun(const PassableRunOptions& o, const Context& ctx);
// Runs the estimator on the prepared sequence (fills run.result).
void executePassableRun(PassableRun& run);

nlohmann::json passableParametersJson(const PassableRun& run);
// Per-run facts of report.json: frames, window, counts of each class, compensation summary.
nlohmann::json passableSummaryJson(const PassableRun& run);
std::string passableSummaryLine(const PassableRun& run);

}  // namespace sylva::cli
