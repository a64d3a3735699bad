// The output folder of a run (`--out DIR`, always a folder) and the rerun rules (docs/cli.md
// "Reruns and interruptions").
//
// - A run writes into an absent or empty folder. A folder that already holds a run's report is
//   refused unless the user says what to do with it:
//     --overwrite  remove exactly what the previous run listed in its report ("outputs"), plus
//                  temporaries left by a killed run, then run as into an empty folder;
//     --resume     (batch commands) keep the items the previous run finished — its report lists
//                  them without error and their files still exist — and do only the rest.
// - A non-empty folder without a report is never cleared: sylva does not delete files it did not
//   write.
// - Commands that add their report to another run's folder (eval writes eval.json next to the
//   masks it scores) check only their own report (`exclusive = false`).
// - The folder is created and checked writable before any item is computed.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace sylva::cli {

struct RerunOptions {
  bool overwrite = false;
  bool resume = false;
};

// Adds --overwrite and, when the command can resume, --resume (they exclude each other).
void addRerunOptions(CLI::App& cmd, RerunOptions& options, bool canResume);

// What an earlier run left in the folder.
struct PreviousRun {
  nlohmann::json report;  // null when none
  // Items of the previous report without error whose every output still exists, by id.
  std::map<std::string, nlohmann::json> finishedItems(const std::filesystem::path& out) const;
};

// Creates / checks / clears `out` for a run of `command` whose report is OUT/<reportName>.
// Throws sylva::Error(out, ...) saying what is in the way and which option resolves it.
// Returns the previous run (report null unless --resume).
PreviousRun prepareOutputFolder(const std::filesystem::path& out, const RerunOptions& options,
                                const std::string& command, const std::string& reportName = "report.json",
                                bool exclusive = true);

// `--out` given as a file the old way (`--out MODEL.json`, `--out OUT/eval.json`): true and a
// one-line deprecation warning on stderr when `out` ends in `.json`.
bool deprecatedFileOut(const std::string& out, const std::string& command, const std::string& newName);

}  // namespace sylva::cli
