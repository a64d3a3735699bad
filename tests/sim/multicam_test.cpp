// MultiCam / PMD renderer against analytic geometry and the noise model of sim/multicam.hpp.
#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include "sim_test_util.hpp"
#include "sylva/calibration/pmd.hpp"
#include "sylva/core/error.hpp"
#include "sylva/sim/multicam.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::sim {
namespace {

using test::box;
using test::forwardCamera;
using test::makeScene;
using test::sameBits;

// Wall whose front face is the plane x = d (faces the camera at the origin, sunlit by the default sun).
Primitive wall(float d, synth::Material m, float yCentre = 0, float halfY = 200) {
  return box({d + 0.5f, yCentre, 0}, {0.5f, halfY, 200}, SimClass::Building, m, 2);
}

MultiCamModel model(int colourW = 640, int colourH = 480) {
  MultiCamModel m;
  m.colour = CameraModel::fromFov(colourW, colourH, 50.0);
  m.colour.pose = forwardCamera({0, 0, 1.0f});
  return m;
}

// Predicted distance noise of a pixel, sigma_d = c / (4 pi f) * sqrt(b + read^2) / (sqrt(2) a),
// from the noise-free electrons (not from the decoded, noisy values).
double predictedSigma(const MultiCamFrame& f, const PmdParams& p, int y, int x) {
  const double act = f.activeElectrons.at<float>(y, x), amb = f.ambientElectrons.at<float>(y, x);
  const double a = p.demodulationContrast * act, b = act + amb + p.darkElectrons;
  return calibration::kSpeedOfLightMps / (4 * M_PI * p.modulationHz) * std::sqrt(b + p.readNoiseElectrons * p.readNoiseElectrons) /
         (std::sqrt(2.0) * a);
}

TEST(SimMultiCam, PlaneAtKnownDistanceGivesRadialDistanceWithinPredictedNoise) {
  const Scene scene = makeScene({wall(3.0f, synth::Material::Concrete)});
  const MultiCamModel m = model();
  MultiCamParams p;
  const MultiCamFrame f = renderMultiCam(scene, m, p, synth::bakedBandTable(), 5);
  ASSERT_EQ(f.distance.cols, 64);
  ASSERT_EQ(f.distance.rows, 48);
  const CameraModel pmd = m.pmdCamera();
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      // Radial distance of the pixel centre ray to the plane x = 3.
      const Ray r = pmd.pixelRay(x + 0.5, y + 0.5);
      const double truth = 3.0 / r.dir.x;
      ASSERT_NEAR(f.rangeTruth.at<float>(y, x), truth, 1e-3);
      ASSERT_EQ(f.valid.at<std::uint8_t>(y, x), 255);
      ASSERT_EQ(f.classIds.at<std::uint8_t>(y, x), static_cast<int>(SimClass::Building));
      const double zn = (f.distance.at<float>(y, x) - truth) / predictedSigma(f, p.pmd, y, x);
      sum += zn;
      sum2 += zn * zn;
      ++n;
    }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  RecordProperty("normalised_error_sd", std::to_string(sd));
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));  // unbiased
  EXPECT_NEAR(sd, 1.0, 0.1);                    // the noise has the analytic spread
}

TEST(SimMultiCam, PhaseWrapsAtTheAmbiguityRange) {
  const Scene scene = makeScene({wall(9.0f, synth::Material::PaintedMetal)});
  MultiCamParams p;
  p.pmd.ambientElectronsPerMs = 0;      // geometry test: no sunlight noise
  p.pmd.ledElectronsPerMs = 40000;      // strong source so 9 m returns a clean phase
  const MultiCamFrame f = renderMultiCam(scene, model(), p, synth::bakedBandTable(), 5);
  const double range = calibration::pmdAmbiguityRangeM(20e6);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < f.distance.rows; ++y)
    for (int x = 0; x < f.distance.cols; ++x) {
      const double truth = f.rangeTruth.at<float>(y, x);
      ASSERT_GT(truth, 9.0 - 1e-3);
      sum += f.distance.at<float>(y, x) - (truth - range);
      ++n;
      ASSERT_LT(f.distance.at<float>(y, x), 3.5);  // reads ~1.5-2.9 m, never ~9 m
    }
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  // Centre pixel: 9 m reads 9 - 7.49 = 1.51 m.
  EXPECT_NEAR(f.distance.at<float>(24, 32), 9.0 - range, 0.1);
}

TEST(SimMultiCam, AmplitudeFallsWithDistanceSquared) {
  MultiCamParams p;
  p.pmd.ambientElectronsPerMs = 0;
  p.pmd.ledElectronsPerMs = 8000;  // keep the shot-noise bias of |Z| (Rician) small at 6 m
  const MultiCamModel m = model();
  auto meanAmplitude = [&](float d) {
    const MultiCamFrame f = renderMultiCam(makeScene({wall(d, synth::Material::Concrete)}), m, p, synth::bakedBandTable(), 9);
    // Divide out the cos^3 of the off-axis angle: a ~ cos(theta) / r^2 = cos^3(theta) / d^2.
    const CameraModel pmd = m.pmdCamera();
    double s = 0;
    for (int y = 0; y < f.amplitude.rows; ++y)
      for (int x = 0; x < f.amplitude.cols; ++x) {
        const double c = pmd.pixelRay(x + 0.5, y + 0.5).dir.x;
        s += f.amplitude.at<float>(y, x) / (c * c * c);
      }
    return s / f.amplitude.total();
  };
  const double a2 = meanAmplitude(2.0f), a4 = meanAmplitude(4.0f), a6 = meanAmplitude(6.0f);
  RecordProperty("ratio_2_4", std::to_string(a2 / a4));
  RecordProperty("ratio_2_6", std::to_string(a2 / a6));
  EXPECT_NEAR(a2 / a4, 4.0, 0.25);  // texture of the wall differs slightly between the two views
  EXPECT_NEAR(a2 / a6, 9.0, 0.6);
}

TEST(SimMultiCam, SunlightNoiseIsStrongerOnLowNirMaterials) {
  // Left half (world y > 0, image left) green leaves (rho_870 ~ 0.64), right half asphalt (~0.13), both at 3 m.
  const Scene scene = makeScene({wall(3.0f, synth::Material::GreenLeaves, 50.0f, 50.0f),
                                 wall(3.0f, synth::Material::Asphalt, -50.0f, 50.0f)});
  const MultiCamModel m = model();
  auto spread = [&](const MultiCamFrame& f, int x0, int x1) {
    double s = 0, s2 = 0;
    int n = 0;
    for (int y = 0; y < f.distance.rows; ++y)
      for (int x = x0; x < x1; ++x) {
        const double e = f.distance.at<float>(y, x) - f.rangeTruth.at<float>(y, x);
        s += e;
        s2 += e * e;
        ++n;
      }
    return std::sqrt(s2 / n - (s / n) * (s / n));
  };
  MultiCamParams sun;
  sun.pmd.ledElectronsPerMs = 2000;  // a weak source (or a far target): ambient shot noise dominates
  const MultiCamFrame fs = renderMultiCam(scene, m, sun, synth::bakedBandTable(), 21);
  ASSERT_EQ(fs.classIds.at<std::uint8_t>(10, 5), static_cast<int>(SimClass::Building));
  const double leavesSun = spread(fs, 0, 30), asphaltSun = spread(fs, 34, 64);
  MultiCamParams shade = sun;
  shade.pmd.ambientElectronsPerMs = 0;  // same scene without sunlight at 870 nm
  const MultiCamFrame fd = renderMultiCam(scene, m, shade, synth::bakedBandTable(), 21);
  const double asphaltShade = spread(fd, 34, 64);
  RecordProperty("sigma_leaves_sun", std::to_string(leavesSun));
  RecordProperty("sigma_asphalt_sun", std::to_string(asphaltSun));
  RecordProperty("sigma_asphalt_shade", std::to_string(asphaltShade));
  EXPECT_GT(asphaltSun, 1.8 * leavesSun) << leavesSun << " " << asphaltSun;
  EXPECT_GT(asphaltSun, 1.4 * asphaltShade) << asphaltShade;
  // Ambient light shows in the intensity b (eq. 2.10) but not in the amplitude a (eq. 2.9).
  EXPECT_GT(cv::mean(fs.intensity)[0], 2.0 * cv::mean(fd.intensity)[0]);
  EXPECT_NEAR(cv::mean(fs.amplitude)[0] / cv::mean(fd.amplitude)[0], 1.0, 0.05);
}

TEST(SimMultiCam, SaturationFlagsPixels) {
  const Scene scene = makeScene({wall(0.25f, synth::Material::PaintedMetal)});
  const MultiCamFrame f = renderMultiCam(scene, model(), MultiCamParams{}, synth::bakedBandTable(), 2);
  EXPECT_EQ(cv::countNonZero(f.valid), 0);  // 0.25 m white paint at 10 ms overflows the full well
  double maxA = 0;
  cv::minMaxLoc(f.samples[0], nullptr, &maxA);
  EXPECT_LE(maxA, MultiCamParams{}.pmd.fullWellElectrons);
}

TEST(SimMultiCam, RegistrationMapsTenByTenBlocksThroughOneOpticalCentre) {
  MultiCamModel m = model();
  m.registrationOffsetPx = {3, 7};
  ASSERT_EQ(m.pmdWidth(), 63);  // (640 - 3) / 10
  ASSERT_EQ(m.pmdHeight(), 47);
  const CameraModel pmd = m.pmdCamera();
  EXPECT_EQ(pmd.pose.t.z, m.colour.pose.t.z);  // no baseline
  for (int j = 0; j < m.pmdHeight(); j += 5)
    for (int i = 0; i < m.pmdWidth(); i += 7) {
      const cv::Rect b = m.pmdBlock(i, j);
      EXPECT_EQ(b, cv::Rect(10 * i + 3, 10 * j + 7, 10, 10));
      // Every colour pixel of the block maps back to (i, j), the neighbours outside do not.
      for (int v = b.y; v < b.y + b.height; ++v)
        for (int u = b.x; u < b.x + b.width; ++u) ASSERT_EQ(m.colourToPmd(u, v), cv::Point(i, j));
      EXPECT_NE(m.colourToPmd(b.x - 1, b.y), cv::Point(i, j));
      EXPECT_NE(m.colourToPmd(b.x, b.y + b.height), cv::Point(i, j));
      // The PMD ray through a sub-pixel position is the colour ray through the same image point.
      for (double s : {0.0, 0.25, 0.5, 1.0}) {
        const Ray rp = pmd.pixelRay(i + s, j + 1 - s);
        const Ray rc = m.colour.pixelRay(b.x + 10 * s, b.y + 10 * (1 - s));
        EXPECT_NEAR(rp.dir.x, rc.dir.x, 1e-6);
        EXPECT_NEAR(rp.dir.y, rc.dir.y, 1e-6);
        EXPECT_NEAR(rp.dir.z, rc.dir.z, 1e-6);
      }
    }
  // Scene check: a wall edge seen at the same block in both images.
  const Scene scene = makeScene({wall(4.0f, synth::Material::Brick, 100.0f, 100.0f)});  // y > 0 only: image left half
  const MultiCamFrame f = renderMultiCam(scene, m, MultiCamParams{}, synth::bakedBandTable(), 3);
  for (int j = 0; j < f.classIds.rows; ++j)
    for (int i = 0; i < f.classIds.cols; ++i) {
      const cv::Rect b = m.pmdBlock(i, j);
      const int centreClass = f.colour.classIds.at<std::uint8_t>(b.y + 5, b.x + 5);
      const int pmdClass = f.classIds.at<std::uint8_t>(j, i);
      if (std::abs(b.x + 5 - m.colour.cx) > 10) {
        EXPECT_EQ(pmdClass, centreClass) << i << "," << j;
      }
      const bool wallHit = std::isfinite(f.rangeTruth.at<float>(j, i));
      EXPECT_EQ(wallHit, pmdClass == static_cast<int>(SimClass::Building)) << i << "," << j;
    }
  // PMD values resampled onto the colour grid land on exactly the block of their pixel.
  cv::Mat ids(m.pmdHeight(), m.pmdWidth(), CV_32S);
  for (int j = 0; j < ids.rows; ++j)
    for (int i = 0; i < ids.cols; ++i) ids.at<std::int32_t>(j, i) = 1 + j * 1000 + i;
  const cv::Mat grid = pmdToColourGrid(ids, m);
  ASSERT_EQ(grid.size(), cv::Size(640, 480));
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const cv::Point q = m.colourToPmd(u, v);
      const bool inside = q.x >= 0 && q.y >= 0 && q.x < ids.cols && q.y < ids.rows && u >= 3 && v >= 7;
      ASSERT_EQ(grid.at<std::int32_t>(v, u), inside ? 1 + q.y * 1000 + q.x : 0) << u << "," << v;
    }
  EXPECT_THROW(pmdToColourGrid(cv::Mat(5, 5, CV_32F), m), Error);
  m.registrationOffsetPx = {10, 0};
  EXPECT_THROW(m.validate(), Error);
}

TEST(SimMultiCam, LookDownPitchFollowsEquation51) {
  // H = 1.5 m, far edge at OB = 7.5 m, vertical aperture 37.5 deg: theta = asin(0.2) + 18.75 deg.
  EXPECT_NEAR(lookDownPitchDeg(1.5, 7.5, 37.5), std::asin(0.2) * 180 / M_PI + 18.75, 1e-9);
  EXPECT_THROW(lookDownPitchDeg(2.0, 1.0, 30), Error);
}

TEST(SimMultiCam, IdenticalForOneAndTwoThreadsAndDeterministicForASeed) {
  const Scene scene = buildScene(presetDescription("forest-trail"), 4);
  MultiCamModel m = model(160, 120);
  m.colour.pose = forwardCamera({0, 0, scene.terrain().heightAt(0, 0) + 1.2f});
  auto render = [&] { return renderMultiCam(scene, m, MultiCamParams{}, synth::bakedBandTable(), 4, 1); };
  const MultiCamFrame a = test::withThreads(1, render), b = test::withThreads(2, render);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(sameBits(a.samples[k], b.samples[k])) << k;
  EXPECT_TRUE(sameBits(a.distance, b.distance));
  EXPECT_TRUE(sameBits(a.amplitude, b.amplitude));
  EXPECT_TRUE(sameBits(a.rangeTruth, b.rangeTruth));
  EXPECT_TRUE(sameBits(a.classIds, b.classIds));
  EXPECT_TRUE(sameBits(a.colour.image.band(Band::Red), b.colour.image.band(Band::Red)));
  const MultiCamFrame c = renderMultiCam(scene, m, MultiCamParams{}, synth::bakedBandTable(), 5, 1);
  EXPECT_FALSE(sameBits(a.samples[0], c.samples[0]));
}

TEST(SimMultiCam, WritesNamedFilesAndRejectsBadParameters) {
  const Scene scene = makeScene({wall(3.0f, synth::Material::Concrete)});
  const MultiCamModel m = model(160, 120);
  const MultiCamFrame f = renderMultiCam(scene, m, MultiCamParams{}, synth::bakedBandTable(), 1);
  const auto dir = std::filesystem::temp_directory_path() / ("sylva_multicam_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  writeMultiCamFrame(dir, 3, f, m);
  writeMultiCamCalib(dir, m, PmdParams{});
  for (const char* what : {"rgb.png", "nir.png", "labels.png", "class.png", "instance.png", "depth.tiff", "pmd_a1.tiff", "pmd_a2.tiff",
                           "pmd_a3.tiff", "pmd_a4.tiff", "pmd_depth.tiff", "pmd_amplitude.png", "pmd_intensity.tiff",
                           "pmd_valid.png", "pmd_range_truth.tiff", "pmd_class.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string("multicam_0003_") + what))) << what;
  EXPECT_TRUE(std::filesystem::exists(dir / "multicam_calib.yaml"));
  std::filesystem::remove_all(dir);
  MultiCamParams bad;
  bad.pmd.modulationHz = 0;
  EXPECT_THROW(renderMultiCam(scene, m, bad, synth::bakedBandTable(), 1), Error);
  bad = MultiCamParams{};
  bad.pmd.raysPerSide = 0;
  EXPECT_THROW(bad.validate(), Error);
  bad = MultiCamParams{};
  bad.pmd.demodulationContrast = 1.5;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace sylva::sim
