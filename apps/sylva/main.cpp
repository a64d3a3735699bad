// sylva — vegetation detection and terrain classification for outdoor robots.
#include <cstdio>
#include <exception>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/version.hpp"

int main(int argc, char** argv) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"sylva: find vegetation and classify terrain from multispectral images and lidar.",
               "sylva"};
  app.set_version_flag("--version", std::string("sylva ") + sylva::kVersion);
  app.footer(
      "Examples:\n"
      "  sylva demo --out demo-out\n"
      "  sylva detect vegetation --dataset cwfid:../shared/data/cwfid --method index --index ndvi "
      "--threshold 0.3 --out OUT\n"
      "  sylva eval vegetation --dataset cwfid:../shared/data/cwfid --pred OUT --out OUT/eval.json\n"
      "Run 'sylva <command> --help' for the options of one command.");
  // Usage errors use the same one-line format as every other error.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("sylva: error: ") + e.what() + " (see sylva --help)\n";
  });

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
  app.require_subcommand(1);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : sylva::cli::kExitFailure;
  } catch (const sylva::Error& e) {
    std::fprintf(stderr, "sylva: error: %s\n", e.what());
    return sylva::cli::kExitFailure;
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "sylva: error: opencv: %s\n", e.err.c_str());
    return sylva::cli::kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva: error: %s\n", e.what());
    return sylva::cli::kExitFailure;
  }
  return ctx.exitCode;
}
