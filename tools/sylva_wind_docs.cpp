// sylva_wind_docs — the picture of the wind-motion ground truth in docs/simulator.md.
//
//   build/bin/sylva_wind_docs OUT.png [--preset off-road-tall-grass] [--seed 2] [--after 6] [--vibration MRAD]
//
// Renders the halted robot's camera (640x480) one frame before the blower starts and `after`
// frames later (30 fps), then writes a 2 x 3 panel, downscaled by 2:
//   before RGB | after RGB | |after - before| (x4, all bands' mean)
//   flow after -> next frame, colour-coded (hue = direction, saturation = sqrt(magnitude / p99),
//   p99 in the caption) | "moved" mask over the labels | wind displacement from rest (0 .. max, bright = far)
// RGB panels are gamma-encoded (2.2) for display; the written files of `sylva synth scene` are linear.
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/sim/frames.hpp"
#include "sylva/sim/motion.hpp"

namespace {

using namespace sylva;

cv::Mat gammaRgb(const MultispectralImage& img) {
  const double fs = img.sourceMax();
  std::vector<cv::Mat> ch;
  for (Band b : {Band::Blue, Band::Green, Band::Red}) {
    cv::Mat f, g;
    img.band(b).convertTo(f, CV_32F, 1.0 / fs);
    cv::pow(cv::max(f, 0.0), 1 / 2.2, g);
    g.convertTo(f, CV_8U, 255.0);
    ch.push_back(f);
  }
  cv::Mat out;
  cv::merge(ch, out);
  return out;
}

void caption(cv::Mat& m, const std::string& text) {
  cv::putText(m, text, {10, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(0, 0, 0), 4);
  cv::putText(m, text, {10, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(255, 255, 255), 2);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 2) {
      std::fprintf(stderr, "usage: sylva_wind_docs OUT.png [--preset NAME] [--seed N] [--after FRAMES] [--vibration MRAD]\n");
      return 2;
    }
    std::string out = argv[1], preset = "off-road-tall-grass";
    std::uint64_t seed = 2;
    int after = 6;
    double vibration = 1.0;
    for (int i = 2; i + 1 < argc; i += 2) {
      const std::string a = argv[i], v = argv[i + 1];
      if (a == "--preset") preset = v;
      else if (a == "--seed") seed = std::stoull(v);
      else if (a == "--after") after = std::stoi(v);
      else if (a == "--vibration") vibration = std::stod(v);
      else throw Error(a, "unknown option");
    }
    sim::SimulationParams p;
    p.preset = preset;
    p.seed = seed;
    p.frameStepM = 0;
    p.motion.wind.enabled = true;
    p.motion.wind.startFrame = 1;
    p.motion.vibration.enabled = vibration > 0;
    p.motion.vibration.rotationMrad = vibration;
    p.cameraParams.leafFrame = 0;
    p.validate();
    const sim::Scene scene = sim::buildScene(sim::presetDescription(preset), seed);
    sim::SimulationParams still = p;
    still.motion.vibration.enabled = false;
    const sim::WindAnimator anim(scene, p.motion, sim::rigPoses(scene, still, 0).robot, seed);
    const synth::BandTable& table = synth::bakedBandTable();
    auto cameraAt = [&](int k) {
      sim::CameraModel c = sim::rigCamera(p);
      c.pose = sim::rigPoses(scene, p, k).camera;
      return c;
    };
    const int k0 = 0, k1 = p.motion.wind.startFrame + after;
    const sim::Scene s0 = anim.sceneAt(p.motion.timeOfFrame(k0)), s1 = anim.sceneAt(p.motion.timeOfFrame(k1));
    const sim::CameraFrame before = sim::renderCamera(s0, cameraAt(k0), p.cameraParams, table, seed, k0);
    const sim::CameraFrame afterF = sim::renderCamera(s1, cameraAt(k1), p.cameraParams, table, seed, k1);
    const sim::MotionTruth mt = sim::renderMotionTruth(s1, anim, p.motion, cameraAt(k1), cameraAt(k1 + 1), p.cameraParams, seed, k1);

    cv::Mat a = gammaRgb(before.image), b = gammaRgb(afterF.image);
    cv::Mat diff;
    {
      cv::Mat acc = cv::Mat::zeros(a.size(), CV_32F);
      for (int band = 0; band < kBandCount; ++band) {
        cv::Mat d;
        cv::absdiff(before.image.band(static_cast<Band>(band)), afterF.image.band(static_cast<Band>(band)), d);
        acc += d;
      }
      acc.convertTo(diff, CV_8U, 4.0 / kBandCount * 255.0 / before.image.sourceMax());
      cv::cvtColor(diff, diff, cv::COLOR_GRAY2BGR);
    }
    // Flow scale: the 99th percentile magnitude.
    std::vector<float> mags;
    for (int y = 0; y < mt.flow.rows; ++y)
      for (int x = 0; x < mt.flow.cols; ++x) {
        const cv::Vec2f f = mt.flow.at<cv::Vec2f>(y, x);
        if (std::isfinite(f[0])) mags.push_back(std::hypot(f[0], f[1]));
      }
    std::sort(mags.begin(), mags.end());
    const double maxPx = std::max(0.05, static_cast<double>(mags[mags.size() * 99 / 100]));
    // Square-root magnitude scale, so the sub-pixel vibration and millimetre grass motion stay
    // visible next to the decimetre bending of tall grass.
    cv::Mat shown = mt.flow.clone();
    for (int y = 0; y < shown.rows; ++y)
      for (int x = 0; x < shown.cols; ++x) {
        cv::Vec2f& f = shown.at<cv::Vec2f>(y, x);
        const double m = std::hypot(f[0], f[1]);
        if (m > 0 && std::isfinite(m)) f *= static_cast<float>(std::sqrt(m / maxPx) * maxPx / m);
      }
    cv::Mat flow = sim::flowToColor(shown, maxPx);
    cv::Mat moved = sim::simOntology().colorize(afterF.classIds) * 0.45;
    moved.setTo(cv::Scalar(255, 255, 255), mt.moved);
    double maxOff = 0;
    cv::minMaxLoc(mt.windOffset, nullptr, &maxOff);
    cv::Mat off;
    mt.windOffset.convertTo(off, CV_8U, 255.0 / std::max(1e-6, maxOff));
    cv::applyColorMap(off, off, cv::COLORMAP_INFERNO);

    char buf[128];
    caption(a, "before the blow (frame " + std::to_string(k0) + ")");
    std::snprintf(buf, sizeof buf, "%.2f s after switch-on (frame %d)", after / p.motion.fps, k1);
    caption(b, buf);
    caption(diff, "|after - before| x4");
    std::snprintf(buf, sizeof buf, "flow to frame %d (sqrt scale, full at %.1f px)", k1 + 1, maxPx);
    caption(flow, buf);
    caption(moved, "moved mask (white) on labels");
    std::snprintf(buf, sizeof buf, "wind displacement from rest, max %.2f m", maxOff);
    caption(off, buf);
    cv::Mat top, bottom, panel, small;
    cv::hconcat(std::vector<cv::Mat>{a, b, diff}, top);
    cv::hconcat(std::vector<cv::Mat>{flow, moved, off}, bottom);
    cv::vconcat(top, bottom, panel);
    cv::resize(panel, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    io::writeImageAtomic(out, small);
    std::printf("%s: %zu plants, flow p99 %.2f px, max displacement %.3f m\n", out.c_str(), anim.plants().size(), maxPx, maxOff);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva_wind_docs: error: %s\n", e.what());
    return 1;
  }
}
