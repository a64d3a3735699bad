#include "sylva/sim/multicam.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sensor_files.hpp"
#include "sylva/calibration/multicam_geometry.hpp"
#include "sylva/calibration/pmd.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/sim/shading.hpp"
#include "sylva/synth/sensor_model.hpp"

namespace sylva::sim {
namespace {

using synth::splitmix64;

int floorDiv(int a, int b) noexcept { return a >= 0 ? a / b : -((-a + b - 1) / b); }

void requirePositive(double v, const char* field) {
  if (!(v > 0) || !std::isfinite(v)) throw Error(field, "must be a positive number");
}
void requireNonNegative(double v, const char* field) {
  if (!(v >= 0) || !std::isfinite(v)) throw Error(field, "must be a non-negative number");
}

}  // namespace

MultiCamModel MultiCamModel::standard(double hfovDeg) {
  MultiCamModel m;
  m.colour = CameraModel::fromFov(640, 480, hfovDeg);
  return m;
}

CameraModel MultiCamModel::pmdCamera() const {
  CameraModel p;
  p.width = pmdWidth();
  p.height = pmdHeight();
  p.fx = colour.fx / block;
  p.fy = colour.fy / block;
  p.cx = (colour.cx - registrationOffsetPx.x) / block;
  p.cy = (colour.cy - registrationOffsetPx.y) / block;
  p.pose = colour.pose;
  return p;
}

cv::Rect MultiCamModel::pmdBlock(int i, int j) const noexcept {
  return {block * i + registrationOffsetPx.x, block * j + registrationOffsetPx.y, block, block};
}

cv::Point MultiCamModel::colourToPmd(int u, int v) const noexcept {
  return {floorDiv(u - registrationOffsetPx.x, block), floorDiv(v - registrationOffsetPx.y, block)};
}

void MultiCamModel::validate() const {
  colour.validate();
  if (block < 1 || block > 64) throw Error("multicam.block", "must be in [1, 64]");
  if (registrationOffsetPx.x < 0 || registrationOffsetPx.y < 0 || registrationOffsetPx.x >= block ||
      registrationOffsetPx.y >= block)
    throw Error("multicam.registrationOffsetPx", "must be in [0, block)");
  if (pmdWidth() < 1 || pmdHeight() < 1) throw Error("multicam.block", "colour image smaller than one PMD pixel");
}

void PmdParams::validate() const {
  calibration::pmdAmbiguityRangeM(modulationHz);  // throws pmd.modulationHz
  requirePositive(integrationMs, "pmd.integrationMs");
  requireNonNegative(ledElectronsPerMs, "pmd.ledElectronsPerMs");
  requireNonNegative(ambientElectronsPerMs, "pmd.ambientElectronsPerMs");
  if (!(demodulationContrast > 0 && demodulationContrast <= 1))
    throw Error("pmd.demodulationContrast", "must be in (0, 1]");
  requirePositive(fullWellElectrons, "pmd.fullWellElectrons");
  requireNonNegative(readNoiseElectrons, "pmd.readNoiseElectrons");
  requireNonNegative(darkElectrons, "pmd.darkElectrons");
  requireNonNegative(minAmplitudeElectrons, "pmd.minAmplitudeElectrons");
  if (raysPerSide < 1 || raysPerSide > 16) throw Error("pmd.raysPerSide", "must be in [1, 16]");
  if (!(maxRangeM > 0.1) || !std::isfinite(maxRangeM)) throw Error("pmd.maxRangeM", "must be > 0.1");
}

void MultiCamParams::validate() const {
  colour.validate();
  pmd.validate();
}

double lookDownPitchDeg(double heightM, double farSlantM, double vfovDeg) {
  return calibration::lookDownPitch(heightM, farSlantM, vfovDeg);  // eq. 5.1
}

MultiCamFrame renderMultiCam(const Scene& scene, const MultiCamModel& model, const MultiCamParams& params,
                             const synth::BandTable& table, std::uint64_t seed, std::uint64_t frame) {
  model.validate();
  params.validate();
  const PmdParams& pp = params.pmd;
  MultiCamFrame out;
  out.colour = renderCamera(scene, model.colour, params.colour, table, seed, frame ^ kMultiCamColourStream);

  const CameraModel pmd = model.pmdCamera();
  const Shader shader(scene, table, synth::lightingSetup(params.colour.lighting), seed);
  const cv::Size size(pmd.width, pmd.height);
  for (cv::Mat& a : out.samples) a.create(size, CV_32F);
  for (cv::Mat* m : {&out.distance, &out.phase, &out.amplitude, &out.intensity, &out.rangeTruth, &out.ambientElectrons,
                     &out.activeElectrons})
    m->create(size, CV_32F);
  out.valid.create(size, CV_8U);
  out.classIds.create(size, CV_8U);

  const int n = pp.raysPerSide;
  const double perRay = 1.0 / (n * n);
  const double kAct = pp.ledElectronsPerMs * pp.integrationMs;
  const double kAmb = pp.ambientElectronsPerMs * pp.integrationMs;
  const double phasePerM = 4.0 * M_PI * pp.modulationHz / calibration::kSpeedOfLightMps;
  const double read2 = pp.readNoiseElectrons * pp.readNoiseElectrons;
  const float maxRange = static_cast<float>(pp.maxRangeM);
  constexpr int kNir = static_cast<int>(Band::Nir);

  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      std::array<float*, 4> A{};
      for (int k = 0; k < 4; ++k) A[k] = out.samples[k].ptr<float>(j);
      float* dist = out.distance.ptr<float>(j);
      float* pha = out.phase.ptr<float>(j);
      float* amp = out.amplitude.ptr<float>(j);
      float* inten = out.intensity.ptr<float>(j);
      float* truth = out.rangeTruth.ptr<float>(j);
      float* ambOut = out.ambientElectrons.ptr<float>(j);
      float* actOut = out.activeElectrons.ptr<float>(j);
      std::uint8_t* val = out.valid.ptr<std::uint8_t>(j);
      std::uint8_t* cls = out.classIds.ptr<std::uint8_t>(j);
      for (int i = 0; i < size.width; ++i) {
        const std::uint64_t pixel = static_cast<std::uint64_t>(j) * static_cast<std::uint64_t>(size.width) + i;
        double act = 0, amb = 0, zr = 0, zi = 0;
        for (int sy = 0; sy < n; ++sy)
          for (int sx = 0; sx < n; ++sx) {
            Ray ray = pmd.pixelRay(i + (sx + 0.5) / n, j + (sy + 0.5) / n);
            ray.key = rayKey(seed, 'P', frame, pixel * static_cast<std::uint64_t>(n * n) + sy * n + sx);
            const Hit hit = scene.intersect(ray, 1e-3f, maxRange);
            if (!hit.hit()) {
              amb += kAmb * shader.sky(ray.dir).signal[kNir];
              continue;
            }
            const ShadedSample s = shader.shade(ray, hit);
            const double r = std::max(0.05, static_cast<double>(hit.t));
            const double cosInc = std::max(0.0f, -dot(hit.normal, ray.dir));
            const double e = kAct * s.albedo * s.ledNir * cosInc / (r * r);
            const double phi = phasePerM * hit.t;
            act += e;
            zr += e * std::cos(phi);
            zi += e * std::sin(phi);
            amb += kAmb * s.signal[kNir];
          }
        act *= perRay;
        amb *= perRay;
        zr *= perRay;
        zi *= perRay;
        ambOut[i] = static_cast<float>(amb);
        actOut[i] = static_cast<float>(act);

        // Noise-free samples A_k = B + a sin(phi + (k-1) pi/2), then shot + read noise, saturation.
        const double a = pp.demodulationContrast * std::hypot(zr, zi);
        const double phi0 = std::atan2(zi, zr);
        const double B = act + amb + pp.darkElectrons;
        const std::uint64_t key = rayKey(seed, 'Q', frame, pixel);
        bool saturated = false;
        double s4[4];
        for (int k = 0; k < 4; ++k) {
          const double clean = B + a * std::sin(phi0 + k * (M_PI / 2));
          const double z = synth::normalFromBits(splitmix64(key + 0x9E3779B97F4A7C15ull * (k + 1)));
          double v = clean + std::sqrt(std::max(0.0, clean) + read2) * z;
          if (v >= pp.fullWellElectrons) saturated = true;
          v = std::clamp(v, 0.0, pp.fullWellElectrons);
          s4[k] = v;
          A[k][i] = static_cast<float>(v);
        }
        const calibration::PmdSample d = calibration::decodePmd(s4[0], s4[1], s4[2], s4[3], pp.modulationHz);
        dist[i] = static_cast<float>(d.distanceM);
        pha[i] = static_cast<float>(d.phase);
        amp[i] = static_cast<float>(d.amplitude);
        inten[i] = static_cast<float>(d.offset);
        val[i] = (!saturated && d.amplitude >= pp.minAmplitudeElectrons) ? 255 : 0;

        // Truth: the pixel's centre ray, and the majority class of its colour block.
        Ray centre = pmd.pixelRay(i + 0.5, j + 0.5);
        centre.key = key;
        const Hit ch = scene.intersect(centre, 1e-3f, maxRange);
        truth[i] = ch.t;
        int counts[kSimClassCount] = {};
        const cv::Rect blk = model.pmdBlock(i, j);
        for (int v = blk.y; v < blk.y + blk.height; ++v) {
          const std::uint8_t* c = out.colour.classIds.ptr<std::uint8_t>(v);
          for (int u = blk.x; u < blk.x + blk.width; ++u) ++counts[std::min<int>(c[u], kSimClassCount - 1)];
        }
        cls[i] = static_cast<std::uint8_t>(std::max_element(counts, counts + kSimClassCount) - counts);
      }
    }
  });
  return out;
}

cv::Mat pmdToColourGrid(const cv::Mat& pmdImage, const MultiCamModel& model) {
  model.validate();
  if (pmdImage.cols != model.pmdWidth() || pmdImage.rows != model.pmdHeight())
    throw Error("multicam.pmdImage", "size does not match the PMD grid of the model");
  cv::Mat out = cv::Mat::zeros(model.colour.height, model.colour.width, pmdImage.type());
  cv::Mat up;
  cv::resize(pmdImage, up, cv::Size(pmdImage.cols * model.block, pmdImage.rows * model.block), 0, 0, cv::INTER_NEAREST);
  up.copyTo(out(cv::Rect(model.registrationOffsetPx.x, model.registrationOffsetPx.y, up.cols, up.rows)));
  return out;
}

void writeMultiCamFrame(const std::filesystem::path& dir, int frameIndex, const MultiCamFrame& frame,
                        const MultiCamModel& model) {
  const std::string p = "multicam_" + detail::frameTag(frameIndex);
  detail::writeColourFiles(dir, p + "_rgb.png", p, frame.colour);
  for (int k = 0; k < 4; ++k)
    io::writeImageAtomic(dir / (p + "_pmd_a" + std::to_string(k + 1) + ".tiff"), frame.samples[k]);
  cv::Mat amp16;
  frame.amplitude.convertTo(amp16, CV_16U);  // rounds, saturates at 65535
  io::writeImageAtomic(dir / (p + "_pmd_depth.tiff"), frame.distance);
  io::writeImageAtomic(dir / (p + "_pmd_amplitude.png"), amp16);
  io::writeImageAtomic(dir / (p + "_pmd_intensity.tiff"), frame.intensity);
  io::writeImageAtomic(dir / (p + "_pmd_valid.png"), frame.valid);
  io::writeImageAtomic(dir / (p + "_pmd_range_truth.tiff"), frame.rangeTruth);
  io::writeImageAtomic(dir / (p + "_pmd_class.png"), frame.classIds);
  io::writeImageAtomic(dir / (p + "_nir.png"), pmdToColourGrid(amp16, model));
}

void writeMultiCamCalib(const std::filesystem::path& dir, const MultiCamModel& model, const PmdParams& pmd,
                        double mountHeightM, double mountPitchDeg) {
  using detail::yamlNumber;
  const CameraModel p = model.pmdCamera();
  std::string s =
      "# sylva simulator: MultiCam (colour CMOS + PMD behind one lens, shared optical centre, no baseline).\n"
      "# PMD pixel (i, j) covers colour pixels [block*i + offset_x, +block) x [block*j + offset_y, +block).\n";
  s += "colour:\n  width: " + std::to_string(model.colour.width) + "\n  height: " + std::to_string(model.colour.height) +
       "\n  camera_matrix: " + detail::yamlCameraMatrix(model.colour) + "\n";
  s += "pmd:\n  width: " + std::to_string(p.width) + "\n  height: " + std::to_string(p.height) +
       "\n  camera_matrix: " + detail::yamlCameraMatrix(p) + "\n";
  s += "registration:\n  block: " + std::to_string(model.block) + "\n  offset_x: " +
       std::to_string(model.registrationOffsetPx.x) + "\n  offset_y: " + std::to_string(model.registrationOffsetPx.y) +
       "\n  colour_to_pmd_translation: [0, 0, 0]\n";
  s += "modulation_hz: " + yamlNumber(pmd.modulationHz) + "\nambiguity_range_m: " +
       yamlNumber(calibration::pmdAmbiguityRangeM(pmd.modulationHz)) + "\nintegration_ms: " +
       yamlNumber(pmd.integrationMs) + "\nsample_convention: \"A_k = b + a sin(phi + (k-1) pi/2)\"\n"
       "distance: radial\n";
  if (mountHeightM > 0)
    s += "mount:\n  height_m: " + yamlNumber(mountHeightM) + "\n  pitch_deg: " + yamlNumber(mountPitchDeg) + "\n";
  io::writeFileAtomic(dir / "multicam_calib.yaml", s);
}

cv::Mat renderFlatGroundReference(const MultiCamModel& model, const MultiCamParams& params,
                                  const synth::BandTable& table, std::uint64_t seed, int frames) {
  if (frames < 1 || frames > 256) throw Error("multicam.referenceFrames", "must be in [1, 256]");
  const Scene flat = buildScene(SceneDescription{}, seed);
  const cv::Size size(model.pmdWidth(), model.pmdHeight());
  cv::Mat sum = cv::Mat::zeros(size, CV_64F), count = cv::Mat::zeros(size, CV_64F);
  for (int f = 0; f < frames; ++f) {
    const MultiCamFrame mf = renderMultiCam(flat, model, params, table, seed, static_cast<std::uint64_t>(f));
    cv::Mat d;
    mf.distance.convertTo(d, CV_64F);
    cv::add(sum, d, sum, mf.valid);
    cv::add(count, cv::Scalar(1.0), count, mf.valid);
  }
  cv::Mat range(size, CV_32F);
  for (int j = 0; j < size.height; ++j)
    for (int i = 0; i < size.width; ++i) {
      const double n = count.at<double>(j, i);
      range.at<float>(j, i) = n > 0 ? static_cast<float>(sum.at<double>(j, i) / n) : std::numeric_limits<float>::quiet_NaN();
    }
  return range;
}

void writeFlatGroundReference(const std::filesystem::path& dir, const cv::Mat& range, double heightM, double pitchDeg,
                              int frames) {
  using detail::yamlNumber;
  io::writeImageAtomic(dir / "multicam_ground_reference.tiff", range);
  const std::string s =
      "# sylva simulator: flat-ground reference of the MultiCam (dissertation 5.2), radial distances r_i in\n"
      "# multicam_ground_reference.tiff (float32 m, NaN = no usable return), mean of `frames` recordings.\n"
      "height_m: " + yamlNumber(heightM) + "\npitch_deg: " + yamlNumber(pitchDeg) + "\nframes: " +
      std::to_string(frames) + "\nwidth: " + std::to_string(range.cols) + "\nheight: " + std::to_string(range.rows) +
      "\n";
  io::writeFileAtomic(dir / "multicam_ground_reference.yaml", s);
}

}  // namespace sylva::sim
