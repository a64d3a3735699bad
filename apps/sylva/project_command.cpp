// sylva project — lidar points onto a camera image through a calibration (issue 14, ch. 4 / 9.3).
//
//   sylva project --cloud SCAN --image IMG --calib FILE [--camera-info FILE]
//                 [--rellis-direction inverted|as-written] [--min-depth 0.1] --out OUT
//
// --calib: KITTI object calib.txt (P2 · R0_rect · Tr_velo_to_cam), KITTI odometry / SemanticKITTI
// calib.txt (P2 · Tr), or a q/t transforms.yaml (RELLIS-3D, the simulator); --camera-info: a ROS
// camera_info YAML or RELLIS camera_info.txt (fx fy cx cy), needed when --calib has no intrinsics
// (docs/formats.md "Calibration files"). Writes OUT/overlay.png (the image with every kept point
// coloured by depth, with a colour bar), OUT/dioi.tiff (float32 densified depth image of interest,
// metres, +inf outside the IoI), OUT/ioi.png (255 = inside the image of interest), OUT/points.csv
// (one row per landed point) and OUT/report.json. Bad input (calibration, image of the wrong size,
// a scan with no point in view) prints one "sylva: error: <file>: ..." line and writes nothing.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/calibration_file.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::cli {

namespace {

namespace fs = std::filesystem;

struct ProjectOptions {
  std::string cloud, image, calib, cameraInfo, direction = "inverted";
  double minDepthM = 0.1;
  std::string out;
  RerunOptions rerun;
};

std::string pointsCsv(const PointCloud& cloud, const calibration::CloudProjection& p) {
  std::string s = "index,x,y,z,intensity,col,row,depth_m,visible\n";
  s.reserve(s.size() + p.landed * 64);
  char line[192];
  const int w = p.imageSize.width;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (p.pixel[i] < 0) continue;
    std::snprintf(line, sizeof line, "%zu,%.4f,%.4f,%.4f,%.4g,%d,%d,%.4f,%d\n", i, cloud.x[i],
                  cloud.y[i], cloud.z[i], cloud.hasIntensity() ? cloud.intensity[i] : 0.0f,
                  p.pixel[i] % w, p.pixel[i] / w, p.depth[i], p.visible(i) ? 1 : 0);
    s += line;
  }
  return s;
}

// The image with each kept point as a dot coloured by depth (viridis over the 1st..99th
// percentile of the kept depths), plus the colour bar.
cv::Mat depthOverlay(const MultispectralImage& image, const calibration::CloudProjection& p) {
  cv::Mat view = displayImage(image);
  std::vector<float> depths;
  for (std::size_t i = 0; i < p.pixel.size(); ++i)
    if (p.visible(i)) depths.push_back(p.depth[i]);
  std::sort(depths.begin(), depths.end());
  const double lo = depths[depths.size() / 100],
               hi = std::max<double>(lo + 1e-3, depths[depths.size() * 99 / 100]);
  cv::Mat ramp(1, 256, CV_32FC1);
  for (int i = 0; i < 256; ++i) ramp.at<float>(0, i) = static_cast<float>(i) / 255.0f;
  const cv::Mat colours = colourMap(ramp, 0.0, 1.0);
  const int radius = std::max(1, view.cols / 640);
  const int w = p.imageSize.width;
  for (std::size_t i = 0; i < p.pixel.size(); ++i) {
    if (!p.visible(i)) continue;
    const int k = static_cast<int>(std::clamp((p.depth[i] - lo) / (hi - lo), 0.0, 1.0) * 255.0);
    const cv::Vec3b c = colours.at<cv::Vec3b>(0, k);
    cv::circle(view, {p.pixel[i] % w, p.pixel[i] / w}, radius, cv::Scalar(c[0], c[1], c[2]),
               cv::FILLED);
  }
  return withColourBar(view, lo, hi, "depth (m)");
}

void runProject(const ProjectOptions& o, Context& ctx) {
  calibration::ProjectionParams params;
  params.minDepthM = o.minDepthM;
  try {
    params.validate();
  } catch (const Error& e) {
    throw Error("--min-depth", e.problem());
  }
  calibration::RigOptions rigOptions;
  rigOptions.rellisDirection = calibration::parseDirection(o.direction, "--rellis-direction");
  const fs::path out(o.out);
  prepareOutputFolder(out, o.rerun, "project");
  RunReport report("project", out);
  report.parameters() = {{"cloud", o.cloud},
                         {"image", o.image},
                         {"calib", o.calib},
                         {"cameraInfo", o.cameraInfo},
                         {"rellisDirection", o.direction},
                         {"projection", calibration::ProjectionParams::table().toJson(params)}};
  report.setPlanned(1);
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<CalibrationTable> tables{io::readCalibrationFile(o.calib)};
  if (!o.cameraInfo.empty()) tables.push_back(io::readCalibrationFile(o.cameraInfo));
  std::vector<const CalibrationTable*> ptrs;
  for (const CalibrationTable& t : tables) ptrs.push_back(&t);
  const MultispectralImage image = io::readImage("rgb", {o.image});
  const calibration::Rig rig = calibration::rigFromTables(ptrs, image.size(), o.image, rigOptions);
  const PointCloud cloud = io::readPointCloud(o.cloud);
  const auto t1 = std::chrono::steady_clock::now();
  const calibration::CloudProjection proj = calibration::projectCloud(cloud, rig, params);
  if (proj.landed == 0)
    throw Error(o.cloud, "no point of the scan lands in the image (" +
                             std::to_string(cloud.size()) +
                             " points; check the calibration and its direction)");
  const auto t2 = std::chrono::steady_clock::now();
  const cv::Mat dense = calibration::densifyDepth(proj.depthImage(), params);
  const cv::Mat ioi = calibration::imageOfInterest(dense);
  const cv::Mat overlay = depthOverlay(image, proj);
  const std::string csv = pointsCsv(cloud, proj);
  const auto t3 = std::chrono::steady_clock::now();
  throwIfInterrupted();
  writeAllOrNothing(
      {imageProduct(out / "overlay.png", overlay), imageProduct(out / "dioi.tiff", dense),
       imageProduct(out / "ioi.png", ioi),
       Product{out / "points.csv", [csv](const fs::path& p) { io::writeFileAtomic(p, csv); }}});
  const auto t4 = std::chrono::steady_clock::now();
  report.addStage("read", ms(t0, t1));
  report.addStage("project", ms(t1, t2));
  report.addStage("dioi", ms(t2, t3));
  report.addStage("write", ms(t3, t4));
  const int ioiPixels = cv::countNonZero(ioi);
  report.addItem(
      inputId(o.cloud),
      {{"points", cloud.size()},
       {"landed", proj.landed},
       {"visible", proj.kept},
       {"width", image.size().width},
       {"height", image.size().height},
       {"ioi_fraction", static_cast<double>(ioiPixels) / static_cast<double>(image.size().area())},
       {"camera_source", rig.cameraSource},
       {"transform_source", rig.transformSource}},
      {{"overlay", out / "overlay.png"},
       {"dioi", out / "dioi.tiff"},
       {"ioi", out / "ioi.png"},
       {"points", out / "points.csv"}});
  report.write();
  if (!ctx.quiet)
    std::fprintf(stderr,
                 "%s: %zu of %zu points land in %dx%d, %zu visible, IoI %.1f %% of the image\n",
                 o.cloud.c_str(), proj.landed, cloud.size(), image.size().width,
                 image.size().height, proj.kept, 100.0 * ioiPixels / image.size().area());
}

}  // namespace

void registerProjectCommand(CLI::App& app, Context& ctx) {
  auto opt = std::make_shared<ProjectOptions>();
  CLI::App* cmd = app.add_subcommand("project",
                                     "Lidar points onto a camera image: overlay, depth image of "
                                     "interest, points.csv, report.json");
  cmd->add_option("--cloud", opt->cloud,
                  "Scan: KITTI .bin, PLY, PCD or Oakland ASCII (lidar frame)")
      ->required();
  cmd->add_option("--image", opt->image, "Camera image (the one the calibration describes)")
      ->required();
  cmd->add_option(
         "--calib", opt->calib,
         "KITTI object / odometry calib.txt, or a q/t transforms.yaml (RELLIS-3D, simulator)")
      ->required();
  cmd->add_option("--camera-info", opt->cameraInfo,
                  "ROS camera_info YAML or RELLIS camera_info.txt (fx fy cx cy) when --calib has "
                  "no intrinsics");
  cmd->add_option("--rellis-direction", opt->direction,
                  "RELLIS transforms.yaml: inverted (default: the measured lidar -> camera "
                  "direction) or as-written");
  cmd->add_option("--min-depth", opt->minDepthM, "Points nearer than this camera z (m) do not land")
      ->capture_default_str();
  cmd->add_option("-o,--out", opt->out, "Output folder (new or empty; see --overwrite)")
      ->required();
  addRerunOptions(*cmd, opt->rerun, false);
  cmd->footer(
      "Writes OUT/overlay.png, OUT/dioi.tiff (float32 metres, +inf outside the image of "
      "interest),\n"
      "OUT/ioi.png, OUT/points.csv (index,x,y,z,intensity,col,row,depth_m,visible) and "
      "OUT/report.json.\n"
      "Transform directions and calibration formats: docs/formats.md \"Calibration files\".\n\n"
      "Examples:\n"
      "  sylva project --cloud ../shared/data/rellis3d-example/000104.bin "
      "--image ../shared/data/rellis3d-example/frame000104-1581624663_149.jpg "
      "--calib ../shared/data/rellis3d-example/transforms.yaml "
      "--camera-info ../shared/data/rellis3d-example/camera_info.txt --out proj-rellis\n"
      "  sylva project --cloud ../shared/data/kitti-object-samples/velodyne/000001.bin "
      "--image ../shared/data/kitti-object-samples/image_2/000001.png "
      "--calib ../shared/data/kitti-object-samples/calib/000001.txt --out proj-kitti");
  cmd->callback([opt, &ctx]() { runProject(*opt, ctx); });
}

}  // namespace sylva::cli
