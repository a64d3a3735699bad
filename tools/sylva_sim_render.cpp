// sylva_sim_render — developer tool for the 3D simulator (sim/frames.hpp); users run `sylva synth scene`
// (docs/cli.md), which also covers MultiCam, stereo and wind. This tool makes the docs pictures.
//
//   build/bin/sylva_sim_render OUT_DIR [--preset NAME | --scene FILE.yaml] [--seed N] [--frames N]
//       [--sensors camera,lidar] [--lidar hdl64e|os1-64|lms221] [--size WxH] [--lighting GROUP]
//       [--active-nir] [--step M] [--threads N]
//   build/bin/sylva_sim_render --docs docs/images [--seed N]
//
// --docs writes, for every preset, sim_<preset>.png: camera RGB | NIR | class labels on the top
// row, and the lidar scan (HDL-64E) as a class-coloured range image and a class-coloured bird's-eye
// view below, downscaled by 2 for the repository. RGB/NIR panels are gamma-encoded (2.2) for display; the raw files are linear.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/sim/frames.hpp"

namespace {

using namespace sylva;

cv::Mat gammaU8(const cv::Mat& plane, double fullScale) {
  cv::Mat out(plane.size(), CV_8U);
  for (int y = 0; y < plane.rows; ++y)
    for (int x = 0; x < plane.cols; ++x)
      out.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(255.0 * std::pow(plane.at<float>(y, x) / fullScale, 1 / 2.2));
  return out;
}

cv::Mat docsPanel(const std::string& preset, std::uint64_t seed) {
  sim::SimulationParams p;
  p.preset = preset;
  p.seed = seed;
  p.cameraParams.activeNir = false;
  const sim::Scene scene = sim::buildScene(sim::presetDescription(preset), seed);
  const synth::BandTable& table = synth::bakedBandTable();
  const sim::RigPoses rp = sim::rigPoses(scene, p, 0);
  sim::CameraModel cam = sim::rigCamera(p);
  cam.pose = rp.camera;
  const sim::CameraFrame cf = sim::renderCamera(scene, cam, p.cameraParams, table, seed, 0);
  sim::LidarModel lidar = sim::LidarModel::velodyneHdl64e();
  lidar.pose = rp.lidar;
  const sim::LidarScan scan = sim::renderLidar(scene, lidar, table, seed, 0);

  const double fs = cf.image.sourceMax();
  cv::Mat rgb, nir, labels;
  cv::merge(std::vector<cv::Mat>{gammaU8(cf.image.band(Band::Blue), fs), gammaU8(cf.image.band(Band::Green), fs),
                                 gammaU8(cf.image.band(Band::Red), fs)}, rgb);
  cv::cvtColor(gammaU8(cf.image.band(Band::Nir), fs), nir, cv::COLOR_GRAY2BGR);
  labels = sim::simOntology().colorize(cf.classIds);
  cv::Mat top;
  cv::hconcat(std::vector<cv::Mat>{rgb, nir, labels}, top);

  // Range image coloured by class, brightness by range (near bright); front 180 deg only, rows x3.
  const int cols = scan.range.cols;
  const int c0 = cols / 4, c1 = 3 * cols / 4;
  cv::Mat ri(scan.range.rows, c1 - c0, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat classColours = sim::simOntology().colorize(scan.classIds);
  for (int r = 0; r < scan.range.rows; ++r)
    for (int c = c0; c < c1; ++c) {
      const float d = scan.range.at<float>(r, c);
      if (!std::isfinite(d)) continue;
      const double k = std::clamp(1.2 - d / 60.0, 0.35, 1.0);
      const cv::Vec3b col = classColours.at<cv::Vec3b>(r, c);
      ri.at<cv::Vec3b>(r, c - c0) = cv::Vec3b(static_cast<std::uint8_t>(col[0] * k), static_cast<std::uint8_t>(col[1] * k),
                                              static_cast<std::uint8_t>(col[2] * k));
    }
  cv::Mat riBig;
  cv::resize(ri, riBig, cv::Size(top.cols, ri.rows * 3), 0, 0, cv::INTER_NEAREST);

  // Bird's-eye view, forward (x) to the right: x from -20 m, y +-(H / 2 / ppm) m, 16 px per metre.
  const int H = 600, W = top.cols;
  cv::Mat bev(H, W, CV_8UC3, cv::Scalar(20, 20, 20));
  const double ppm = 16.0;
  const sylva::PointCloud& pc = scan.cloud;
  for (std::size_t i = 0; i < pc.size(); ++i) {
    if (!pc.isValid(i)) continue;
    const int u = static_cast<int>((pc.x[i] + 20.0) * ppm), v = static_cast<int>(H / 2 - pc.y[i] * ppm);
    if (u < 0 || u >= W || v < 0 || v >= H) continue;
    const OntologyClass* c = sim::simOntology().find(static_cast<int>(pc.labels[i]));
    bev.at<cv::Vec3b>(v, u) = c ? c->colorBgr : cv::Vec3b(255, 255, 255);
  }
  cv::Mat out;
  cv::vconcat(std::vector<cv::Mat>{top, riBig, bev}, out);
  cv::putText(out, preset + " (seed " + std::to_string(seed) + ")", {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(255, 255, 255), 2);
  return out;
}

int usage() {
  std::fprintf(stderr,
               "usage: sylva_sim_render OUT_DIR [--preset NAME | --scene FILE] [--seed N] [--frames N]\n"
               "         [--sensors camera,lidar] [--lidar hdl64e|os1-64|lms221] [--size WxH]\n"
               "         [--lighting GROUP] [--active-nir] [--step M] [--threads N]\n"
               "       sylva_sim_render --docs DIR [--seed N]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  try {
    sim::SimulationParams p;
    std::string docs, out;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw Error(a, "missing value");
        return argv[++i];
      };
      if (a == "--docs") docs = next();
      else if (a == "--preset") p.preset = next();
      else if (a == "--scene") p.sceneFile = next();
      else if (a == "--seed") p.seed = std::stoull(next());
      else if (a == "--frames") p.frames = std::stoi(next());
      else if (a == "--sensors") sim::parseSensors(next(), p);
      else if (a == "--lidar") p.lidarModel = next();
      else if (a == "--step") p.frameStepM = std::stod(next());
      else if (a == "--threads") cv::setNumThreads(std::stoi(next()));
      else if (a == "--active-nir") p.cameraParams.activeNir = true;
      else if (a == "--lighting") {
        const auto l = synth::parseLighting(next());
        if (!l) throw Error("--lighting", "unknown lighting group");
        p.cameraParams.lighting = *l;
      } else if (a == "--size") {
        const std::string v = next();
        if (std::sscanf(v.c_str(), "%dx%d", &p.width, &p.height) != 2) throw Error("--size", "expected WxH");
      } else if (!a.empty() && a[0] == '-') {
        return usage();
      } else {
        out = a;
      }
    }
    if (!docs.empty()) {
      for (const std::string& preset : sim::presetNames()) {
        const auto path = std::filesystem::path(docs) / ("sim_" + preset + ".png");
        cv::Mat panel = docsPanel(preset, p.seed), small;
        cv::resize(panel, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);  // keeps docs/images small
        io::writeImageAtomic(path, small);
        std::printf("%s\n", path.c_str());
      }
      return 0;
    }
    if (out.empty()) return usage();
    const sim::SimulationResult r = sim::writeFrames(p, out);
    std::printf("%d frame(s) in %.2f s -> %s\n", r.frames, r.timings.totalMs() / 1000.0, out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva_sim_render: error: %s\n", e.what());
    return 1;
  }
}
