// sylva — vegetation detection and terrain classification for outdoor robots.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "terrain_support.hpp"
#include "interrupt.hpp"
#include "sylva/core/error.hpp"
#include "sylva/version.hpp"
#include "usage.hpp"

namespace {

// An error naming an option ("--threshold: expected a number ...") is a usage error.
bool namesOption(const sylva::Error& e) { return e.subject().rfind("-", 0) == 0; }

}  // namespace

int main(int argc, char** argv) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"sylva: find vegetation and classify terrain from multispectral images and lidar.",
               "sylva"};
  app.set_version_flag("--version", std::string("sylva ") + sylva::kVersion);
  // --quiet may also come after the subcommand ("sylva detect vegetation ... --quiet"); set
  // before the subcommands are added, which inherit it.
  app.fallthrough();

  sylva::cli::Context ctx;
  app.add_flag("-q,--quiet", ctx.quiet, "No progress output on stderr");
  sylva::cli::registerIndexCommand(app, ctx);
  sylva::cli::registerDetectCommand(app, ctx);
  sylva::cli::registerEvalCommand(app, ctx);
  sylva::cli::registerSynthCommand(app, ctx);
  sylva::cli::registerDemoCommand(app, ctx);
  sylva::cli::registerSegmentCommand(app, ctx);
  sylva::cli::registerBenchCommand(app, ctx);
  sylva::cli::registerFeaturesCommand(app, ctx);
  sylva::cli::registerBenchTextureCommand(app, ctx);
  sylva::cli::registerBenchFeaturesCommand(app, ctx);
  sylva::cli::registerTrainStructureCommand(app, ctx);
  sylva::cli::registerClassifyCommand(app, ctx);
  sylva::cli::registerEvalCloudCommand(app, ctx);
  sylva::cli::registerBenchSpreadingCommand(app, ctx);
  sylva::cli::registerBenchStructureCommand(app, ctx);
  sylva::cli::registerTrainSpreadingCommand(app, ctx);
  sylva::cli::registerRelightCommand(app, ctx);
  sylva::cli::registerDatasetCommand(app, ctx);
  sylva::cli::registerProjectCommand(app, ctx);
  sylva::cli::registerMapCommand(app, ctx);
#ifdef SYLVA_HAVE_ROS1
  sylva::cli::registerBagCommand(app, ctx);
#endif
  sylva::cli::registerReportCommand(app, ctx);
  sylva::cli::registerDepthCommand(app, ctx);
  sylva::cli::registerEvalDepthCommand(app, ctx);
  sylva::cli::registerBenchDepthCommand(app, ctx);
  sylva::cli::registerPassableCommand(app, ctx);
  sylva::cli::registerBenchPassableCommand(app, ctx);
  sylva::cli::registerTrainFusionCommand(app, ctx);
  sylva::cli::registerBenchFusionCommand(app, ctx);
  sylva::cli::registerTrainMultiCamCommand(app, ctx);
  sylva::cli::registerBenchMultiCamCommand(app, ctx);
  sylva::cli::registerTrainTerrainCommand(app, ctx);
  sylva::cli::registerClassifyTerrainCommand(app, ctx);
  sylva::cli::registerEvalTerrainCommand(app, ctx);
  sylva::cli::registerBenchTerrainCommand(app, ctx);
  app.require_subcommand(1);
  // Set after registration: subcommands copy their parent's footer when they are created.
  app.footer(
      "Examples:\n"
      "  sylva demo --out demo-out\n"
      "  sylva detect vegetation --dataset cwfid:../shared/data/cwfid --method index --index ndvi "
      "--threshold 0.3 --out OUT\n"
      "  sylva eval vegetation --dataset cwfid:../shared/data/cwfid --pred OUT\n"
      "Exit codes: 0 success, 1 failed, 2 some items failed, 64 usage error, 130 interrupted.\n"
      "Run 'sylva <command> --help' for the options and examples of one command.");

  std::vector<std::string> args(argv + 1, argv + argc);
  sylva::cli::rewriteHelpWord(args);
  std::string command;  // the command path the arguments select, for "see sylva <command> --help"
  try {
    command = sylva::cli::checkArguments(app, args);
  } catch (const sylva::cli::UsageError& e) {
    std::fprintf(stderr, "%s\n", sylva::cli::usageLine(e).c_str());
    return sylva::cli::kExitUsage;
  }
  sylva::cli::installInterruptHandlers();
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last-first
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s\n", sylva::cli::usageLine({sylva::cli::printableMessage(e.what()), command}).c_str());
    return sylva::cli::kExitUsage;
  } catch (const sylva::cli::Interrupted& e) {
    std::fprintf(stderr, "sylva: interrupted: %s\n", e.what());
    return sylva::cli::kExitInterrupted;
  } catch (const sylva::Error& e) {
    if (namesOption(e)) {
      std::fprintf(stderr, "%s\n", sylva::cli::usageLine({sylva::cli::printableMessage(e.what()), command}).c_str());
      return sylva::cli::kExitUsage;
    }
    std::fprintf(stderr, "sylva: error: %s\n", sylva::cli::printableMessage(e.what()).c_str());
    return sylva::cli::kExitFailure;
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "sylva: error: opencv: %s\n", sylva::cli::printableMessage(e.err).c_str());
    return sylva::cli::kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva: error: %s\n", sylva::cli::printableMessage(e.what()).c_str());
    return sylva::cli::kExitFailure;
  }
  if (sylva::cli::interruptRequested()) {
    // The command finished what it was doing before it could stop; its outputs are complete.
    std::fprintf(stderr, "sylva: interrupted: the run had finished its work; its outputs are complete\n");
    return sylva::cli::kExitInterrupted;
  }
  return ctx.exitCode;
}
