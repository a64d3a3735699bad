// The MultiCam geometry of calibration/multicam_geometry.hpp on simulated PMD frames, where the
// truth is known: eq. 5.2 on the flat ground the reference was recorded on (h ~ 0), a box of known
// height, the look-down pitch of eq. 5.1 against the rendered view, and the flat-ground method
// against the intrinsics method.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim_test_util.hpp"
#include "sylva/calibration/multicam_geometry.hpp"
#include "sylva/calibration/pmd.hpp"
#include "sylva/sim/multicam.hpp"

namespace sylva::sim {
namespace {

constexpr double kHeight = 1.2;

MultiCamModel lookDownModel(double pitchDeg) {
  MultiCamModel m = MultiCamModel::standard();
  m.colour.pose = test::forwardCamera({0, 0, static_cast<float>(kHeight)});
  m.colour.pose.R = Mat3::rotY(static_cast<float>(pitchDeg * M_PI / 180.0)) * m.colour.pose.R;
  return m;
}

double vfov(const MultiCamModel& m) { return calibration::verticalFov(m.colour.fy, m.colour.height); }

calibration::MultiCamIntrinsics intrinsicsOf(const MultiCamModel& m) {
  const CameraModel p = m.pmdCamera();
  calibration::MultiCamIntrinsics in;
  in.fx = p.fx;
  in.fy = p.fy;
  in.cx = p.cx;
  in.cy = p.cy;
  in.pmdSize = {p.width, p.height};
  in.colourSize = {m.colour.width, m.colour.height};
  in.block = m.block;
  return in;
}

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

TEST(SimMultiCamGeometry, LookDownPitchPutsTheUpperEdgeAtTheFarSlantDistance) {
  const double pitch = calibration::lookDownPitch(kHeight, 7.0, vfov(MultiCamModel::standard()));
  const MultiCamModel m = lookDownModel(pitch);
  std::vector<Primitive> prims;
  test::addGround(prims);
  const Scene flat = test::makeScene(prims);
  const MultiCamFrame f = renderMultiCam(flat, m, MultiCamParams{}, synth::bakedBandTable(), 3);
  // The centre ray of the top PMD row, extrapolated half a pixel up, is the upper edge AOB of eq. 5.1.
  const CameraModel pmd = m.pmdCamera();
  const double rowAngle = std::atan((0.5 - pmd.cy) / pmd.fy);  // above the optical axis (< 0)
  const double expected = kHeight / std::sin(pitch * M_PI / 180.0 + rowAngle);
  const double rendered = 0.5 * (f.rangeTruth.at<float>(0, 31) + f.rangeTruth.at<float>(0, 32));
  EXPECT_NEAR(rendered, expected, 0.01 * expected);
  EXPECT_NEAR(kHeight / std::sin((pitch - 0.5 * vfov(m)) * M_PI / 180.0), 7.0, 1e-9);
  EXPECT_LT(expected, 7.0);
  EXPECT_GT(expected, 6.0);
}

TEST(SimMultiCamGeometry, FlatGroundHeightIsZeroAndABoxHasItsHeightWithinPmdNoise) {
  const MultiCamModel m = lookDownModel(calibration::lookDownPitch(kHeight, 7.0, vfov(MultiCamModel::standard())));
  const double pitch = calibration::lookDownPitch(kHeight, 7.0, vfov(m));
  std::vector<Primitive> prims;
  test::addGround(prims);
  const Scene flat = test::makeScene(prims);
  MultiCamParams params;
  const calibration::FlatGroundReference ref{renderFlatGroundReference(m, params, synth::bakedBandTable(), 11, 8),
                                             {kHeight, pitch}, "ref.tiff"};
  const calibration::MultiCamIntrinsics in = intrinsicsOf(m);
  // Flat ground, a fresh frame: h ~ 0 within the distance noise.
  const MultiCamFrame g = renderMultiCam(flat, m, params, synth::bakedBandTable(), 12);
  const calibration::MultiCamPoints pg = calibration::reconstructFlatGround(g.distance, g.valid, ref, in, {kHeight, pitch}, "g");
  // Each height error against the PMD noise it should have: sigma_h = (H / r) sigma_d sqrt(1 + 1/8)
  // (query frame + 8-frame reference), sigma_d = c / (4 pi f) sqrt(b + read^2) / (sqrt(2) a) from the
  // noise-free electrons of the frame.
  std::vector<double> z, h;
  const PmdParams& pp = params.pmd;
  for (int j = 0; j < 48; ++j)
    for (int i = 0; i < 64; ++i) {
      const double hi = pg.height.at<float>(j, i);
      if (!std::isfinite(hi)) continue;
      const double act = g.activeElectrons.at<float>(j, i), amb = g.ambientElectrons.at<float>(j, i);
      const double a = pp.demodulationContrast * act, bb = act + amb + pp.darkElectrons;
      const double sigmaD = calibration::kSpeedOfLightMps / (4 * M_PI * pp.modulationHz) *
                            std::sqrt(bb + pp.readNoiseElectrons * pp.readNoiseElectrons) / (std::sqrt(2.0) * a);
      const double sigmaH = kHeight / ref.range.at<float>(j, i) * sigmaD * std::sqrt(1.0 + 1.0 / 8.0);
      z.push_back(std::abs(hi) / sigmaH);
      h.push_back(hi);
    }
  ASSERT_GT(z.size(), 64u * 48u * 9 / 10);
  EXPECT_LT(medianOf(z), 1.0);              // |N(0,1)| has median 0.674: errors are the PMD noise
  EXPECT_LT(std::abs(medianOf(h)), 0.01);   // and unbiased
  // A 0.4 m box 1 m x 1 m on that ground, ~2.6 m ahead: its top's PMD pixels read 0.4 m.
  const double top = 0.4;
  prims.push_back(test::box({2.6f, 0, static_cast<float>(top / 2)}, {0.5f, 0.5f, static_cast<float>(top / 2)},
                            SimClass::Building, synth::Material::Concrete, 7));
  const Scene withBox = test::makeScene(prims);
  const MultiCamFrame b = renderMultiCam(withBox, m, params, synth::bakedBandTable(), 13);
  const calibration::MultiCamPoints pb = calibration::reconstructFlatGround(b.distance, b.valid, ref, in, {kHeight, pitch}, "b");
  const calibration::MultiCamPoints pi = calibration::reconstructFromIntrinsics(b.distance, b.valid, in, {kHeight, pitch}, "b");
  const CameraModel pmd = m.pmdCamera();
  std::vector<double> boxH, boxHi, boxErr;
  for (int j = 1; j < 47; ++j)
    for (int i = 1; i < 63; ++i) {
      // Pixels whose whole 3x3 neighbourhood sees the box top (truth from the exact ray length).
      bool inside = true;
      for (int dj = -1; dj <= 1 && inside; ++dj)
        for (int di = -1; di <= 1 && inside; ++di) {
          const Ray r = pmd.pixelRay(i + di + 0.5, j + dj + 0.5);
          const double z = r.origin.z + r.dir.z * b.rangeTruth.at<float>(j + dj, i + di);
          inside = std::abs(z - top) < 1e-3;
        }
      if (!inside || !std::isfinite(pb.height.at<float>(j, i))) continue;
      boxH.push_back(pb.height.at<float>(j, i));
      boxHi.push_back(pi.height.at<float>(j, i));
    }
  ASSERT_GE(boxH.size(), 10u);
  // PMD noise: sigma_d of a few cm at 2-3 m; h = H (1 - d / r) scales it by H / r ~ 0.45.
  EXPECT_NEAR(medianOf(boxH), top, 0.03);
  EXPECT_NEAR(medianOf(boxHi), top, 0.03);
}

}  // namespace
}  // namespace sylva::sim
