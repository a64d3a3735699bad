#include "passable_run.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "cli_util.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/passability/blower_jet.hpp"
#include "sylva/vegetation/detector.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using namespace passability;

namespace {

// 8-bit BGR (or grey) copy of a frame file of any depth; Error(file, ...) for other kinds.
cv::Mat readBlowFrame(const fs::path& file) {
  cv::Mat m = io::readImageFile(file);
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  if (m.channels() != 1 && m.channels() != 3) throw Error(file.string(), "expected a grey or colour image");
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 255.0 / 65535.0);
  else if (m.depth() == CV_32F) m.convertTo(m, CV_8U, 255.0);
  else if (m.depth() != CV_8U) throw Error(file.string(), "unsupported pixel type (8/16-bit or float expected)");
  return m;
}

// The MDV: vegetation in the window's first frame and in at least 90 % of the frames after the
// blow. A car or a person passing behind (or in front of) the plants during the blow takes the
// pixels out of the vegetation class while it is there, so it cannot turn a vegetation pixel of the
// first frame into "moving vegetation" (CDnet fall); blown plants stay vegetation while they move.
cv::Mat blowVegetationMask(const PassableRun& run, const std::string& spec) {
  const auto detector = vegetation::makeDetector(spec);
  const auto maskOf = [&](int k) {
    const std::size_t i = static_cast<std::size_t>(run.window.first + k);
    const MultispectralImage image = run.folder.nir.empty() ? io::readImage("rgb", {run.folder.frames[i]})
                                                            : io::readImage("rgb+nir", {run.folder.frames[i], run.folder.nir[i]});
    return cv::Mat(detector->detect(image).mask != 0);
  };
  const cv::Mat first = maskOf(0);
  std::vector<cv::Mat> after(static_cast<std::size_t>(run.window.after));
  cv::parallel_for_(cv::Range(0, run.window.after), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) after[static_cast<std::size_t>(k)] = maskOf(run.window.before + k);
  });
  cv::Mat votes = cv::Mat::zeros(first.size(), CV_16UC1);
  for (const cv::Mat& m : after) cv::add(votes, cv::Scalar(1), votes, m, CV_16U);
  const int needed = static_cast<int>(std::ceil(0.9 * run.window.after - 1e-9));
  return first & (votes >= needed);
}

cv::Mat simulatorJet(const PassableRun& run) {
  const BlowFolder& f = run.folder;
  const std::size_t first = static_cast<std::size_t>(run.window.first);
  if (!f.intrinsics || !f.blowerToWorld || f.poses.size() != f.frames.size())
    throw Error(f.dir.string(), "simulator run without calib.txt P2, poses.txt for every frame or blower_to_world");
  cv::Mat depth = io::readImageFile(f.depth[first]);
  if (depth.type() != CV_32FC1) throw Error(f.depth[first].string(), "expected a float depth TIFF");
  // camera -> blower = (blower -> world)^-1 * (camera -> world)
  const auto toMat44 = [](const cv::Matx34d& m) {
    cv::Matx44d o = cv::Matx44d::eye();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) o(r, c) = m(r, c);
    return o;
  };
  const cv::Matx44d cameraToBlower = toMat44(*f.blowerToWorld).inv() * toMat44(f.poses[first]);
  return jetStrengthMap(BlowerJetParams{}, depth, *f.intrinsics, cameraToBlower.get_minor<3, 4>(0, 0));
}

}  // namespace

void addPassableRunOptions(CLI::App& cmd, PassableRunOptions& o) {
  cmd.add_option("--frames", o.frames, "Folder of the halt's frames (a simulator run or numbered images)")->required();
  cmd.add_option("--before", o.before, "M: frames before the blow (default: the simulator's start frame)");
  cmd.add_option("--after", o.after, "N: frames after the blow starts (default: the rest of a simulator run)");
  cmd.add_option("--blow-start", o.blowStart, "Index of the first frame with the blower on (default: motion.yaml)");
  cmd.add_option("--compensate", o.compensate, "Vibration compensation: ls (eq. 7.5), features (tracks + RANSAC), none")
      ->capture_default_str();
  cmd.add_option("--background", o.background, "Background model: mog2 or mean (Mean & Threshold)")->capture_default_str();
  cmd.add_option("--flow", o.flow, "Dense flow: farneback or dis (fast)")->capture_default_str();
  cmd.add_option("--imu", o.imu, "Per-frame motion: a pose file (poses.txt) or a CSV with dx, dy, theta");
  cmd.add_option("--vegetation", o.vegetation, "MDV detector spec (default index:vinorm with NIR, else spreading)");
  cmd.add_flag("--no-jet", o.noJet, "Do not normalise the mobility by the blower's jet strength");
  cmd.add_option("--set", o.sets, "Override a parameter, e.g. --set passability.mobilityScale=0.8 (repeatable)");
  cmd.add_option("--threads", o.threads, "Threads (0 = all cores)")->capture_default_str();
}

std::string passableFooter() {
  return "Parameters (--set passability.KEY=VALUE):\n" + PassabilityParams::table().helpText("passability") +
         "\nExamples:\n"
         "  sylva synth scene --preset corn-field --sensors camera --frames 40 --wind 20 --size 320x240 --out blow-corn\n"
         "  sylva passable --frames blow-corn --out blow-passable\n"
         "  sylva passable --frames ../shared/data/wallflower-waving-trees --before 20 --after 20 --blow-start 100 "
         "--out wallflower-passable";
}

PassableRun preparePassableRun(const PassableRunOptions& o, const Context& ctx) {
  PassableRun run;
  applySetEntries(run.params, PassabilityParams::table(), "passability", o.sets);
  const auto choose = [&](const char* key, const std::string& value, const char* option, const char* known) {
    try {
      PassabilityParams::table().set(run.params, key, value, "passability");
    } catch (const Error&) {
      throw Error(option, "unknown value '" + value + "' (known: " + known + ")");
    }
  };
  choose("compensation.method", o.compensate, "--compensate", "ls, features, none");
  choose("background.method", o.background, "--background", "mog2, mean");
  choose("flow", o.flow, "--flow", "farneback, dis");
  run.params.validate();
  run.threads = threadCount(o.threads);
  cv::setNumThreads(run.threads);
  run.folder = scanBlowFolder(o.frames);
  run.window = chooseWindow(run.folder, o.before, o.after, o.blowStart);
  const int count = run.window.before + run.window.after;
  Progress progress(static_cast<std::size_t>(count), ctx, "frames");
  for (int k = 0; k < count; ++k) {
    const fs::path& file = run.folder.frames[static_cast<std::size_t>(run.window.first + k)];
    cv::Mat frame = readBlowFrame(file);
    if (!run.sequence.frames.empty() && frame.size() != run.sequence.frames.front().size())
      throw Error(file.string(), "size " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
                                     " differs from the first frame's " + std::to_string(run.sequence.frames.front().cols) +
                                     "x" + std::to_string(run.sequence.frames.front().rows));
    if (!run.sequence.frames.empty() && frame.channels() != run.sequence.frames.front().channels())
      throw Error(file.string(), "colour and grey frames are mixed");
    run.sequence.frames.push_back(frame);
    progress.step(file.filename().string());
  }
  run.sequence.before = run.window.before;
  run.vegetationSpec = !o.vegetation.empty() ? o.vegetation : run.folder.nir.empty() ? "spreading" : "index:vinorm";
  run.sequence.vegetation = blowVegetationMask(run, run.vegetationSpec);
  if (!o.imu.empty()) {
    run.imuFile = o.imu;
    const auto all = readImuFile(o.imu, run.folder, run.window.first, run.sequence.frames.front().size());
    run.sequence.imu.assign(all.begin() + run.window.first, all.begin() + run.window.first + count);
  }
  if (run.folder.simulator && !o.noJet) run.sequence.jet = simulatorJet(run);
  if (o.noJet) run.params.jetNormalise = false;
  return run;
}

void executePassableRun(PassableRun& run) { run.result = PassabilityEstimator(run.params).estimate(run.sequence); }

nlohmann::json passableParametersJson(const PassableRun& run) {
  return {{"passability", PassabilityParams::table().toJson(run.params)},
          {"frames", run.folder.dir.string()},
          {"vegetation", run.vegetationSpec},
          {"imu", run.imuFile.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.imuFile)},
          {"jet_map", !run.sequence.jet.empty()},
          {"threads", run.threads}};
}

nlohmann::json passableSummaryJson(const PassableRun& run) {
  const auto& r = run.result;
  const auto count = [&](PassClass c) { return cv::countNonZero(r.classes == static_cast<int>(c)); };
  int imuFrames = 0, untrusted = 0;
  for (const auto& m : r.motion) {
    imuFrames += m.source == MotionSource::Imu;
    untrusted += !m.trusted;
  }
  return {{"width", run.sequence.frames.front().cols},
          {"height", run.sequence.frames.front().rows},
          {"first_frame", run.window.first},
          {"blow_start", run.window.blowStart()},
          {"before", run.window.before},
          {"after", run.window.after},
          {"pixels", {{"vegetation", cv::countNonZero(run.sequence.vegetation)},
                      {"maf", cv::countNonZero(r.background.maf)},
                      {"mpdv", cv::countNonZero(r.mpdv)},
                      {"passable", count(PassClass::Passable)},
                      {"non_passable", count(PassClass::NonPassable)},
                      {"scored", cv::countNonZero(r.scored)}}},
          {"compensation", {{"imu_frames", imuFrames}, {"untrusted_frames", untrusted}}},
          {"superpixels", r.superpixels.count},
          {"timings", r.timings.toJson()}};
}

std::string passableSummaryLine(const PassableRun& run) {
  const auto j = passableSummaryJson(run);
  char line[256];
  std::snprintf(line, sizeof line, "%s: %d + %d frames, MPDV %d px, passable %d px, non-passable %d px, %.0f ms",
                run.folder.dir.filename().string().c_str(), run.window.before, run.window.after,
                j["pixels"]["mpdv"].get<int>(), j["pixels"]["passable"].get<int>(), j["pixels"]["non_passable"].get<int>(),
                run.result.timings.totalMs());
  return line;
}

}  // namespace sylva::cli
