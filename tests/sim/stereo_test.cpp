// Stereo renderer: ground-truth disparity against f B / Z, left/right consistency, block matching.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "sim_test_util.hpp"
#include "sylva/core/error.hpp"
#include "sylva/sim/stereo.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::sim {
namespace {

using test::box;
using test::forwardCamera;
using test::makeScene;
using test::sameBits;

constexpr float kWallM = 4.0f;
constexpr int kWallDisparity = 16;

// Textured wall (front face x = 4 m) over flat ground z = 0; camera level at 1 m looking along +x.
Scene wallOverGround() {
  std::vector<Primitive> prims{box({kWallM + 0.5f, 0, 0}, {0.5f, 200, 200}, SimClass::Building, synth::Material::PaintedMetal, 2)};
  test::addGround(prims);
  return makeScene(std::move(prims));
}

StereoModel stereoModel(int w = 640, int h = 480) {
  StereoModel m;
  m.left = CameraModel::fromFov(w, h, 62.0);
  m.left.pose = forwardCamera({0, 0, 1.0f});
  m.baselineM = kWallDisparity * kWallM / m.left.fx;  // integer disparity on the wall: exact pixel correspondences
  return m;
}

cv::Mat grey(const CameraFrame& f) {
  cv::Mat g;
  cv::addWeighted(f.image.band(Band::Red), 0.5, f.image.band(Band::Green), 0.5, 0.0, g);
  g.convertTo(g, CV_8U);
  return g;
}

TEST(SimStereo, GroundTruthDisparityIsFocalTimesBaselineOverDepth) {
  const StereoModel m = stereoModel();
  const StereoFrame f = renderStereo(wallOverGround(), m, CameraParams{}, synth::bakedBandTable(), 3);
  const CameraModel r = m.right();
  EXPECT_NEAR(r.pose.t.y, -m.baselineM, 1e-6);  // right camera = left + B along the left camera's x (world -y)
  int wall = 0, ground = 0;
  for (int v = 0; v < f.disparity.rows; ++v)
    for (int u = 0; u < f.disparity.cols; ++u) {
      const int cls = f.left.classIds.at<std::uint8_t>(v, u);
      const double d = f.disparity.at<float>(v, u);
      if (cls == static_cast<int>(SimClass::Building)) {
        ASSERT_NEAR(d, kWallDisparity, 1e-3) << u << "," << v;
        ++wall;
      } else if (cls == static_cast<int>(SimClass::Soil)) {
        // Ground z = 0 seen from height 1: Z = fy / (v + 0.5 - cy), so d = B (v + 0.5 - cy) (fx = fy).
        const double expected = m.baselineM * (v + 0.5 - m.left.cy);
        ASSERT_NEAR(d, expected, 1e-3 * expected) << u << "," << v;
        ASSERT_NEAR(d * f.left.depth.at<float>(v, u), m.left.fx * m.baselineM, 1e-4);
        ++ground;
      }
    }
  EXPECT_GT(wall, 100000);
  EXPECT_GT(ground, 20000);
}

TEST(SimStereo, LeftAndRightViewsAreConsistent) {
  const StereoModel m = stereoModel();
  const StereoFrame f = renderStereo(wallOverGround(), m, CameraParams{}, synth::bakedBandTable(), 3);
  const cv::Mat gl = grey(f.left), gr = grey(f.right);
  double sl = 0, sr = 0, sll = 0, srr = 0, slr = 0;
  int n = 0;
  for (int v = 0; v < 360; ++v)  // wall rows
    for (int u = kWallDisparity; u < f.disparity.cols; ++u) {
      const int ur = u - kWallDisparity;
      ASSERT_EQ(f.occluded.at<std::uint8_t>(v, u), 0);
      ASSERT_EQ(f.right.classIds.at<std::uint8_t>(v, ur), f.left.classIds.at<std::uint8_t>(v, u));
      ASSERT_NEAR(f.right.depth.at<float>(v, ur), f.left.depth.at<float>(v, u), 1e-3);
      const double a = gl.at<std::uint8_t>(v, u), b = gr.at<std::uint8_t>(v, ur);
      sl += a; sr += b; sll += a * a; srr += b * b; slr += a * b;
      ++n;
    }
  // Same world texture in both views (up to independent sensor noise): strongly correlated.
  const double cov = slr / n - sl / n * sr / n;
  const double corr = cov / std::sqrt((sll / n - sl / n * sl / n) * (srr / n - sr / n * sr / n));
  RecordProperty("left_right_correlation", std::to_string(corr));
  EXPECT_GT(corr, 0.85);
  // The left border columns of the wall have no partner in the right view.
  for (int v = 0; v < 360; v += 17)
    for (int u = 0; u < kWallDisparity - 1; ++u) EXPECT_EQ(f.occluded.at<std::uint8_t>(v, u), 255) << u;
}

TEST(SimStereo, SemiGlobalBlockMatchingRecoversTheDisparity) {
  const StereoModel m = stereoModel();
  const StereoFrame f = renderStereo(wallOverGround(), m, CameraParams{}, synth::bakedBandTable(), 8);
  const int block = 7;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, 48, block, 8 * block * block, 32 * block * block, 1, 0, 10);
  cv::Mat disp16;
  sgbm->compute(grey(f.left), grey(f.right), disp16);
  int tested = 0, matched = 0, good = 0;
  for (int v = block; v < disp16.rows - block; ++v)
    for (int u = 64; u < disp16.cols - block; ++u) {
      if (f.occluded.at<std::uint8_t>(v, u) || f.disparity.at<float>(v, u) <= 0) continue;
      ++tested;
      const double est = disp16.at<std::int16_t>(v, u) / 16.0;
      if (est <= 0) continue;
      ++matched;
      if (std::abs(est - f.disparity.at<float>(v, u)) <= 1.0) ++good;
    }
  RecordProperty("sgbm_matched", std::to_string(static_cast<double>(matched) / tested));
  RecordProperty("sgbm_within_1px", std::to_string(static_cast<double>(good) / matched));
  ASSERT_GT(tested, 150000);
  EXPECT_GT(static_cast<double>(matched) / tested, 0.8);
  EXPECT_GT(static_cast<double>(good) / matched, 0.9);
}

TEST(SimStereo, IdenticalForOneAndTwoThreadsAndDeterministicForASeed) {
  const Scene scene = buildScene(presetDescription("campus"), 6);
  StereoModel m = stereoModel(160, 120);
  m.left.pose = forwardCamera({0, 0, scene.terrain().heightAt(0, 0) + 1.2f});
  auto render = [&] { return renderStereo(scene, m, CameraParams{}, synth::bakedBandTable(), 6, 2); };
  const StereoFrame a = test::withThreads(1, render), b = test::withThreads(2, render);
  for (Band band : kAllBands) {
    EXPECT_TRUE(sameBits(a.left.image.band(band), b.left.image.band(band)));
    EXPECT_TRUE(sameBits(a.right.image.band(band), b.right.image.band(band)));
  }
  EXPECT_TRUE(sameBits(a.disparity, b.disparity));
  EXPECT_TRUE(sameBits(a.occluded, b.occluded));
  const StereoFrame c = renderStereo(scene, m, CameraParams{}, synth::bakedBandTable(), 7, 2);
  EXPECT_FALSE(sameBits(a.left.image.band(Band::Red), c.left.image.band(Band::Red)));
}

TEST(SimStereo, WritesNamedFilesAndRejectsBadBaseline) {
  const StereoModel m = stereoModel(96, 72);
  const StereoFrame f = renderStereo(wallOverGround(), m, CameraParams{}, synth::bakedBandTable(), 1);
  const auto dir = std::filesystem::temp_directory_path() / ("sylva_stereo_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  writeStereoFrame(dir, 12, f);
  writeStereoCalib(dir, m);
  for (const char* what : {"left.png", "right.png", "disparity.tiff", "depth.tiff", "right_depth.tiff", "occlusion.png",
                           "labels.png", "class.png", "instance.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string("stereo_0012_") + what))) << what;
  EXPECT_TRUE(std::filesystem::exists(dir / "stereo_calib.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "stereo_calib.yaml"));
  EXPECT_FALSE(std::filesystem::exists(dir / "stereo_0012_rgb.png"));
  std::filesystem::remove_all(dir);
  StereoModel bad = m;
  bad.baselineM = 0;
  EXPECT_THROW(renderStereo(wallOverGround(), bad, CameraParams{}, synth::bakedBandTable(), 1), Error);
}

}  // namespace
}  // namespace sylva::sim
