// How subcommands plug into the `sylva` CLI.
//
// Each apps/sylva/<name>_command.cpp defines one register function that adds its subcommand to
// the root CLI::App and sets a callback. Callbacks report failure by throwing sylva::Error (main
// prints "sylva: error: <what>" and exits 1, or 64 when the error names an option) or, for batch
// runs that skipped bad items and finished the rest, through finishBatch (run_report.hpp).
// The shared pieces a command adopts (docs/architecture.md "How the CLI is organised"):
// output_folder.hpp (--out, --overwrite, --resume), run_report.hpp (report.json),
// interrupt.hpp (SIGINT/SIGTERM), product_writer.hpp (all-or-nothing files).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace sylva::cli {

struct Context {
  int exitCode = 0;
  bool quiet = false;         // --quiet: no progress lines on stderr
  std::string progressLabel;  // prefix of progress lines while a command runs one of its stages
};

// Exit codes (docs/cli.md "Exit codes"): 0 success; 1 the command failed as a whole (unreadable
// dataset, every item of a batch failed, ...); 2 a batch finished but skipped at least one bad
// item; 64 (EX_USAGE) a usage error: unknown command or option, missing or bad option value;
// 130 interrupted (SIGINT / SIGTERM; interrupt.hpp).
inline constexpr int kExitFailure = 1;
inline constexpr int kExitItemErrors = 2;
inline constexpr int kExitUsage = 64;

void registerIndexCommand(CLI::App& app, Context& ctx);
void registerDetectCommand(CLI::App& app, Context& ctx);
void registerEvalCommand(CLI::App& app, Context& ctx);
void registerSynthCommand(CLI::App& app, Context& ctx);
void registerSynthSceneCommand(CLI::App& synth, Context& ctx);  // `sylva synth scene`, under synth
void registerDemoCommand(CLI::App& app, Context& ctx);
void registerSegmentCommand(CLI::App& app, Context& ctx);
void registerBenchCommand(CLI::App& app, Context& ctx);
void registerDatasetCommand(CLI::App& app, Context& ctx);  // `sylva dataset info`

// The "bench" parent command: returns the existing one or creates it, so several files can add
// `sylva bench <stage>` subcommands (bench_command.cpp).
CLI::App* benchGroup(CLI::App& app);

void registerFeaturesCommand(CLI::App& app, Context& ctx);
void registerBenchTextureCommand(CLI::App& app, Context& ctx);
void registerBenchFeaturesCommand(CLI::App& app, Context& ctx);
void registerTrainStructureCommand(CLI::App& app, Context& ctx);
void registerClassifyCommand(CLI::App& app, Context& ctx);
void registerEvalCloudCommand(CLI::App& app, Context& ctx);  // after registerEvalCommand
void registerBenchSpreadingCommand(CLI::App& app, Context& ctx);
void registerBenchStructureCommand(CLI::App& app, Context& ctx);

// The "train" parent command: returns the existing one or creates it, so several files can add
// `sylva train <method>` subcommands (train_spreading_command.cpp, train_structure_command.cpp).
// Defined in train_group.cpp.
CLI::App* trainGroup(CLI::App& app);
void registerTrainSpreadingCommand(CLI::App& app, Context& ctx);
void registerRelightCommand(CLI::App& app, Context& ctx);
void registerProjectCommand(CLI::App& app, Context& ctx);  // `sylva project` (issue 14)
void registerMapCommand(CLI::App& app, Context& ctx);      // `sylva map` (issue 20)
void registerBagCommand(CLI::App& app, Context& ctx);      // `sylva bag` (issue 20; built with ROS 1)
void registerReportCommand(CLI::App& app, Context& ctx);   // `sylva report` (issue 19)
void registerDepthCommand(CLI::App& app, Context& ctx);      // `sylva depth correct`
void registerEvalDepthCommand(CLI::App& app, Context& ctx);  // after registerEvalCommand
void registerBenchDepthCommand(CLI::App& app, Context& ctx);
void registerPassableCommand(CLI::App& app, Context& ctx);  // `sylva passable` (issue 17)
void registerBenchPassableCommand(CLI::App& app, Context& ctx);
void registerTrainFusionCommand(CLI::App& app, Context& ctx);  // `sylva train fusion` (issue 14)
void registerBenchFusionCommand(CLI::App& app, Context& ctx);  // `sylva bench fusion`
void registerTrainMultiCamCommand(CLI::App& app, Context& ctx);  // `sylva train multicam` (issue 16)
void registerBenchMultiCamCommand(CLI::App& app, Context& ctx);  // `sylva bench multicam`

}  // namespace sylva::cli
