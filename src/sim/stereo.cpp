#include "sylva/sim/stereo.hpp"

#include <opencv2/core/utility.hpp>

#include <cmath>
#include <string>

#include "sensor_files.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"

namespace sylva::sim {

StereoModel StereoModel::standard(double hfovDeg, double baselineM) {
  StereoModel m;
  m.left = CameraModel::fromFov(640, 480, hfovDeg);
  m.baselineM = baselineM;
  return m;
}

CameraModel StereoModel::right() const {
  CameraModel r = left;
  r.pose.t = left.pose.apply(Vec3{static_cast<float>(baselineM), 0, 0});
  return r;
}

void StereoModel::validate() const {
  left.validate();
  if (!(baselineM > 0) || !(baselineM < 10)) throw Error("stereo.baselineM", "must be in (0, 10) m");
}

StereoFrame renderStereo(const Scene& scene, const StereoModel& model, const CameraParams& params,
                         const synth::BandTable& table, std::uint64_t seed, std::uint64_t frame) {
  model.validate();
  CameraParams p = params;
  p.worldTexture = true;
  StereoFrame out;
  out.left = renderCamera(scene, model.left, p, table, seed, frame ^ kStereoLeftStream);
  out.right = renderCamera(scene, model.right(), p, table, seed, frame ^ kStereoRightStream);
  const cv::Size size = out.left.depth.size();
  out.disparity.create(size, CV_32F);
  out.occluded.create(size, CV_8U);
  const double fB = model.left.fx * model.baselineM;
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* zl = out.left.depth.ptr<float>(v);
      const float* zr = out.right.depth.ptr<float>(v);
      float* disp = out.disparity.ptr<float>(v);
      std::uint8_t* occ = out.occluded.ptr<std::uint8_t>(v);
      for (int u = 0; u < size.width; ++u) {
        const double z = zl[u];
        if (!std::isfinite(z) || z <= 0) {
          disp[u] = 0.0f;
          occ[u] = 0;
          continue;
        }
        const double d = fB / z;
        disp[u] = static_cast<float>(d);
        const long ur = std::lround(u - d);
        bool hidden = ur < 0;
        if (!hidden) {
          const double zOther = zr[ur];
          hidden = !(std::abs(zOther - z) <= 0.02 * z + 0.02);
        }
        occ[u] = hidden ? 255 : 0;
      }
    }
  });
  return out;
}

void writeStereoFrame(const std::filesystem::path& dir, int frameIndex, const StereoFrame& frame) {
  const std::string p = "stereo_" + detail::frameTag(frameIndex);
  // Left view with its truth under the stereo prefix, right view image only (+ its depth).
  detail::writeColourFiles(dir, p + "_left.png", p, frame.left);
  detail::writeColourFiles(dir, p + "_right.png", "", frame.right);
  io::writeImageAtomic(dir / (p + "_right_depth.tiff"), frame.right.depth);
  io::writeImageAtomic(dir / (p + "_disparity.tiff"), frame.disparity);
  io::writeImageAtomic(dir / (p + "_occlusion.png"), frame.occluded);
}

void writeStereoCalib(const std::filesystem::path& dir, const StereoModel& model) {
  using detail::yamlNumber;
  const CameraModel& c = model.left;
  auto P = [&](double tx) {
    return yamlNumber(c.fx) + " 0 " + yamlNumber(c.cx) + " " + yamlNumber(tx) + " 0 " + yamlNumber(c.fy) + " " +
           yamlNumber(c.cy) + " 0 0 0 1 0";
  };
  std::string kitti = "P0: " + P(0) + "\nP1: " + P(-c.fx * model.baselineM) + "\nR0_rect: 1 0 0 0 1 0 0 0 1\n" +
                      "baseline: " + yamlNumber(model.baselineM) + "\n";
  io::writeFileAtomic(dir / "stereo_calib.txt", kitti);
  std::string y = "# sylva simulator: rectified stereo pair, left = reference; right centre = left + B * x_left.\n";
  y += "image_width: " + std::to_string(c.width) + "\nimage_height: " + std::to_string(c.height) +
       "\ncamera_matrix: " + detail::yamlCameraMatrix(c) + "\nbaseline_m: " + yamlNumber(model.baselineM) +
       "\ndisparity: \"d = fx * baseline / z, u_right = u_left - d\"\n";
  io::writeFileAtomic(dir / "stereo_calib.yaml", y);
}

}  // namespace sylva::sim
