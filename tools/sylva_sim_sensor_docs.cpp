// sylva_sim_sensor_docs — pictures of the MultiCam/PMD and stereo renderers for docs/simulator.md.
//
//   build/bin/sylva_sim_sensor_docs docs/images [--seed N]
//
// Writes, for every preset, sim_multicam_<preset>.png: colour (gamma 2.2, 640x480 -> 320x240) |
// PMD distance (64x48, 5x nearest-neighbour upscale, turbo colour map over 0..7.5 m, wrapped as
// the sensor reports it; black = invalid) | PMD amplitude (5x nearest, square-root scaled to its
// 99th percentile) | true radial distance (same colour map, unwrapped, clipped at 7.5 m; grey =
// beyond the ambiguity range, white = sky). And sim_stereo_campus.png:
// left | right (gamma, 320x240) on top, GT disparity | OpenCV StereoSGBM disparity below (turbo,
// 0..48 px, black = none). The rig camera pose of sim/frames.hpp at frame 0 for all sensors; in
// addition sim_multicam_{forest-trail,campus}_lookdown.png with the look-down pitch of ch. 5 eq. 5.1
// (camera height 1.2 m, top of the view on the ground at 7.5 m).
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "sylva/calibration/pmd.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/sim/frames.hpp"
#include "sylva/sim/multicam.hpp"
#include "sylva/sim/stereo.hpp"

namespace {

using namespace sylva;

cv::Mat displayColour(const sim::CameraFrame& f) {
  std::vector<cv::Mat> bgr;
  for (Band b : {Band::Blue, Band::Green, Band::Red}) {
    cv::Mat p;
    f.image.band(b).convertTo(p, CV_32F, 1.0 / f.image.sourceMax());
    cv::pow(cv::max(p, 0.0), 1 / 2.2, p);
    p.convertTo(p, CV_8U, 255.0);
    bgr.push_back(p);
  }
  cv::Mat out, small;
  cv::merge(bgr, out);
  cv::resize(out, small, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
  return small;
}

// Turbo colour map of v / vmax; `mask` 0 -> `fill`.
cv::Mat turbo(const cv::Mat& v, double vmax, const cv::Mat& mask, cv::Scalar fill) {
  cv::Mat u8, c;
  v.convertTo(u8, CV_8U, 255.0 / vmax);
  cv::applyColorMap(u8, c, cv::COLORMAP_TURBO);
  c.setTo(fill, mask == 0);
  return c;
}

cv::Mat upscale(const cv::Mat& m, cv::Size size) {
  cv::Mat out;
  cv::resize(m, out, size, 0, 0, cv::INTER_NEAREST);
  return out;
}

// Wall time of render() in *seconds.
template <class Render>
auto timed(Render render, double* seconds) {
  const auto t0 = cv::getTickCount();
  auto frame = render();
  *seconds = static_cast<double>(cv::getTickCount() - t0) / cv::getTickFrequency();
  return frame;
}

// Preset scene and the rig camera's pose at frame 0.
struct Shot {
  sim::Scene scene;
  sim::Pose pose;
  Shot(const std::string& preset, std::uint64_t seed, double pitchDeg = sim::RigGeometry{}.cameraPitchDeg)
      : scene(sim::buildScene(sim::presetDescription(preset), seed)) {
    sim::SimulationParams p;
    p.rig.cameraPitchDeg = pitchDeg;
    pose = sim::rigPoses(scene, p, 0).camera;
  }
};

cv::Mat multicamPanel(const std::string& preset, std::uint64_t seed, double* seconds, bool lookDown = false) {
  sim::MultiCamModel m = sim::MultiCamModel::standard();
  // Ch. 5 set-up: pitch of eq. 5.1 so the top of the view meets the ground at 7.5 m.
  const double vfov = 2 * std::atan(0.5 * m.colour.height / m.colour.fy) * 180 / M_PI;
  const Shot shot(preset, seed,
                  lookDown ? sim::lookDownPitchDeg(sim::RigGeometry{}.cameraHeightM, 7.5, vfov) : sim::RigGeometry{}.cameraPitchDeg);
  m.colour.pose = shot.pose;
  const sim::MultiCamFrame f = timed(
      [&] { return sim::renderMultiCam(shot.scene, m, sim::MultiCamParams{}, synth::bakedBandTable(), seed, 0); }, seconds);
  const double range = calibration::pmdAmbiguityRangeM(sim::MultiCamParams{}.pmd.modulationHz);
  const cv::Size big(320, 240);
  cv::Mat depth = upscale(turbo(f.distance, range, f.valid, cv::Scalar(0, 0, 0)), big);
  cv::Mat amp;
  cv::sqrt(cv::max(f.amplitude, 0.0f), amp);
  std::vector<float> v(amp.begin<float>(), amp.end<float>());
  std::nth_element(v.begin(), v.begin() + v.size() * 99 / 100, v.end());
  amp.convertTo(amp, CV_8U, 255.0 / std::max(1e-3f, v[v.size() * 99 / 100]));
  cv::cvtColor(upscale(amp, big), amp, cv::COLOR_GRAY2BGR);
  cv::Mat finite = f.rangeTruth < 1e30f, inRange = f.rangeTruth < range;
  cv::Mat truth = turbo(cv::min(f.rangeTruth, range), range, inRange, cv::Scalar(128, 128, 128));
  truth.setTo(cv::Scalar(255, 255, 255), finite == 0);
  cv::Mat row;
  cv::hconcat(std::vector<cv::Mat>{displayColour(f.colour), depth, amp, upscale(truth, big)}, row);
  return row;
}

cv::Mat stereoPanel(const std::string& preset, std::uint64_t seed, double* seconds) {
  const Shot shot(preset, seed);
  sim::StereoModel m = sim::StereoModel::standard();
  m.left.pose = shot.pose;
  const sim::StereoFrame f = timed(
      [&] { return sim::renderStereo(shot.scene, m, sim::CameraParams{}, synth::bakedBandTable(), seed, 0); }, seconds);
  auto grey = [](const sim::CameraFrame& c) {
    cv::Mat g;
    cv::addWeighted(c.image.band(Band::Red), 0.5, c.image.band(Band::Green), 0.5, 0.0, g);
    g.convertTo(g, CV_8U);
    return g;
  };
  const int block = 7;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, 48, block, 8 * block * block, 32 * block * block, 1, 0, 10);
  cv::Mat d16, est;
  sgbm->compute(grey(f.left), grey(f.right), d16);
  d16.convertTo(est, CV_32F, 1.0 / 16);
  const cv::Size half(320, 240);
  cv::Mat gt = turbo(f.disparity, 48.0, f.disparity > 0, cv::Scalar(0, 0, 0));
  cv::Mat bm = turbo(cv::max(est, 0.0f), 48.0, est > 0, cv::Scalar(0, 0, 0));
  cv::Mat top, bottom, out, gts, bms;
  cv::resize(gt, gts, half, 0, 0, cv::INTER_AREA);
  cv::resize(bm, bms, half, 0, 0, cv::INTER_AREA);
  cv::hconcat(std::vector<cv::Mat>{displayColour(f.left), displayColour(f.right)}, top);
  cv::hconcat(std::vector<cv::Mat>{gts, bms}, bottom);
  cv::vconcat(top, bottom, out);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sylva_sim_sensor_docs OUT_DIR [--seed N]\n");
    return 2;
  }
  std::uint64_t seed = 3;
  for (int i = 2; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--seed") == 0) seed = std::stoull(argv[++i]);
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    for (const std::string& preset : sim::presetNames()) {
      double s = 0;
      io::writeImageAtomic(dir / ("sim_multicam_" + preset + ".png"), multicamPanel(preset, seed, &s));
      std::printf("multicam %s: %.3f s\n", preset.c_str(), s);
    }
    for (const char* preset : {"forest-trail", "campus"}) {
      double s = 0;
      io::writeImageAtomic(dir / (std::string("sim_multicam_") + preset + "_lookdown.png"), multicamPanel(preset, seed, &s, true));
      std::printf("multicam look-down %s: %.3f s\n", preset, s);
    }
    double s = 0;
    io::writeImageAtomic(dir / "sim_stereo_campus.png", stereoPanel("campus", seed, &s));
    std::printf("stereo campus: %.3f s\n", s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
