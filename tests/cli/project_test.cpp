// `sylva project` run as a user would: RELLIS-3D (transforms.yaml + camera_info.txt) and KITTI
// object (calib.txt) frames give the four products and a report; bad calibrations, an image of
// the wrong size for its camera_info and a scan with no point in view give one error line naming
// the file and write nothing; a bad option value is a usage error (exit 64).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;

class ProjectCli : public CliTest {
 protected:
  std::vector<std::string> rellisArgs(const std::string& out) const {
    const fs::path d = dataPath("rellis3d-example");
    return {"project",
            "--cloud",
            (d / "000104.bin").string(),
            "--image",
            (d / "frame000104-1581624663_149.jpg").string(),
            "--calib",
            (d / "transforms.yaml").string(),
            "--camera-info",
            (d / "camera_info.txt").string(),
            "--out",
            out,
            "-q"};
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  void expectNothingWritten(const std::string& out) const {
    if (!fs::exists(out)) return;
    EXPECT_TRUE(fs::is_empty(out)) << out << " holds files after a failed run";
  }
};

TEST_F(ProjectCli, RellisAndKittiFramesGiveOverlayDioiPointsAndReport) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  const CliResult r = run(rellisArgs(path("rellis")));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"overlay.png", "dioi.tiff", "ioi.png", "points.csv", "report.json"})
    EXPECT_TRUE(fs::exists(dir() / "rellis" / f)) << f;
  const nlohmann::json rep = readJson(dir() / "rellis/report.json");
  EXPECT_EQ(rep["command"], "project");
  const nlohmann::json& item = rep["items"][0];
  EXPECT_GT(item["landed"].get<int>(), 5000);
  EXPECT_GT(item["ioi_fraction"].get<double>(), 0.2);
  EXPECT_LT(item["ioi_fraction"].get<double>(), 0.95);  // the sky is outside the image of interest
  const cv::Mat dioi = cv::imread(path("rellis/dioi.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(dioi.type(), CV_32FC1);
  EXPECT_EQ(dioi.size(), cv::Size(1920, 1200));
  // points.csv: header + one row per landed point.
  std::ifstream csv(path("rellis/points.csv"));
  int rows = -1;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, item["landed"].get<int>());

  const fs::path k = dataPath("kitti-object-samples");
  const CliResult kr = run({"project", "--cloud", (k / "velodyne/000001.bin").string(), "--image",
                            (k / "image_2/000001.png").string(), "--calib",
                            (k / "calib/000001.txt").string(), "--out", path("kitti"), "-q"});
  ASSERT_EQ(kr.code, 0) << kr.err;
  EXPECT_GT(readJson(dir() / "kitti/report.json")["items"][0]["landed"].get<int>(), 10000);
  // A rerun needs --overwrite.
  EXPECT_NE(run(rellisArgs(path("rellis"))).code, 0);
  std::vector<std::string> again = rellisArgs(path("rellis"));
  again.push_back("--overwrite");
  EXPECT_EQ(run(again).code, 0);
}

TEST_F(ProjectCli, BadInputIsOneErrorLineNamingTheFileAndNothingWritten) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const fs::path d = dataPath("rellis3d-example");
  auto expectFailure = [&](std::vector<std::string> args, const std::string& file,
                           const std::string& what) {
    const std::string out =
        path("out_" + std::to_string(args.size()) + "_" + fs::path(file).filename().string());
    args.insert(args.end(), {"--out", out, "-q"});
    const CliResult r = run(args);
    EXPECT_EQ(r.code, 1) << r.err;
    const auto lines = r.errorLines();
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("sylva: error: " + file, 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(what), std::string::npos) << lines[0];
    expectNothingWritten(out);
  };
  const std::string cloud = (d / "000104.bin").string(),
                    image = (d / "frame000104-1581624663_149.jpg").string();
  const std::string info = (d / "camera_info.txt").string(), tf = (d / "transforms.yaml").string();
  // Missing keys / NaN / singular rotation in the transform.
  const std::string noT =
      write("no_t.yaml", "os1_cloud_node-pylon_camera_node:\n  q: {w: 1, x: 0, y: 0, z: 0}\n");
  expectFailure(
      {"project", "--cloud", cloud, "--image", image, "--calib", noT, "--camera-info", info}, noT,
      "missing");
  const std::string nanQ =
      write("nan.yaml",
            "os1_cloud_node-pylon_camera_node:\n  q: {w: nan, x: 0, y: 0, z: 0}\n"
            "  t: {x: 0, y: 0, z: 0}\n");
  expectFailure(
      {"project", "--cloud", cloud, "--image", image, "--calib", nanQ, "--camera-info", info}, nanQ,
      "non-finite");
  const std::string singular =
      write("singular.txt", "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nTr: 0 0 0 0 0 0 -1 0 1 0 0 0\n");
  expectFailure({"project", "--cloud", cloud, "--image", image, "--calib", singular}, singular,
                "not a rotation");
  // An image of the wrong size for its camera_info.
  const std::string info640 = write("camera_info.yaml",
                                    "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: "
                                    "[500, 0, 320, 0, 500, 240, 0, 0, 1]\n"
                                    "distortion_coefficients:\n  data: [0, 0, 0, 0, 0]\n");
  expectFailure(
      {"project", "--cloud", cloud, "--image", image, "--calib", tf, "--camera-info", info640},
      image, "but " + info640 + " says 640x480");
  // A scan with no point in view: a transform that puts the camera 100 m above every point,
  // looking up (identity rotation: camera z = lidar z - 100 < 0 for all points).
  const std::string up =
      write("up.yaml", "pair:\n  q: {w: 1, x: 0, y: 0, z: 0}\n  t: {x: 0, y: 0, z: -100}\n");
  expectFailure(
      {"project", "--cloud", cloud, "--image", image, "--calib", up, "--camera-info", info}, cloud,
      "no point of the scan lands");
  // A bad option value names the option (exit 64).
  std::vector<std::string> args = rellisArgs(path("bad_direction"));
  args.insert(args.end(), {"--rellis-direction", "sideways"});
  const CliResult r = run(args);
  EXPECT_EQ(r.code, 64) << r.err;
  EXPECT_NE(r.err.find("--rellis-direction"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sylva::test
