// sylva passable as a user runs it: a small simulator blow (products, the vibration recovered
// against the pose file's truth, the IMU fallback), a real sequence (Wallflower) as a plain folder,
// and bad input (mixed sizes, too few frames, a wrong IMU count: one error line naming the file,
// nothing written).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "cli_support.hpp"
#include "sylva/passability/image_motion.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using PassableCli = CliTest;

struct CsvMotion {
  int frame = 0;
  passability::RigidImageMotion m;
  std::string source;
};

std::vector<CsvMotion> readMotionCsv(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<CsvMotion> out;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string cell;
    std::vector<std::string> c;
    while (std::getline(s, cell, ',')) c.push_back(cell);
    out.push_back({std::stoi(c[0]), {std::stod(c[1]), std::stod(c[2]), std::stod(c[3])}, c[4]});
  }
  return out;
}

std::vector<cv::Matx34d> simulatorPoses(const fs::path& file) {
  std::ifstream in(file);
  std::vector<cv::Matx34d> out;
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    cv::Matx34d m;
    for (double& x : m.val) s >> x;
    out.push_back(m);
  }
  return out;
}

cv::Matx33d intrinsicsOf(const fs::path& calib) {
  std::ifstream in(calib);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("P2:", 0) == 0) {
      std::istringstream s(line.substr(3));
      double v[12];
      for (double& x : v) s >> x;
      return {v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]};
    }
  return cv::Matx33d::eye();
}

// The true camera motion of frame k relative to frame `ref`: every 4th pixel's surface point
// (frame ref's depth; sky: the direction at infinity) projected with frame k's pose, and the rigid
// motion of eq. 7.4 fitted to those displacements. The vibration rotates the robot about its
// origin on the ground, so the camera also translates by millimetres: near ground moves more than
// far ground, and the best rigid motion of the visible scene is the fair truth.
passability::RigidImageMotion trueCameraMotion(const fs::path& sim, int ref, int k, cv::Size size) {
  const auto all = simulatorPoses(sim / "poses.txt");
  const cv::Matx33d kk = intrinsicsOf(sim / "calib.txt");
  char name[40];
  std::snprintf(name, sizeof name, "camera_%04d_depth.tiff", ref);
  const cv::Mat depth = cv::imread((sim / name).string(), cv::IMREAD_UNCHANGED);
  const cv::Matx33d r0 = all[static_cast<std::size_t>(ref)].get_minor<3, 3>(0, 0);
  const cv::Matx33d rk = all[static_cast<std::size_t>(k)].get_minor<3, 3>(0, 0);
  const cv::Vec3d t0(all[static_cast<std::size_t>(ref)](0, 3), all[static_cast<std::size_t>(ref)](1, 3), all[static_cast<std::size_t>(ref)](2, 3));
  const cv::Vec3d tk(all[static_cast<std::size_t>(k)](0, 3), all[static_cast<std::size_t>(k)](1, 3), all[static_cast<std::size_t>(k)](2, 3));
  std::vector<cv::Point2d> a, b;
  for (int y = 0; y < size.height; y += 4)
    for (int x = 0; x < size.width; x += 4) {
      const cv::Vec3d ray = kk.inv() * cv::Vec3d(x, y, 1);
      const float z = depth.at<float>(y, x);
      cv::Vec3d inK;
      if (std::isfinite(z) && z > 0) inK = rk.t() * (r0 * (ray * z) + t0 - tk);
      else inK = rk.t() * (r0 * ray);
      const cv::Vec3d q = kk * inK;
      a.emplace_back(x, y);
      b.emplace_back(q[0] / q[2], q[1] / q[2]);
    }
  return passability::fitRigidMotion(a, b, size);
}

// Median endpoint error of motion.csv against the simulator's true camera motion.
double medianVibrationError(const fs::path& run, const fs::path& sim, cv::Size size) {
  const auto motion = readMotionCsv(run / "motion.csv");
  std::vector<double> errors;
  for (const CsvMotion& m : motion) {
    if (m.frame == motion.front().frame) continue;
    const auto t = trueCameraMotion(sim, motion.front().frame, m.frame, size);
    errors.push_back(passability::endpointErrorPx(m.m, t, size));
  }
  std::sort(errors.begin(), errors.end());
  return errors[errors.size() / 2];
}

class PassableSim : public PassableCli {
 protected:
  void SetUp() override {
    PassableCli::SetUp();
    // Campus (walls, trunks, road: texture attached to surfaces), 320 x 240, the simulator's default
    // 1 mrad rms vibration (~0.6 px between two frames): "no motion" fails the 0.1 px goal.
    const CliResult s = run({"synth", "scene", "--preset", "campus", "--sensors", "camera", "--frames", "10",
                             "--wind", "5", "--vibration", "1", "--size", "320x240", "--seed", "3", "--out", path("blow"), "-q"});
    ASSERT_EQ(s.code, 0) << s.err;
  }
};

TEST_F(PassableSim, WritesEveryProductAndRecoversTheSimulatorVibration) {
  const CliResult r = run({"passable", "--frames", path("blow"), "--out", path("p"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"passable.png", "classes.png", "resistance.tiff", "superpixel_resistance.tiff", "maf.png", "mpdv.png",
                        "vegetation.png", "flow_magnitude.tiff", "scored.png", "motion.csv", "report.json"})
    EXPECT_TRUE(fs::exists(dir() / "p" / f)) << f;
  const cv::Mat classes = cv::imread(path("p/classes.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(classes.type(), CV_8UC1);
  double hi = 0;
  cv::minMaxLoc(classes, nullptr, &hi);
  EXPECT_LE(hi, 2.0);
  const cv::Mat resistance = cv::imread(path("p/resistance.tiff"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(resistance.type(), CV_32FC1);
  const nlohmann::json rep = readJson(dir() / "p" / "report.json");
  EXPECT_EQ(rep["command"], "passable");
  EXPECT_EQ(rep["items"][0]["blow_start"], 5);
  EXPECT_EQ(rep["items"][0]["before"], 5);
  EXPECT_EQ(rep["items"][0]["after"], 5);
  EXPECT_TRUE(rep["parameters"]["jet_map"].get<bool>());
  const auto motion = readMotionCsv(dir() / "p" / "motion.csv");
  ASSERT_EQ(motion.size(), 10u);
  const double error = medianVibrationError(dir() / "p", dir() / "blow", cv::Size(320, 240));
  std::printf("[ passable ] simulator vibration: median error %.4f px (least squares)\n", error);
  EXPECT_LE(error, 0.1);

  // Without compensation the motion is zero: its error is the vibration itself.
  const CliResult none = run({"passable", "--frames", path("blow"), "--compensate", "none", "--out", path("n"), "-q"});
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_GT(medianVibrationError(dir() / "n", dir() / "blow", cv::Size(320, 240)), 0.3);

  // Feature tracks come close (0.14 px measured; the simulator's ground noise is attached to the
  // pixel, not the surface, and some corners sit on it: docs/simulator.md "Known limits").
  const CliResult feat = run({"passable", "--frames", path("blow"), "--compensate", "features", "--flow", "dis", "--out",
                              path("f"), "-q"});
  ASSERT_EQ(feat.code, 0) << feat.err;
  const double featureError = medianVibrationError(dir() / "f", dir() / "blow", cv::Size(320, 240));
  std::printf("[ passable ] simulator vibration: median error %.4f px (feature tracks)\n", featureError);
  EXPECT_LE(featureError, 0.25);
}

TEST_F(PassableSim, ThePoseFileStandsInForAnImuAndAWrongCountIsRefused) {
  // With --compensate none and an IMU every frame takes the IMU's motion.
  const CliResult r = run({"passable", "--frames", path("blow"), "--compensate", "none", "--imu", path("blow/poses.txt"),
                           "--out", path("i"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto motion = readMotionCsv(dir() / "i" / "motion.csv");
  EXPECT_EQ(motion[3].source, "imu");
  // The pose file's rotation-only image motion leaves out the millimetre translation's parallax.
  EXPECT_LE(medianVibrationError(dir() / "i", dir() / "blow", cv::Size(320, 240)), 1.0);

  std::ifstream in(path("blow/poses.txt"));
  std::ofstream cut(path("short_poses.txt"));
  std::string line;
  for (int i = 0; i < 7 && std::getline(in, line); ++i) cut << line << '\n';
  cut.close();
  const CliResult bad = run({"passable", "--frames", path("blow"), "--imu", path("short_poses.txt"), "--out", path("b"), "-q"});
  EXPECT_NE(bad.code, 0);
  ASSERT_EQ(bad.errorLines().size(), 1u) << bad.err;
  EXPECT_NE(bad.errorLines()[0].find("short_poses.txt: 7 entries for 10 frames"), std::string::npos) << bad.err;
  EXPECT_TRUE(!fs::exists(dir() / "b") || fs::is_empty(dir() / "b"));
}

TEST_F(PassableCli, RunsOnAPlainFolderOfRealFramesAndNeedsTheWindow) {
  SYLVA_REQUIRE_DATA("wallflower-waving-trees");
  const std::string frames = dataPath("wallflower-waving-trees").string();
  const CliResult r = run({"passable", "--frames", frames, "--before", "8", "--after", "8", "--blow-start", "100", "--out",
                           path("w"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto motion = readMotionCsv(dir() / "w" / "motion.csv");
  ASSERT_EQ(motion.size(), 16u);
  EXPECT_EQ(motion.front().frame, 92);
  const cv::Mat maf = cv::imread(path("w/maf.png"), cv::IMREAD_GRAYSCALE);
  EXPECT_GT(cv::countNonZero(maf), 100);  // the waving tree

  const CliResult missing = run({"passable", "--frames", frames, "--before", "8", "--out", path("m"), "-q"});
  EXPECT_EQ(missing.code, 64);
  ASSERT_EQ(missing.errorLines().size(), 1u) << missing.err;
  EXPECT_NE(missing.errorLines()[0].find("--after"), std::string::npos);
}

TEST_F(PassableCli, CarsAndPeopleBehindTheTreeAreNotPassableVegetation) {
  SYLVA_REQUIRE_DATA("cdnet-fall");
  // Frames 1480..1499 (folder indices 20..39): a truck and cars pass behind the hedge and trees.
  const CliResult r = run({"passable", "--frames", dataPath("cdnet-fall/input").string(), "--before", "10", "--after", "10",
                           "--blow-start", "30", "--out", path("fall"), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat classes = cv::imread(path("fall/classes.png"), cv::IMREAD_GRAYSCALE);
  cv::Mat moving;
  for (int k = 1480; k < 1500; ++k) {
    const cv::Mat gt = cv::imread(dataPath("cdnet-fall/groundtruth/gt00" + std::to_string(k) + ".png").string(), cv::IMREAD_GRAYSCALE);
    moving = moving.empty() ? cv::Mat(gt == 255) : cv::Mat(moving | (gt == 255));
  }
  const int objects = cv::countNonZero(moving);
  ASSERT_GT(objects, 10000);
  const double passableShare = static_cast<double>(cv::countNonZero(moving & (classes == 1))) / objects;
  std::printf("[ passable ] CDnet fall: %.4f of %d moving-object pixels passable\n", passableShare, objects);
  EXPECT_LT(passableShare, 0.03);  // measured 0.011; the goal "none" is not met (docs/benchmarks.md)
  EXPECT_GT(cv::countNonZero(cv::imread(path("fall/mpdv.png"), cv::IMREAD_GRAYSCALE)), 1000);  // the trees did move
}

TEST_F(PassableCli, BadInputGivesOneErrorLineNamingTheFileAndWritesNothing) {
  fs::create_directories(dir() / "mixed");
  cv::Mat a(40, 50, CV_8UC3, cv::Scalar(30, 90, 40)), b(44, 50, CV_8UC3, cv::Scalar(30, 90, 40));
  for (int i = 0; i < 6; ++i) cv::imwrite(path("mixed/f" + std::to_string(10 + i) + ".png"), i == 4 ? b : a);
  const CliResult mixed = run({"passable", "--frames", path("mixed"), "--before", "3", "--after", "3", "--blow-start", "3",
                               "--out", path("o1"), "-q"});
  EXPECT_NE(mixed.code, 0);
  ASSERT_EQ(mixed.errorLines().size(), 1u) << mixed.err;
  EXPECT_NE(mixed.errorLines()[0].find("f14.png: size 50x44 differs"), std::string::npos) << mixed.err;
  EXPECT_FALSE(fs::exists(dir() / "o1"));

  const CliResult few = run({"passable", "--frames", path("mixed"), "--before", "4", "--after", "4", "--blow-start", "4",
                             "--out", path("o2"), "-q"});
  EXPECT_NE(few.code, 0);
  ASSERT_EQ(few.errorLines().size(), 1u) << few.err;
  EXPECT_NE(few.errorLines()[0].find("mixed: holds 6 frames, fewer than M + N = 4 + 4"), std::string::npos) << few.err;
  EXPECT_FALSE(fs::exists(dir() / "o2"));

  const CliResult flow = run({"passable", "--frames", path("mixed"), "--before", "3", "--after", "3", "--blow-start", "3",
                              "--flow", "horn", "--out", path("o3"), "-q"});
  EXPECT_EQ(flow.code, 64);
  ASSERT_EQ(flow.errorLines().size(), 1u) << flow.err;
  EXPECT_NE(flow.errorLines()[0].find("--flow"), std::string::npos);
}

}  // namespace
}  // namespace sylva::test
