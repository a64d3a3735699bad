// The CLI contract of issue 13, one test per case of its "What was seen": argument errors that
// name the wrong word, exit codes, safe reruns and interruptions, checked layouts, one id rule,
// empty clouds, unified options, output for people.
#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using CliContract = CliTest;

// Exactly one error line, starting with `prefix` and pointing at `help`.
void expectUsage(const CliResult& r, const std::string& prefix, const std::string& help) {
  EXPECT_EQ(r.code, 64) << r.err;
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("sylva: error: " + prefix, 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("see " + help), std::string::npos) << lines[0];
}

bool hasTemporaries(const fs::path& folder) {
  for (const auto& e : fs::recursive_directory_iterator(folder))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
  return false;
}

// --- 3. argument errors -------------------------------------------------------------------------

TEST_F(CliContract, UnknownCommandsAreNamedWithSuggestions) {
  expectUsage(run({"detcet"}), "`detcet`: unknown command (did you mean `detect`?)", "sylva --help");
  expectUsage(run({"detect", "vegetaton"}), "`vegetaton`: unknown command of `sylva detect` (did you mean `vegetation`?)",
              "sylva detect --help");
  expectUsage(run({"bench", "segmnt"}), "`segmnt`: unknown command of `sylva bench` (did you mean `segment`?)",
              "sylva bench --help");
  expectUsage(run({"detect"}), "`sylva detect` needs a command: vegetation", "sylva detect --help");
  // `sylva help [command]` is the help.
  CliResult r = run({"help"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("detect"), std::string::npos);
  r = run({"help", "detect"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("vegetation"), std::string::npos);
}

TEST_F(CliContract, UnknownOptionsAreNamedBeforeAnythingElse) {
  const auto files = writeRgbNir("a");
  expectUsage(run({"index", "--input", files[0], "--layuot", "cwfid", "--out", path("o")}),
              "`--layuot`: unknown option of `sylva index` (did you mean `--layout`?)", "sylva index --help");
  expectUsage(run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--treshold", "0.3",
                   "--out", path("o")}),
              "`--treshold`: unknown option of `sylva detect vegetation` (did you mean `--threshold`?)",
              "sylva detect vegetation --help");
  expectUsage(run({"synth", "--preset", "campus", "--out", path("o")}),
              "`--preset`: not an option of `sylva synth`; `sylva synth scene` has it", "sylva synth --help");
  // A bad value and a missing option point at the command's own help too.
  expectUsage(run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--threshold", "abc",
                   "--out", path("o")}),
              "--threshold: ", "sylva detect vegetation --help");
  expectUsage(run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir"}), "--out",
              "sylva detect vegetation --help");
  EXPECT_FALSE(fs::exists(path("o")));
}

TEST_F(CliContract, GroupHelpsShowTheirOwnExamples) {
  for (const std::string group : {"detect", "bench", "eval", "train", "classify", "features"}) {
    const CliResult r = run({group, "--help"});
    EXPECT_EQ(r.code, 0) << group;
    EXPECT_NE(r.out.find("sylva " + group + " "), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("sylva demo --out demo-out"), std::string::npos) << group << " shows the top-level examples";
  }
}

// --- 2. exit codes, reruns, interruptions -------------------------------------------------------

TEST_F(CliContract, EveryItemFailingExitsOne) {
  const auto files = writeRgbNir("a");
  const CliResult r = run({"detect", "vegetation", "--input", path("x_rgb.png"), path("x_nir.png"), path("y_rgb.png"),
                           path("y_nir.png"), "--layout", "rgb+nir", "--out", path("out"), "-q"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.errorLines().size(), 2u) << r.err;
  const auto rep = readJson(path("out/report.json"));
  EXPECT_EQ(rep["summary"]["failed"], 2);
  EXPECT_EQ(rep["summary"]["written"], 0);
}

TEST_F(CliContract, RerunsIntoAFullFolderRefuseUnlessOverwriteOrResume) {
  const std::string ds = writeTwoItemDataset();
  CliResult r = run({"detect", "vegetation", "--dataset", ds, "--out", path("out"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string before = readText(path("out/a_mask.png"));
  // Second run: refused, nothing touched.
  r = run({"detect", "vegetation", "--dataset", ds, "--index", "savi", "--out", path("out"), "-q"});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find(path("out")), std::string::npos);
  EXPECT_NE(r.errorLines()[0].find("--overwrite"), std::string::npos);
  EXPECT_EQ(readText(path("out/a_mask.png")), before);
  // --overwrite removes what the first run listed: only b's files of the new run remain.
  const auto b = writeRgbNir("b");
  r = run({"detect", "vegetation", "--input", b[0], b[1], "--layout", "rgb+nir", "--overwrite", "--out", path("out"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(path("out/a_mask.png")));
  EXPECT_TRUE(fs::exists(path("out/b_mask.png")));
  EXPECT_EQ(readJson(path("out/report.json"))["items"].size(), 1u);
  // --resume keeps finished items and redoes the incomplete one.
  r = run({"detect", "vegetation", "--dataset", ds, "--out", path("res"), "-q"});
  ASSERT_EQ(r.code, 0);
  fs::remove(path("res/b_overlay.png"));
  r = run({"detect", "vegetation", "--dataset", ds, "--resume", "--out", path("res"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rep = readJson(path("res/report.json"));
  ASSERT_EQ(rep["items"].size(), 2u);
  EXPECT_TRUE(rep["items"][0].value("resumed", false));
  EXPECT_FALSE(rep["items"][1].value("resumed", false));
  EXPECT_TRUE(fs::exists(path("res/b_overlay.png")));
  EXPECT_TRUE(rep.contains("metrics"));
  // A folder holding files no sylva report lists is never cleared.
  fs::create_directories(path("mine"));
  std::ofstream(path("mine/notes.txt")) << "mine";
  r = run({"detect", "vegetation", "--dataset", ds, "--overwrite", "--out", path("mine"), "-q"});
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(fs::exists(path("mine/notes.txt")));
  EXPECT_FALSE(fs::exists(path("mine/a_mask.png")));
}

TEST_F(CliContract, EvalKeepsItsReportAndAFailedEvalNeverReplacesIt) {
  const std::string ds = writeTwoItemDataset();
  ASSERT_EQ(run({"detect", "vegetation", "--dataset", ds, "--out", path("out"), "-q"}).code, 0);
  CliResult r = run({"eval", "vegetation", "--dataset", ds, "--pred", path("out"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string good = readText(path("out/eval.json"));
  // A rerun refuses to replace eval.json without --overwrite.
  r = run({"eval", "vegetation", "--dataset", ds, "--pred", path("out"), "-q"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos);
  // eval cloud pointed at the vegetation folder: every item fails, eval.json stays as it was.
  writeOakland("c.xyz_label_conf", 3);
  r = run({"eval", "cloud", "--dataset", "oakland:" + path("oak"), "--split", "all", "--pred", path("out"),
           "--overwrite", "-q"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(readText(path("out/eval.json")), good);
}

TEST_F(CliContract, InterruptedDetectFinishesTheItemWritesTheReportAndExits130) {
  SYLVA_REQUIRE_DATA("cwfid");
  const pid_t pid = spawn({"detect", "vegetation", "--dataset", "cwfid:" + dataPath("cwfid").string(), "--out",
                           path("out"), "-q"});
  // The first item's mask shows that the run is inside the batch.
  bool started = false;
  for (int i = 0; i < 6000 && !started; ++i) {
    if (fs::is_directory(path("out")))
      for (const auto& e : fs::directory_iterator(path("out")))
        if (e.path().string().find("_mask.png") != std::string::npos) started = true;
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(started);
  ::kill(pid, SIGINT);
  const CliResult r = wait(pid);
  EXPECT_EQ(r.code, 130) << r.err;
  EXPECT_NE(r.err.find("sylva: interrupted: "), std::string::npos) << r.err;
  const auto rep = readJson(path("out/report.json"));
  EXPECT_TRUE(rep["interrupted"].get<bool>());
  EXPECT_LT(rep["items"].size(), 40u);
  EXPECT_FALSE(hasTemporaries(path("out")));
  // Every listed item is complete; nothing else is in the folder.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(path("out"))) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 3 * rep["items"].size() + 1);
  for (const auto& item : rep["items"])
    for (const auto& [name, file] : item["outputs"].items()) EXPECT_TRUE(fs::exists(path("out/" + file.get<std::string>())));
}

TEST_F(CliContract, InterruptedSynthSceneWritesAReportMarkedInterrupted) {
  const pid_t pid = spawn({"synth", "scene", "--preset", "corn-field", "--sensors", "camera", "--frames", "400",
                           "--size", "48x32", "--out", path("sim"), "-q"});
  ASSERT_TRUE(waitForFile(path("sim/camera_0000_rgb.png")));
  ::kill(pid, SIGTERM);
  const CliResult r = wait(pid);
  EXPECT_EQ(r.code, 130) << r.err;
  EXPECT_NE(r.err.find("sylva: interrupted: "), std::string::npos) << r.err;
  const auto rep = readJson(path("sim/report.json"));
  EXPECT_TRUE(rep["interrupted"].get<bool>());
  EXPECT_LT(rep["summary"]["written"].get<int>(), 400);
  EXPECT_FALSE(hasTemporaries(path("sim")));
}

// --- 1. silent wrong answers --------------------------------------------------------------------

TEST_F(CliContract, AColourImageIsNotReadAsCwfid) {
  const auto files = writeRgbNir("a");  // channel 0 (blue) and 2 (red) differ
  CliResult r = run({"index", "--input", files[0], "--layout", "cwfid", "--out", path("idx")});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_EQ(r.errorLines()[0].rfind("sylva: error: " + files[0] + ": channels 0 and 2 differ", 0), 0u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("--layout rgb"), std::string::npos);
  EXPECT_FALSE(fs::exists(path("idx/a_ndvi.tiff")));
  // A real RELLIS-3D photo too; a real CWFID image passes (and layout names are case-insensitive).
  if (fs::exists(dataPath("rellis3d-example/frame000104-1581624663_149.jpg"))) {
    r = run({"index", "--input", dataPath("rellis3d-example/frame000104-1581624663_149.jpg").string(), "--layout",
             "cwfid", "--out", path("rellis")});
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("not the cwfid layout"), std::string::npos) << r.err;
  }
  if (fs::exists(dataPath("cwfid/images/002_image.png"))) {
    r = run({"index", "--input", dataPath("cwfid/images/002_image.png").string(), "--layout", "CWFID", "--out",
             path("cw")});
    EXPECT_EQ(r.code, 0) << r.err;
  }
}

TEST_F(CliContract, LayoutAppliesToDatasetItems) {
  // The manifest says cwfid (which a colour file fails); --layout rgb overrides it for every item.
  for (const std::string id : {"a", "b"}) writeRgbNir(id);
  std::ofstream(path("set.csv")) << "id,layout,files\na,cwfid,a_rgb.png\nb,cwfid,b_rgb.png\n";
  const std::string ds = "csv:" + path("set.csv");
  ASSERT_EQ(run({"detect", "vegetation", "--dataset", ds, "--index", "exg", "--out", path("plain"), "-q"}).code, 1);
  const CliResult r = run({"detect", "vegetation", "--dataset", ds, "--layout", "rgb", "--index", "exg", "--threshold",
                           "otsu", "--out", path("out"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = readJson(path("out/report.json"));  // kept alive for the loop
  for (const auto& item : report["items"]) EXPECT_EQ(item["layout"], "rgb");
}

TEST_F(CliContract, AnEmptyCloudIsAnError) {
  writeOakland("a.xyz_label_conf", 1);
  CliResult r = run({"train", "structure", "--dataset", "oakland:" + path("oak"), "--split", "all", "--samples-per-class",
                     "500", "--trees", "8", "--out", path("model"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ofstream(path("empty.bin"), std::ios::binary).flush();
  r = run({"classify", "cloud", "--method", "structure", "--model", path("model"), "--input", path("empty.bin"), "--out",
           path("out"), "-q"});
  EXPECT_EQ(r.code, 1) << r.err;
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("empty point cloud"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("out/empty.label")));
}

// --- 4. errors with the fix ---------------------------------------------------------------------

TEST_F(CliContract, ErrorsSayHowToFixThem) {
  const auto files = writeRgbNir("a");
  // --pred names a file, not the folder.
  CliResult r = run({"eval", "vegetation", "--dataset", writeTwoItemDataset(), "--pred", files[0]});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not a file"), std::string::npos) << r.err;
  // features color on a layout without green / blue.
  cv::Mat grey(12, 16, CV_8UC3, cv::Scalar(80, 120, 80));
  cv::imwrite(path("c.png"), grey);
  r = run({"features", "color", "--input", path("c.png"), "--layout", "cwfid", "--out", path("f")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("red, green and blue"), std::string::npos) << r.err;
  // A binary file with a text extension: no raw bytes, no JSON exception text in the line.
  std::ofstream(path("p.json"), std::ios::binary) << std::string("\x89PNG\r\n\x1a\n\x01\x02\xff\xfe", 12);
  r = run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--method", "spreading",
           "--params", path("p.json"), "--out", path("o")});
  EXPECT_NE(r.code, 0);
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].find("json.exception"), std::string::npos) << r.err;
  for (unsigned char c : lines[0]) EXPECT_TRUE(c >= 0x20 && c != 0x7f) << r.err;
}

// An output folder that cannot be made (its parent is a regular file: this holds even for root,
// for whom permission bits do not) fails at once, in one line naming it, before any item runs.
TEST_F(CliContract, AnUnusableOutputFolderFailsBeforeAnyItem) {
  const auto files = writeRgbNir("a");
  std::ofstream(path("plain.txt")) << "a file, not a folder";
  const std::string out = path("plain.txt") + "/OUT";
  const CliResult r = run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--out", out});
  EXPECT_EQ(r.code, 1) << r.err;
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find("plain.txt"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("[1/"), std::string::npos) << "an item ran before the folder was checked: " << r.err;
  EXPECT_EQ(r.err.find("cannot encode"), std::string::npos) << r.err;
}

// A grid (organised-scan) model given the same RELLIS scan as a plain, unorganised --input: the
// error says which option organises it.
TEST_F(CliContract, AGridModelOnAnUnorganisedScanSaysHowToOrganiseIt) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const std::string rellis = dataPath("rellis3d-example").string();
  CliResult r = run({"train", "structure", "--dataset", "rellis:" + rellis, "--grouping", "structure",
                     "--neighbourhood", "grid", "--trees", "4", "--max-depth", "6", "--samples-per-class", "300",
                     "--out", path("grid"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"classify", "cloud", "--method", "structure", "--model", path("grid"), "--input",
           rellis + "/000104.bin", "--out", path("c"), "-q"});
  EXPECT_NE(r.code, 0);
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find("000104.bin"), std::string::npos) << r.err;
  EXPECT_NE(lines[0].find("--organise ouster"), std::string::npos) << r.err;
}

// --- 5. one id rule -----------------------------------------------------------------------------

TEST_F(CliContract, InputFilesGetTheDatasetId) {
  SYLVA_REQUIRE_DATA("cwfid");
  const std::string image = dataPath("cwfid/images/002_image.png").string();
  CliResult r = run({"detect", "vegetation", "--input", image, "--layout", "cwfid", "--out", path("out"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(path("out/002_mask.png")));
  r = run({"eval", "vegetation", "--dataset", "cwfid:" + dataPath("cwfid").string(), "--pred", path("out"), "-q"});
  EXPECT_EQ(r.code, 2) << r.err;  // 39 missing, 002 scored
  const auto rep = readJson(path("out/eval.json"));
  EXPECT_EQ(rep["summary"]["written"], 1);
  // Synthetic files: good_001_rgb.png + good_001_nir.png -> good_001.
  const auto files = writeRgbNir("good_001");
  r = run({"detect", "vegetation", "-i", files[0], files[1], "--layout", "rgb+nir", "-o", path("syn"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(path("syn/good_001_mask.png")));
}

// --- 7. options ---------------------------------------------------------------------------------

TEST_F(CliContract, OldOptionSpellingsWarnAndWork) {
  const auto files = writeRgbNir("a");
  const CliResult r = run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--seed",
                           "--out", path("o"), "-q"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("--seed-rule"), std::string::npos) << r.err;
  EXPECT_EQ(readJson(path("o/report.json"))["parameters"]["method"], "seed@0.429/0.961");
}

// --- 8. output for people -----------------------------------------------------------------------

TEST_F(CliContract, PicturesCarryAColourBarAndScoresCanBeSkipped) {
  const auto files = writeRgbNir("a", {160, 120});
  CliResult r = run({"index", "--input", files[0], files[1], "--layout", "rgb+nir", "--out", path("idx")});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat png = cv::imread(path("idx/a_ndvi.png"));
  EXPECT_EQ(png.cols, 160);
  EXPECT_GT(png.rows, 120);  // the bar below the map
  r = run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--no-scores", "--out",
           path("det"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(path("det/a_score.tiff")));
  EXPECT_TRUE(fs::exists(path("det/a_overlay.png")));
}

TEST_F(CliContract, BuiltInParameterNamesResolveFromAnyFolder) {
  const auto files = writeRgbNir("a", {64, 48});
  CliResult r = run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--method",
                     "spreading", "--params", "synthetic", "--out", path("o"), "-q"},
                    dir());
  EXPECT_EQ(r.code, 0) << r.err;
  r = run({"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--method", "spreading",
           "--params", "nosuch", "--out", path("p"), "-q"},
          dir());
  expectUsage(r, "--params: 'nosuch' is neither a file nor a built-in parameter set (built-in: cwfid",
              "sylva detect vegetation --help");
}

TEST_F(CliContract, SimulatorWritesAnSrgbDisplayImage) {
  ASSERT_EQ(run({"synth", "scene", "--preset", "corn-field", "--sensors", "camera", "--size", "64x48", "--out",
                 path("sim"), "-q"})
                .code,
            0);
  const cv::Mat linear = cv::imread(path("sim/camera_0000_rgb.png"));
  const cv::Mat display = cv::imread(path("sim/camera_0000_display.png"));
  ASSERT_EQ(display.size(), linear.size());
  EXPECT_GT(cv::mean(display)[1], cv::mean(linear)[1]);  // sRGB lifts the dark linear values
}

TEST_F(CliContract, DemoAndTrainingSayWhichStageTheyAreIn) {
  CliResult r = run({"demo", "--size", "48x32", "--out", path("demo")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("demo [1/8] render sun scenes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("demo [3/8] detect + eval sun/mndvi: [1/5]"), std::string::npos) << r.err;
  r = run({"train", "spreading", "--dataset", "synthetic:" + path("demo/sun/scenes"), "--tau-up", "0.4", "--tau-low",
           "0.2", "--eta-up", "0.95", "--eta-low", "0.9", "--learn", "thresholds", "--out", path("params")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("train spreading [1/1] threshold grid search"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(path("params/params.json")));
}

}  // namespace
}  // namespace sylva::test
