// `sylva synth scene`: the 3D simulator from the command line (files, manifest, errors).
#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using SynthScene = CliTest;

TEST_F(SynthScene, WritesFramesAndADatasetTheReadersAccept) {
  const CliResult r = run({"synth", "scene", "--preset", "forest-trail", "--seed", "7", "--sensors", "camera,lidar",
                           "--frames", "2", "--size", "96x72", "--out", path("sim"), "--threads", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"camera_0000_rgb.png", "camera_0000_nir.png", "camera_0000_labels.png", "camera_0001_truth.png",
                        "camera_0001_depth.tiff", "lidar_0000.bin", "lidar_0000.label", "lidar_0001.bin", "manifest.csv",
                        "calib.txt", "transforms.yaml", "camera_info.yaml", "poses.txt", "ontology.csv"})
    EXPECT_TRUE(fs::exists(path("sim") + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(path("sim/camera_0000_flow.flo")));  // no motion without --wind / --vibration
  // One .label entry (uint32) per .bin point (4 x float32).
  EXPECT_EQ(fs::file_size(path("sim/lidar_0000.bin")) / 16, fs::file_size(path("sim/lidar_0000.label")) / 4);
  EXPECT_GT(fs::file_size(path("sim/lidar_0000.label")), 1000u);
  // Progress: one line per frame on stderr; the summary names the dataset spec.
  EXPECT_NE(r.err.find("[2/2]"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("synthetic:" + path("sim")), std::string::npos) << r.out;

  const CliResult d = run({"detect", "vegetation", "--dataset", "synthetic:" + path("sim"), "--index", "ndvi",
                           "--threshold", "otsu", "--out", path("pred"), "--quiet"});
  ASSERT_EQ(d.code, 0) << d.err;
  const CliResult e = run({"eval", "vegetation", "--dataset", "synthetic:" + path("sim"), "--pred", path("pred"),
                           "--out", path("pred/eval.json"), "--summary-only"});
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json ev = readJson(path("pred/eval.json"));
  EXPECT_EQ(ev["count"].get<int>(), 2) << ev.dump();
  EXPECT_EQ(ev["summary"]["failed"].get<int>(), 0) << ev.dump();
}

TEST_F(SynthScene, WindWritesMotionTruth) {
  const CliResult r = run({"synth", "scene", "--preset", "off-road-tall-grass", "--sensors", "camera", "--frames", "3",
                           "--wind", "1", "--size", "80x60", "--out", path("blow"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"camera_0000_flow.flo", "camera_0002_moved.png", "camera_0002_displacement.tiff", "motion.yaml"})
    EXPECT_TRUE(fs::exists(path("blow") + "/" + f)) << f;
  EXPECT_EQ(fs::file_size(path("blow/camera_0001_flow.flo")), 12u + 80u * 60u * 8u);
  const std::string motion = readText(path("blow/motion.yaml"));
  EXPECT_NE(motion.find("start_frame: 1"), std::string::npos) << motion;
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
  // Same options on one thread: byte-identical files (images, flow, masks, manifest, motion.yaml).
  const CliResult one = run({"synth", "scene", "--preset", "off-road-tall-grass", "--sensors", "camera", "--frames", "3",
                             "--wind", "1", "--size", "80x60", "--out", path("blow1"), "--quiet", "--threads", "1"});
  ASSERT_EQ(one.code, 0) << one.err;
  int files = 0;
  for (const auto& f : fs::directory_iterator(path("blow"))) {
    ++files;
    if (f.path().filename() == "report.json") continue;  // its created_utc and timings differ
    EXPECT_EQ(readText(f.path()), readText(path("blow1") / f.path().filename())) << f.path();
  }
  // 11 per camera frame (with the sRGB display copy) + calib, transforms, camera_info, poses,
  // ontology, motion, manifest, report.json
  EXPECT_EQ(files, 3 * 11 + 8);
}

TEST_F(SynthScene, MultiCamAndStereoThroughTheFrameHook) {
  // Without camera or lidar: only the hook's sensors, no manifest (no rgb+nir camera frames).
  const CliResult r = run({"synth", "scene", "--preset", "campus", "--sensors", "multicam,stereo", "--frames", "1",
                           "--out", path("ms"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"multicam_0000_rgb.png", "multicam_0000_nir.png", "multicam_0000_pmd_depth.tiff",
                        "multicam_0000_pmd_a1.tiff", "multicam_calib.yaml", "stereo_0000_left.png", "stereo_0000_right.png",
                        "stereo_0000_disparity.tiff", "stereo_calib.txt", "calib.txt", "poses.txt"})
    EXPECT_TRUE(fs::exists(path("ms") + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(path("ms/manifest.csv")));
  EXPECT_FALSE(fs::exists(path("ms/camera_0000_rgb.png")));
  EXPECT_EQ(r.out.find("synthetic:"), std::string::npos) << r.out;
  // With the blower the MultiCam (the 30 fps camera of §7.4) gets its own motion truth.
  const CliResult w = run({"synth", "scene", "--preset", "corn-field", "--sensors", "multicam", "--frames", "2", "--wind",
                           "1", "--out", path("msw"), "--quiet"});
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_EQ(fs::file_size(path("msw/multicam_0001_flow.flo")), 12u + 640u * 480u * 8u);
  EXPECT_TRUE(fs::exists(path("msw/multicam_0001_moved.png")));
  EXPECT_TRUE(fs::exists(path("msw/multicam_0000_displacement.tiff")));
  EXPECT_TRUE(fs::exists(path("msw/motion.yaml")));
}

TEST_F(SynthScene, BadOptionsFailWithOneLineAndNoOutput) {
  struct Case {
    std::vector<std::string> args;
    std::string option;
  };
  const std::vector<Case> cases = {
      {{"--preset", "moon-base"}, "--preset"},
      {{"--sensors", "camera,radar"}, "--sensors"},
      {{"--frames", "0"}, "--frames"},
      {{"--frames", "lots"}, "--frames"},
      {{"--size", "0x10"}, "--size"},
      {{"--lidar", "hdl32"}, "--lidar"},
      {{"--wind", "2", "--step", "1"}, "--step"},
      {{"--yaml", "missing.yaml"}, "missing.yaml"},
      {{"--count", "3"}, "--count"},  // synth v1's option is not this command's
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string out = path("bad" + std::to_string(k++));
    std::vector<std::string> args = {"synth", "scene", "--out", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CliResult r = run(args);
    EXPECT_NE(r.code, 0) << c.option;
    ASSERT_EQ(r.errorLines().size(), 1u) << c.option << ": " << r.err;
    EXPECT_NE(r.errorLines()[0].find(c.option), std::string::npos) << r.errorLines()[0];
    EXPECT_FALSE(fs::exists(out)) << c.option << ": partial output left behind";
  }
  // synth v1's options before the word `scene` are refused too.
  const CliResult v1 = run({"synth", "--count", "2", "scene", "--out", path("v1")});
  EXPECT_NE(v1.code, 0);
  ASSERT_EQ(v1.errorLines().size(), 1u) << v1.err;
  EXPECT_NE(v1.errorLines()[0].find("--count"), std::string::npos) << v1.errorLines()[0];
  EXPECT_FALSE(fs::exists(path("v1")));
  // Bad YAML content names the file and the field.
  std::ofstream(path("scene.yaml")) << "name: x\ntrees: {count: -3}\n";
  const CliResult y = run({"synth", "scene", "--yaml", path("scene.yaml"), "--out", path("y")});
  EXPECT_NE(y.code, 0);
  ASSERT_EQ(y.errorLines().size(), 1u) << y.err;
  EXPECT_NE(y.errorLines()[0].find("trees.count"), std::string::npos) << y.errorLines()[0];
  EXPECT_FALSE(fs::exists(path("y")));
}

TEST_F(SynthScene, PlainSynthStillNeedsOutAndSceneHasHelp) {
  const CliResult r = run({"synth", "--count", "1"});
  EXPECT_NE(r.code, 0);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("--out"), std::string::npos);
  const CliResult h = run({"synth", "scene", "--help"});
  EXPECT_EQ(h.code, 0) << h.err;
  EXPECT_NE(h.out.find("Examples:"), std::string::npos);
  EXPECT_NE(h.out.find("--wind"), std::string::npos);
  const CliResult s = run({"synth", "--help"});
  EXPECT_NE(s.out.find("scene"), std::string::npos) << s.out;
}

}  // namespace
}  // namespace sylva::test
