// sylva passable — passable vegetation by blowing air (ch. 7): vibration compensation, accumulated
// background subtraction, MPDV = MAF ∩ MDV, dense flow, resistance, the passable map.
//
//   sylva passable --frames DIR [--before M] [--after N] [--blow-start K] [--compensate ls|features|none]
//                  [--background mog2|mean] [--flow farneback|dis] [--imu FILE] [--vegetation SPEC]
//                  [--no-jet] [--set passability.KEY=VALUE ...] --out OUT
//
// Writes OUT/passable.png (green passable, dark green non-passable vegetation, the frame in grey
// elsewhere), classes.png (0 not vegetation, 1 passable, 2 non-passable), resistance.tiff (pixel),
// superpixel_resistance.tiff, maf.png, mpdv.png, vegetation.png (MDV), flow_magnitude.tiff
// (mean px / frame), scored.png (inside the jet), motion.csv (frame, dx, dy, theta, source,
// trusted, inlier share, reason) and report.json. Inputs: passable_input.hpp.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "passable_run.hpp"
#include "product_writer.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"

namespace sylva::cli {
namespace {

namespace fs = std::filesystem;
using passability::MotionSource;

struct PassableOptions {
  PassableRunOptions run;
  std::string out;
  RerunOptions rerun;
};

std::string motionCsv(const PassableRun& r) {
  std::ostringstream s;
  s << "frame,dx,dy,theta,source,trusted,inlier_share,reason\n";
  s.precision(9);
  for (std::size_t i = 0; i < r.result.motion.size(); ++i) {
    const auto& m = r.result.motion[i];
    const char* source = m.source == MotionSource::Imu ? "imu" : m.source == MotionSource::Vision ? "vision" : "none";
    s << r.window.first + static_cast<int>(i) << ',' << m.motion.dx << ',' << m.motion.dy << ',' << m.motion.theta << ','
      << source << ',' << (m.trusted ? 1 : 0) << ',' << m.vision.inlierShare << ',' << m.reason << '\n';
  }
  return s.str();
}

cv::Mat passablePicture(const cv::Mat& frame, const cv::Mat& classes) {
  cv::Mat grey = frame, out;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  out.setTo(cv::Scalar(60, 220, 60), classes == static_cast<int>(passability::PassClass::Passable));
  out.setTo(cv::Scalar(20, 90, 20), classes == static_cast<int>(passability::PassClass::NonPassable));
  return out;
}

void runPassable(const PassableOptions& o, Context& ctx) {
  const fs::path out(o.out);
  const auto t0 = std::chrono::steady_clock::now();
  PassableRun r = preparePassableRun(o.run, ctx);
  prepareOutputFolder(out, o.rerun, "passable");
  executePassableRun(r);
  throwIfInterrupted();

  const auto& res = r.result;
  const fs::path csvPath = out / "motion.csv";
  const std::string csv = motionCsv(r);
  std::vector<Product> products{
      imageProduct(out / "passable.png", passablePicture(r.sequence.frames.front(), res.classes)),
      imageProduct(out / "classes.png", res.classes),
      imageProduct(out / "resistance.tiff", res.resistance),
      imageProduct(out / "superpixel_resistance.tiff", res.superpixelResistance),
      imageProduct(out / "maf.png", res.background.maf),
      imageProduct(out / "mpdv.png", res.mpdv),
      imageProduct(out / "vegetation.png", r.sequence.vegetation),
      imageProduct(out / "flow_magnitude.tiff", res.flowMagnitude),
      imageProduct(out / "scored.png", res.scored),
      {csvPath, [csv](const fs::path& p) { io::writeFileAtomic(p, csv); }}};
  writeAllOrNothing(products);

  RunReport report("passable", out);
  report.parameters() = passableParametersJson(r);
  report.setPlanned(1);
  nlohmann::json outputs = nlohmann::json::object();
  std::vector<std::pair<std::string, fs::path>> named;
  for (const Product& p : products) named.emplace_back(p.path.stem().string(), p.path);
  report.addItem(fs::path(o.run.frames).filename().string(), passableSummaryJson(r), {named.begin(), named.end()});
  report.addStages(res.timings);
  report.addStage("total", millisecondsSince(t0));
  report.write();
  finishBatch(ctx, report);
  if (!ctx.quiet) std::fprintf(stderr, "%s\n", passableSummaryLine(r).c_str());
}

}  // namespace

void registerPassableCommand(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<PassableOptions>();
  CLI::App* cmd = app.add_subcommand(
      "passable", "Passable vegetation by blowing air (ch. 7): MAF, MPDV, flow, resistance, passable map");
  addPassableRunOptions(*cmd, o->run);
  cmd->add_option("-o,--out", o->out, "Output folder (new or empty; see --overwrite)")->required();
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer(passableFooter());
  cmd->callback([o, &ctx]() { runPassable(*o, ctx); });
}

}  // namespace sylva::cli
