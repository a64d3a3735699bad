// One report schema for every command (docs/report.schema.json, docs/cli.md "Reports").
//
//   {"sylva_version": "0.x", "command": "detect vegetation", "created_utc": "2026-12-21T13:05:00Z",
//    "parameters": {...what the run was given...},
//    "items": [{"id": "002", "error": null, "outputs": {"mask": "002_mask.png", ...}, ...}, ...],
//    "summary": {"items": 40, "written": 39, "failed": 1},
//    "timings": {"total_ms": 812.5, "stages": [{"name": "detect", "ms": 401.2}, {"name": "texture", "ms": null}]},
//    "interrupted": false,
//    "outputs": ["002_mask.png", ..., "report.json"],
//    ...command-specific fields (metrics, classes, ...)}
//
// - Keys are snake_case, except inside "parameters", which mirrors the library's parameter names
//   (the keys of --set and of parameter files).
// - Every output path is relative to OUT (the report's folder); input paths are as given.
// - "outputs" lists every file the run wrote: what --overwrite removes before a rerun.
// - "timings": stages in the order first timed; "ms": null = the stage did not run.
// - summary.items counts the items the run was asked to do (an interrupted run lists fewer).
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sylva/core/stage_timings.hpp"

#include "command.hpp"

namespace sylva::cli {

class RunReport {
 public:
  RunReport(std::string command, std::filesystem::path outDir);

  nlohmann::json& parameters() { return parameters_; }
  // Command-specific top-level fields (merged last; must not reuse the schema's keys).
  nlohmann::json& extra() { return extra_; }

  // The number of items the run was asked to do.
  void setPlanned(std::size_t items) { planned_ = items; }
  // A finished item: `fields` are the command's own fields; `outputs` (name, path under OUT) are
  // listed relative to OUT, per item and in the run's outputs.
  void addItem(const std::string& id, nlohmann::json fields,
               const std::vector<std::pair<std::string, std::filesystem::path>>& outputs = {});
  // A failed item: `error` is the message after "sylva: error: ".
  void addFailedItem(const std::string& id, const std::string& error, nlohmann::json fields = nlohmann::json::object());
  // An item finished by an earlier run and kept by --resume (its JSON as that report had it).
  void addResumedItem(nlohmann::json item);
  // A run-level file (not one item's).
  void addOutput(const std::filesystem::path& path);
  // Every regular file under OUT (for commands whose library writes the files: synth, demo).
  void addFilesUnder(const std::filesystem::path& folder);
  // Adds `ms` to stage `name` (created in first-timed order); nullopt registers a stage not run.
  void addStage(const std::string& name, std::optional<double> ms);
  // Every stage of `timings` through addStage, in its order (a method's own StageTimings).
  void addStages(const StageTimings& timings);
  void markInterrupted() { interrupted_ = true; }

  std::size_t written() const { return written_; }
  std::size_t failed() const { return failed_; }
  bool interrupted() const { return interrupted_; }
  const std::filesystem::path& outDir() const { return outDir_; }
  // `path` relative to OUT when it lies inside, else as given.
  std::string relative(const std::filesystem::path& path) const;

  nlohmann::json toJson() const;
  // Writes OUT/<name> atomically (listing itself in "outputs").
  void write(const std::string& name = "report.json");

 private:
  std::string command_;
  std::filesystem::path outDir_;
  std::chrono::steady_clock::time_point start_;
  nlohmann::json parameters_ = nlohmann::json::object();
  nlohmann::json extra_ = nlohmann::json::object();
  nlohmann::json items_ = nlohmann::json::array();
  std::vector<std::string> outputs_;
  StageTimings stages_;
  std::optional<std::size_t> planned_;
  std::size_t written_ = 0;
  std::size_t failed_ = 0;
  bool interrupted_ = false;
};

// {"total_ms": totalMs, "stages": [{"name", "ms" | null}]} (StageTimings::toJson with that total).
nlohmann::json timingsJson(double totalMs, StageTimings stages);

// Statistics of a float map for a report: {"finite_fraction", "min", "max", "mean"} over its finite
// values; min / max / mean are null when no value is finite.
nlohmann::json finiteStatistics(const cv::Mat& floatMap);

// "2026-12-21T13:05:00Z" (now, UTC).
std::string utcTimestamp();

// The exit code of a batch: 0 when nothing failed, kExitFailure when every item failed,
// kExitItemErrors when some did; an interrupted run exits kExitInterrupted (main).
int batchExitCode(std::size_t written, std::size_t failed);
// Sets ctx.exitCode from the report (keeping a worse code already set).
void finishBatch(Context& ctx, const RunReport& report);

}  // namespace sylva::cli
