// sylva bench passable — time the whole passability chain on one blow window (frames already in
// memory: reading and the MDV are not timed), with the per-stage breakdown and, as the reference
// measured in the same run, the same chain with DIS instead of Farnebäck flow.
//
//   sylva bench passable --frames DIR [--before M] [--after N] [--blow-start K] [other passable
//                        options] [--threads 2] [--repeat 5] [--json]
//
// Prints ONE JSON object (with --json):
//   {"stage": "passable", "frames", "width", "height", "before", "after", "threads", "repeat",
//    "flow", "median_ms", "median_cpu_ms", "stages": {"compensation", "background", "flow",
//    "resistance"} (median ms), "reference": {"name": "dis_flow", "median_ms"}, "ratio_to_reference"}
// Every timed call runs once untimed first (bench_timing.hpp).
#include <opencv2/core/utility.hpp>

#include <cstdio>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "bench_timing.hpp"
#include "command.hpp"
#include "passable_run.hpp"
#include "sylva/core/error.hpp"

namespace sylva::cli {
namespace {

struct BenchPassableOptions {
  PassableRunOptions run;
  int repeat = 5;
  bool json = false;
};

void runBenchPassable(const BenchPassableOptions& o, const Context& ctx) {
  if (o.repeat < 1 || o.repeat > 1000) throw Error("--repeat", "must be in [1, 1000]");
  Context quiet = ctx;
  quiet.quiet = true;
  PassableRun run = preparePassableRun(o.run, quiet);
  const passability::PassabilityEstimator estimator(run.params);
  std::vector<StageTimings> stages;
  const Timing chain = medianTiming(o.repeat, [&] { stages.push_back(estimator.estimate(run.sequence).timings); });
  stages.erase(stages.begin());  // the warm-up run
  passability::PassabilityParams fast = run.params;
  fast.flow = passability::FlowMethod::Dis;
  const passability::PassabilityEstimator reference(fast);
  const Timing dis = medianTiming(o.repeat, [&] { reference.estimate(run.sequence); });
  const StageTimings med = StageTimings::median(stages);
  nlohmann::json perStage = nlohmann::json::object();
  for (const StageTiming& s : med.stages()) perStage[s.name] = s.ms ? nlohmann::json(*s.ms) : nlohmann::json(nullptr);
  const nlohmann::json j = {{"stage", "passable"},
                            {"frames", run.folder.dir.string()},
                            {"width", run.sequence.frames.front().cols},
                            {"height", run.sequence.frames.front().rows},
                            {"before", run.window.before},
                            {"after", run.window.after},
                            {"threads", run.threads},
                            {"repeat", o.repeat},
                            {"flow", run.params.flow == passability::FlowMethod::Dis ? "dis" : "farneback"},
                            {"median_ms", chain.wallMs},
                            {"median_cpu_ms", chain.cpuMs},
                            {"stages", perStage},
                            {"reference", {{"name", "dis_flow"}, {"median_ms", dis.wallMs}}},
                            {"ratio_to_reference", chain.wallMs / std::max(1e-9, dis.wallMs)}};
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("passable %dx%d, %d + %d frames, %d thread(s): %.1f ms (compensation %.1f, background %.1f, flow %.1f, "
              "resistance %.1f); with DIS flow %.1f ms\n",
              run.sequence.frames.front().cols, run.sequence.frames.front().rows, run.window.before, run.window.after,
              run.threads, chain.wallMs, perStage.value("compensation", 0.0), perStage.value("background", 0.0),
              perStage.value("flow", 0.0), perStage.value("resistance", 0.0), dis.wallMs);
}

}  // namespace

void registerBenchPassableCommand(CLI::App& app, Context& ctx) {
  CLI::App* cmd = benchGroup(app)->add_subcommand(
      "passable", "Time the passability chain (compensation, MAF, flow, resistance) on one blow window");
  auto o = std::make_shared<BenchPassableOptions>();
  addPassableRunOptions(*cmd, o->run);
  cmd->add_option("--repeat", o->repeat, "Timed repeats (median)")->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->footer(
      "Example:\n"
      "  sylva synth scene --preset corn-field --sensors camera --frames 40 --wind 20 --size 320x240 --out blow-corn\n"
      "  sylva bench passable --frames blow-corn --threads 2 --repeat 5 --json");
  cmd->callback([o, &ctx]() { runBenchPassable(*o, ctx); });
}

}  // namespace sylva::cli
