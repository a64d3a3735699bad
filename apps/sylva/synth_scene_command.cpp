// sylva synth scene: render a 3D simulator sequence (sim/frames.hpp) — camera, lidar, MultiCam/PMD
// (sim/multicam.hpp) and stereo (sim/stereo.hpp) — with ground truth, calibration, optional wind-driven
// vegetation motion and camera vibration (sim/motion.hpp), and a manifest readable as
// synthetic:DIR.
//
// Everything the user typed is checked before the output folder is touched; if rendering fails
// after the folder was created by this run, the folder is removed again, so a failed run leaves
// no partial dataset behind.
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/sim/frames.hpp"
#include "sylva/sim/multicam.hpp"
#include "sylva/sim/stereo.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
namespace {

struct SceneOptions {
  std::string preset = "forest-trail";
  std::string yaml;
  std::uint64_t seed = 1;
  std::string sensors = "camera,lidar";
  int frames = 1;
  std::string out;
  std::string size = "640x480";
  std::string lidar = "hdl64e";
  std::string lighting = "good";
  bool activeNir = false;
  int bitDepth = 8;
  std::optional<double> step;
  std::optional<int> windFrame;
  double windDuration = 5.0;
  double windStrength = 1.0;
  std::optional<double> vibrationMrad;
  double fps = 30.0;
  int threads = 0;
  std::string spectra;
  std::string setup = "forward";   // MultiCam set-up: forward (rig camera) or look-down (Fig. 5.1(b))
  int groundReference = 0;         // > 0: record the flat-ground reference from this many frames
  double yawDeg = 0.0;             // camera yaw on the robot (left +)
  RerunOptions rerun;
};

// Look-down set-up of ch. 5 (Fig. 5.1(b)): the rig camera (and so the MultiCam, which sits at its
// pose) pitched down by eq. 5.1 so the upper edge of the MultiCam's vertical field of view meets
// the flat ground at kLookDownFarSlantM, inside the 7.49 m unambiguous range of 20 MHz.
constexpr double kLookDownFarSlantM = 7.0;

// The camera files are linear radiometry (what the methods consume); a person looks at an
// sRGB-encoded copy, <stem>_display.png, written next to <stem>_rgb.png.
void writeDisplayCopy(const fs::path& out, const std::string& stem) {
  const fs::path rgb = out / (stem + "_rgb.png");
  if (!fs::is_regular_file(rgb)) return;
  io::writeImageAtomic(out / (stem + "_display.png"), srgbDisplay(io::readImageFile(rgb)));
}

const std::set<std::string>& knownSensors() {
  static const std::set<std::string> k = {"camera", "lidar", "multicam", "stereo"};
  return k;
}

// Error subjects of sim::SimulationParams::validate and friends -> the option the user typed.
[[noreturn]] void rethrowSceneError(const Error& e) {
  static const std::pair<const char*, const char*> kSubjects[] = {
      {"preset", "--preset"},          {"sim.frames", "--frames"},
      {"sim.sensors", "--sensors"},    {"sim.width", "--size"},
      {"sim.frameStepM", "--step"},    {"lidar", "--lidar"},
      {"camera.bitDepth", "--bit-depth"}, {"wind.startFrame", "--wind"},
      {"wind.durationS", "--wind-duration"}, {"wind.strength", "--wind-strength"},
      {"vibration.rotationMrad", "--vibration"}, {"motion.fps", "--fps"}};
  for (const auto& [subject, option] : kSubjects)
    if (e.subject() == subject) throw Error(option, e.problem());
  throw e;
}

std::vector<std::string> splitSensors(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!knownSensors().count(item))
      throw Error("--sensors", "unknown sensor '" + item + "' (known: camera, lidar, multicam, stereo)");
    for (const std::string& s : out)
      if (s == item) throw Error("--sensors", "sensor '" + item + "' given twice");
    out.push_back(item);
  }
  if (out.empty()) throw Error("--sensors", "no sensor selected (known: camera, lidar, multicam, stereo)");
  return out;
}

sim::SimulationParams buildParams(const SceneOptions& o, std::vector<std::string>& external) {
  sim::SimulationParams p;
  try {
    p.preset = o.preset;
    if (!o.yaml.empty()) p.sceneFile = fs::path(o.yaml);
    p.seed = o.seed;
    p.frames = o.frames;
    p.camera = p.lidar = false;
    for (const std::string& s : splitSensors(o.sensors)) {
      if (s == "camera") p.camera = true;
      else if (s == "lidar") p.lidar = true;
      else external.push_back(s);
    }
    const cv::Size size = parseSize(o.size, "--size");
    p.width = size.width;
    p.height = size.height;
    p.lidarModel = o.lidar;
    const auto lighting = synth::parseLighting(o.lighting);
    if (!lighting) throw Error("--lighting", "unknown lighting '" + o.lighting + "'");
    p.cameraParams.lighting = *lighting;
    p.cameraParams.activeNir = o.activeNir;
    p.cameraParams.bitDepth = o.bitDepth;
    p.motion.fps = o.fps;
    if (o.windFrame) {
      p.motion.wind.enabled = true;
      p.motion.wind.startFrame = *o.windFrame;
      p.motion.wind.durationS = o.windDuration;
      p.motion.wind.strength = o.windStrength;
      // §7.4: the robot halts to blow; its running engine shakes the cameras.
      if (o.step && *o.step != 0) throw Error("--step", "must be 0 with --wind: the robot halts while blowing (§7.4)");
      p.frameStepM = 0;
    } else if (o.step) {
      p.frameStepM = *o.step;
    }
    const double vib = o.vibrationMrad ? *o.vibrationMrad : (o.windFrame ? 1.0 : 0.0);
    p.motion.vibration.enabled = vib > 0;
    p.motion.vibration.rotationMrad = vib;
    if (o.vibrationMrad && vib < 0) throw Error("--vibration", "must be >= 0 mrad");
    if (!o.spectra.empty()) {
      if (!fs::is_directory(o.spectra)) throw Error(o.spectra, "spectra folder not found");
      p.spectraDir = fs::path(o.spectra);
    }
    if (o.threads < 0) throw Error("--threads", "must be >= 0 (0 = all cores)");
    if (o.setup != "forward" && o.setup != "look-down")
      throw Error("--setup", "unknown set-up '" + o.setup + "' (known: forward, look-down)");
    const bool multicam = std::find(external.begin(), external.end(), "multicam") != external.end();
    if (o.setup == "look-down") {
      if (!multicam) throw Error("--setup", "look-down is the MultiCam's set-up: add multicam to --sensors");
      const sim::MultiCamModel mc = sim::MultiCamModel::standard();
      const double vfov = 2.0 * std::atan(0.5 * mc.colour.height / mc.colour.fy) * 180.0 / M_PI;
      p.rig.cameraPitchDeg = sim::lookDownPitchDeg(p.rig.cameraHeightM, kLookDownFarSlantM, vfov);
    }
    if (!(std::abs(o.yawDeg) <= 90)) throw Error("--yaw", "must be in [-90, 90] degrees");
    p.rig.cameraYawDeg = o.yawDeg;
    if (o.groundReference < 0 || o.groundReference > 256) throw Error("--ground-reference", "must be in [0, 256] frames");
    if (o.groundReference > 0 && !multicam) throw Error("--ground-reference", "needs multicam in --sensors");
    p.externalSensors = static_cast<int>(external.size());
    p.validate();
    // Parse the scene description now (bad YAML / unknown preset) rather than after mkdir.
    if (p.sceneFile) {
      if (!fs::is_regular_file(*p.sceneFile)) throw Error(o.yaml, "scene description not found");
      (void)sim::loadSceneDescription(*p.sceneFile);
    } else {
      (void)sim::presetDescription(p.preset);
    }
  } catch (const Error& e) {
    rethrowSceneError(e);
  }
  return p;
}

void runScene(const SceneOptions& o, Context& ctx) {
  std::vector<std::string> external;
  const sim::SimulationParams params = buildParams(o, external);
  const fs::path out = o.out;
  if (o.threads > 0) cv::setNumThreads(o.threads);
  const bool created = !fs::exists(out);
  prepareOutputFolder(out, o.rerun, "synth scene");
  RunReport report("synth scene", out);
  report.parameters() = {{"preset", o.yaml.empty() ? o.preset : std::string()}, {"yaml", o.yaml},
                         {"seed", params.seed},  {"sensors", o.sensors},  {"frames", params.frames},
                         {"size", o.size},       {"lidar", o.lidar},      {"lighting", o.lighting},
                         {"active_nir", o.activeNir}, {"bit_depth", o.bitDepth}, {"fps", o.fps},
                         {"spectra", o.spectra.empty() ? "baked" : o.spectra}, {"setup", o.setup},
                         {"camera_pitch_deg", params.rig.cameraPitchDeg}, {"camera_yaw_deg", params.rig.cameraYawDeg},
                         {"ground_reference_frames", o.groundReference}};
  report.setPlanned(static_cast<std::size_t>(params.frames));
  Progress progress(static_cast<std::size_t>(params.frames), ctx, "frames");
  const bool multicam = std::find(external.begin(), external.end(), "multicam") != external.end();
  const bool stereo = std::find(external.begin(), external.end(), "stereo") != external.end();
  // MultiCam and stereo sit at the rig camera's pose (same optical centre; stereo: left view) and
  // render the frame's wind-displaced scene; in motion sequences they see the same static leaves.
  sim::MultiCamModel mcModel = sim::MultiCamModel::standard();
  sim::MultiCamParams mcParams;
  mcParams.colour = params.cameraParams;
  sim::StereoModel stModel = sim::StereoModel::standard();
  sim::CameraParams stParams = params.cameraParams;
  if (params.motion.active()) mcParams.colour.leafFrame = stParams.leafFrame = 0;
  sim::SimulationResult result;
  try {
    result = sim::writeFrames(params, out, [&](const sim::FrameContext& f) {
      if (multicam && o.groundReference > 0 && f.frame == 0) {
        // §5.2's reference: the same mount over a flat, level, empty ground (no vibration).
        sim::SimulationParams still = params;
        still.motion = {};
        const sim::Scene flat = sim::buildScene(sim::SceneDescription{}, params.seed);
        sim::MultiCamModel refModel = mcModel;
        refModel.colour.pose = sim::rigPoses(flat, still, 0).camera;
        const cv::Mat range = sim::renderFlatGroundReference(refModel, mcParams, f.table, params.seed, o.groundReference);
        sim::writeFlatGroundReference(out, range, params.rig.cameraHeightM, params.rig.cameraPitchDeg,
                                      o.groundReference);
      }
      if (multicam) {
        mcModel.colour.pose = f.poses.camera;
        sim::writeMultiCamFrame(out, f.frame,
                                sim::renderMultiCam(f.scene, mcModel, mcParams, f.table, params.seed,
                                                    static_cast<std::uint64_t>(f.frame)),
                                mcModel);
        if (params.motion.active()) {
          // §7.4 records the blow with the MultiCam: its colour image gets the motion truth too
          // (same leaf draws as its renderCamera call, leafFrame 0).
          sim::CameraModel next = mcModel.colour;
          next.pose = sim::rigPoses(f.scene, params, f.frame + 1).camera;
          const sim::MotionTruth mt = sim::renderMotionTruth(f.scene, f.animator, params.motion, mcModel.colour, next,
                                                             mcParams.colour, params.seed, f.frame);
          char stem[32];
          std::snprintf(stem, sizeof stem, "multicam_%04d", f.frame);
          sim::writeFlo(out / (std::string(stem) + "_flow.flo"), mt.flow);
          io::writeImageAtomic(out / (std::string(stem) + "_moved.png"), mt.moved);
          io::writeImageAtomic(out / (std::string(stem) + "_displacement.tiff"), mt.windOffset);
        }
      }
      if (stereo) {
        stModel.left.pose = f.poses.camera;
        sim::writeStereoFrame(out, f.frame, sim::renderStereo(f.scene, stModel, stParams, f.table, params.seed,
                                                              static_cast<std::uint64_t>(f.frame)));
      }
      char id[16];
      std::snprintf(id, sizeof id, "%04d", f.frame);
      writeDisplayCopy(out, std::string("camera_") + id);
      writeDisplayCopy(out, std::string("multicam_") + id);
      report.addItem(std::string("frame_") + id, {{"frame", f.frame}, {"time_s", f.timeS}});
      progress.step(std::string("frame ") + id);
      throwIfInterrupted();  // between frames: the frame just written is complete
    });
    if (multicam) {
      // The mount of the optical centre above the robot's ground (zero roll / yaw): what the
      // flat-ground reconstruction of §5.2 assumes and checks the reference against.
      sim::writeMultiCamCalib(out, mcModel, mcParams.pmd, params.rig.cameraHeightM, params.rig.cameraPitchDeg);
    }
    if (stereo) sim::writeStereoCalib(out, stModel);
  } catch (const Interrupted&) {
    report.markInterrupted();
    report.addFilesUnder(out);
    report.write();
    throw Interrupted(std::to_string(report.written()) + " of " + std::to_string(params.frames) +
                      " frame(s) written; no manifest.csv: " + (out / "report.json").string() +
                      " is marked interrupted (rerun with --overwrite)");
  } catch (...) {
    if (created) {
      std::error_code ec;
      fs::remove_all(out, ec);
    }
    throw;
  }
  report.addStages(result.timings);
  report.addFilesUnder(out);
  report.write();
  const std::string scene = params.sceneFile ? params.sceneFile->string() : params.preset;
  std::printf("sylva synth scene: %d frame(s) of %s (seed %llu, sensors %s) in %s, %.1f s", result.frames,
              scene.c_str(), static_cast<unsigned long long>(params.seed), o.sensors.c_str(), o.out.c_str(),
              result.timings.totalMs() / 1000.0);
  if (!result.manifest.empty()) std::printf("; use it as --dataset synthetic:%s", o.out.c_str());
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

void registerSynthSceneCommand(CLI::App& synth, Context& ctx) {
  CLI::App* cmd = synth.add_subcommand(
      "scene", "Render a 3D scene sequence (camera R/G/B/NIR, lidar, MultiCam/PMD, stereo) with exact ground truth and optional wind motion");
  // Options of `sylva synth` (v1) must not be taken silently for this command's.
  cmd->fallthrough(false);
  auto o = std::make_shared<SceneOptions>();
  cmd->add_flag("-q,--quiet", ctx.quiet, "No progress output on stderr");
  cmd->add_option("-o,--out", o->out, "Output folder, new or empty (becomes the dataset synthetic:DIR)")->required();
  addRerunOptions(*cmd, o->rerun, false);
  auto* preset = cmd->add_option("--preset", o->preset, "Scene preset: forest-trail, corn-field, campus, off-road-tall-grass")
                     ->capture_default_str();
  cmd->add_option("--yaml", o->yaml, "Scene description file (YAML, docs/simulator.md) instead of a preset")
      ->excludes(preset);
  cmd->add_option("--seed", o->seed, "Random seed of the scene layout and every stochastic draw")->capture_default_str();
  cmd->add_option("--sensors", o->sensors, "Comma-separated: camera, lidar, multicam, stereo")->capture_default_str();
  cmd->add_option("--frames", o->frames, "Number of frames")->capture_default_str();
  cmd->add_option("--size", o->size, "Camera image size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--lidar", o->lidar, "Lidar model: hdl64e, os1-64, lms221")->capture_default_str();
  cmd->add_option("--lighting", o->lighting, "Lighting group: good, under-exposure, over-exposure, shining, shadow")
      ->capture_default_str();
  cmd->add_flag("--active-nir", o->activeNir, "Add the camera's active 870 nm NIR source");
  cmd->add_option("--bit-depth", o->bitDepth, "Bits per camera sample (8 or 16)")->capture_default_str();
  cmd->add_option("--step", o->step, "Metres the robot drives along the trail per frame (default 1; 0 with --wind)");
  cmd->add_option("--wind", o->windFrame,
                  "Switch the blower at the robot's front on at this frame (robot halted; writes motion truth)");
  cmd->add_option("--wind-duration", o->windDuration, "Seconds the blower runs")->capture_default_str();
  cmd->add_option("--wind-strength", o->windStrength, "Scale of every plant's bending amplitude")->capture_default_str();
  cmd->add_option("--vibration", o->vibrationMrad,
                  "Camera vibration, rms rotation per frame in mrad (default 1 with --wind, else 0 = off)");
  cmd->add_option("--fps", o->fps, "Frame rate of the sequence (time between frames)")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Render threads (0 = all cores); output is identical for any count")
      ->capture_default_str();
  cmd->add_option("--spectra", o->spectra, "Folder of measured spectra; default: the baked table");
  cmd->add_option("--setup", o->setup,
                  "Camera set-up: forward (pitch 5 deg) or look-down (ch. 5 Fig. 5.1(b): pitch of eq. 5.1, far edge "
                  "of the MultiCam's view 7 m away on flat ground)")
      ->capture_default_str();
  cmd->add_option("--yaw", o->yawDeg,
                  "Camera yaw on the robot, degrees (left +): e.g. a look-down MultiCam watching the trail's edge")
      ->capture_default_str();
  cmd->add_option("--ground-reference", o->groundReference,
                  "Also record the MultiCam's flat-ground reference (§5.2) averaged over N frames: "
                  "multicam_ground_reference.tiff/.yaml")
      ->capture_default_str();
  cmd->footer(
      "Writes <sensor>_<frame>_<what>.<ext> files (camera_0000_rgb.png, camera_0000_nir.png (linear),\n"
      "camera_0000_display.png (sRGB, for people),\n"
      "camera_0000_labels.png, camera_0000_truth.png, camera_0000_depth.tiff, lidar_0000.bin,\n"
      "lidar_0000.label, ...), calib.txt, transforms.yaml, camera_info.yaml, poses.txt, ontology.csv\n"
      "and, with the camera, manifest.csv (the dataset synthetic:DIR). multicam: multicam_NNNN_rgb.png,\n"
      "multicam_NNNN_nir.png, multicam_NNNN_pmd_*.tiff/png, multicam_calib.yaml (640x480 + 64x48 PMD);\n"
      "stereo: stereo_NNNN_left/right.png, _disparity.tiff, ..., stereo_calib.txt (640x480, 14 cm).\n"
      "With --wind or --vibration also <camera|multicam>_NNNN_flow.flo, _moved.png,\n"
      "_displacement.tiff and motion.yaml.\n"
      "See docs/formats.md. The same options give identical files for any --threads.\n\n"
      "Examples:\n"
      "  sylva synth scene --preset forest-trail --seed 7 --sensors camera,lidar,multicam,stereo --frames 2 \\\n"
      "      --size 320x240 --out DIR\n"
      "  sylva synth scene --preset off-road-tall-grass --sensors camera --frames 3 --wind 1 --size 160x120 --out blow\n"
      "  sylva synth scene --preset campus --sensors lidar --lidar os1-64 --out scans\n"
      "  sylva detect vegetation --dataset synthetic:DIR --index ndvi --threshold otsu --out OUT-DIR");
  CLI::App* parent = &synth;
  cmd->callback([o, parent, &ctx] {
    // `sylva synth --count 3 scene ...`: options of synth v1 before `scene` would be ignored.
    for (const CLI::Option* opt : parent->get_options())
      if (opt->count() > 0 && opt->get_name() != "--help")
        throw Error(opt->get_name(), "is an option of 'sylva synth' (2D scenes), not of 'sylva synth scene'");
    runScene(*o, ctx);
  });
}

}  // namespace sylva::cli
