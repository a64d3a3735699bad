// MultiCam renderer (dissertation §2.4, ch. 5): a 640x480 colour CMOS image plus a 64x48 PMD
// time-of-flight image with its four phase samples A1..A4, modulation (amplitude), intensity and
// wrapped distance, behind one lens (dichroic beam splitter), so the two sensors share the optical
// centre and orientation.
//
// Contract
// - Registration (§2.4 "a two dimensional translation function which maps a 10x10 2D pixel to one
//   single PMD pixel"): PMD pixel (i, j) covers the colour pixels [B*i + ox, B*i + ox + B) x
//   [B*j + oy, B*j + oy + B) with B = MultiCamModel::block (10) and the integer translation
//   (ox, oy) = registrationOffsetPx (default 0, 0). PMD intrinsics are the colour ones divided by B
//   after the shift: fx_p = fx / B, cx_p = (cx - ox) / B (same for y), so the PMD ray through
//   pixel-coordinate (i + s, j + t) is the colour ray through (B (i + s) + ox, B (j + t) + oy):
//   same optical centre, no baseline, no parallax. pmdBlock() / colourToPmd() give the mapping.
// - PMD signal per PMD pixel (electrons per phase sample), from raysPerSide^2 sub-rays on a
//   regular grid inside the pixel (mixed pixels at depth edges and through porous foliage are
//   phasor averages, as on the real chip — "flying pixels"):
//     active   N_act = ledElectronsPerMs * t_int * albedo * rho_870 * cos(theta) / max(r, 0.05)^2
//              (the 870 nm source sits at the optical centre: inverse-square fall-off, Lambertian
//              target; rho_870 = synth BandTable value (material, led, nir), i.e. the material's
//              measured reflectance weighted by the 870 nm / 40 nm FWHM LED spectrum;
//              r = radial distance, theta = incidence angle)
//     ambient  N_amb = ambientElectronsPerMs * t_int * S_nir, S_nir = the passive NIR signal of
//              sim::Shader (sun + sky, cast shadows; white under the direct sun = 1) — sunlight
//              through the PMD's 870 nm band-pass filter, after the chip's background suppression
//     phase    phi = 4 pi f_mod r / c (the light travels 2 r), wrapped modulo 2 pi
//     samples  A_k = N_act + N_amb + darkElectrons + c_d * |Z| sin(arg Z + (k-1) pi / 2) + n_k,
//              Z = mean over sub-rays of N_act e^{i phi}, c_d = demodulationContrast,
//              n_k ~ N(0, A_k + readNoise^2) (shot noise of everything collected, read noise),
//              then clipped to [0, fullWellElectrons] (saturation: the pixel is flagged invalid).
//   Sunlight adds shot noise but no signal: the distance noise sigma_d = c / (4 pi f) *
//   sqrt(b + read^2) / (sqrt(2) a) grows where the active return a is weak against the ambient b
//   — low-NIR-reflectance and far surfaces, most under sun — while bright-NIR vegetation gives
//   smooth depth (the effect ch. 5's S_smooth / P_noise features rely on).
// - Decoding: calibration::decodePmd (eq. 2.7-2.10) of the noisy samples; distance = radial,
//   wrapped into [0, c / (2 f_mod)) (7.49 m at 20 MHz: a wall at 9 m reads 1.51 m).
// - Ground truth: rangeTruth = exact radial distance along the PMD pixel's centre ray (unwrapped,
//   +inf = no surface within maxRangeM); classIds = majority class of the pixel's 10x10 colour
//   block (ties: lowest id); colour-resolution truth in `colour` (sim::CameraFrame).
// - Deterministic for (scene, model, params, seed, frame) whatever the thread count: rows split
//   with cv::parallel_for_, every random draw from counter-based ray keys (sensor tag 'P' for PMD
//   rays; the colour image uses renderCamera with frame stream kMultiCamColourStream ^ frame so its
//   noise is independent of the rig camera's).
// - Cost: colour = renderCamera (640x480); PMD = 64 * 48 * raysPerSide^2 primary + shadow rays.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <filesystem>

#include "sylva/sim/camera.hpp"
#include "sylva/sim/scene.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::sim {

inline constexpr std::uint64_t kMultiCamColourStream = 0x4D43ull << 48;  // frame-key offset of the colour image

struct MultiCamModel {
  CameraModel colour;                 // 640x480 CMOS; its pose is the MultiCam's pose
  int block = 10;                     // colour pixels per PMD pixel side (§2.4: 10x10)
  cv::Point registrationOffsetPx{0, 0};  // integer translation of the PMD grid in colour pixels
  // 640x480 colour with the given horizontal field of view, PMD 64x48 (block 10).
  static MultiCamModel standard(double hfovDeg = 50.0);
  int pmdWidth() const noexcept { return (colour.width - registrationOffsetPx.x) / block; }
  int pmdHeight() const noexcept { return (colour.height - registrationOffsetPx.y) / block; }
  CameraModel pmdCamera() const;      // intrinsics as in the contract, same pose
  cv::Rect pmdBlock(int i, int j) const noexcept;       // colour pixels covered by PMD pixel (i, j)
  cv::Point colourToPmd(int u, int v) const noexcept;   // PMD pixel covering colour pixel (u, v) (may be outside)
  void validate() const;              // throws sylva::Error("multicam.<field>", ...)
};

struct PmdParams {
  double modulationHz = 20e6;          // §2.4: 20 MHz -> 7.49 m unambiguous range
  double integrationMs = 10.0;         // ch. 5 / Fig. 5.2: 10 ms exposure
  double ledElectronsPerMs = 10000.0;  // per sample, white Lambertian at 1 m, normal incidence
  double ambientElectronsPerMs = 4000.0;  // per sample, white reflector under the direct sun
  double demodulationContrast = 0.5;   // c_d: modulated fraction of the active signal
  double fullWellElectrons = 100000.0; // per sample; clipped above (saturation)
  double readNoiseElectrons = 30.0;    // per sample, rms
  double darkElectrons = 200.0;        // per sample, dark current during the integration
  double minAmplitudeElectrons = 20.0; // valid only if the decoded amplitude reaches this
  int raysPerSide = 4;                 // sub-rays per PMD pixel side (mixed pixels)
  double maxRangeM = 100.0;            // no return beyond (light is lost)
  void validate() const;               // throws sylva::Error("pmd.<field>", ...)
};

struct MultiCamParams {
  CameraParams colour;                 // colour CMOS (lighting group also sets the PMD's ambient)
  PmdParams pmd;
  void validate() const;
};

struct MultiCamFrame {
  CameraFrame colour;                  // 640x480 colour (its NIR plane is the camera model's; the
                                       // MultiCam's NIR is the PMD amplitude/intensity)
  std::array<cv::Mat, 4> samples;      // A1..A4, CV_32F electrons, PMD resolution
  cv::Mat distance;                    // CV_32F decoded radial distance, m, wrapped (eq. 2.8)
  cv::Mat phase;                       // CV_32F rad [0, 2 pi) (eq. 2.7)
  cv::Mat amplitude;                   // CV_32F electrons (eq. 2.9): modulated NIR
  cv::Mat intensity;                   // CV_32F electrons (eq. 2.10): active + ambient + dark
  cv::Mat valid;                       // CV_8U 255 = no sample saturated and amplitude >= minimum
  cv::Mat rangeTruth;                  // CV_32F exact radial distance of the centre ray, +inf none
  cv::Mat classIds;                    // CV_8U majority SimClass of the 10x10 colour block
  cv::Mat ambientElectrons, activeElectrons;  // CV_32F noise-free N_amb, N_act (pixel means)
};

MultiCamFrame renderMultiCam(const Scene& scene, const MultiCamModel& model, const MultiCamParams& params,
                             const synth::BandTable& table, std::uint64_t seed, std::uint64_t frame = 0);

// Camera pitch (degrees, down) for the look-down set-up of ch. 5, eq. 5.1:
// theta = arcsin(H / OB) + AOB / 2, so the upper edge of the vertical field of view AOB meets the
// flat ground at slant distance OB (< c / 2f keeps the whole view inside the unambiguous range).
double lookDownPitchDeg(double heightM, double farSlantM, double vfovDeg);

// Files of one frame in `dir` (names <sensor>_<frame>_<what>.<ext>, frame = 4 digits, atomic):
//   multicam_NNNN_rgb.png            colour image (BGR, 8/16-bit as CameraParams::bitDepth)
//   multicam_NNNN_labels.png / _class.png / _instance.png / _depth.tiff   colour-resolution truth
//   multicam_NNNN_pmd_a1.tiff .. _a4.tiff   float32 phase samples, electrons
//   multicam_NNNN_pmd_depth.tiff     float32 decoded radial distance, m (wrapped)
//   multicam_NNNN_pmd_amplitude.png  16-bit amplitude, electrons (saturates at 65535)
//   multicam_NNNN_pmd_intensity.tiff float32 intensity b, electrons
//   multicam_NNNN_pmd_valid.png      255 valid, 0 saturated / weak
//   multicam_NNNN_pmd_range_truth.tiff float32 exact radial distance, m, +inf none
//   multicam_NNNN_pmd_class.png      8-bit SimClass (majority of the 10x10 block)
//   multicam_NNNN_nir.png            16-bit PMD amplitude (electrons) on the colour grid: every colour
//                                    pixel gets the amplitude of the PMD pixel covering it (0 outside),
//                                    the registered NIR band of §2.4 / ch. 5 for rgb+nir pipelines
void writeMultiCamFrame(const std::filesystem::path& dir, int frameIndex, const MultiCamFrame& frame,
                        const MultiCamModel& model);
// dir/multicam_calib.yaml: colour K, PMD K, block, registration offset, modulation frequency and
// ambiguity range, integration time (once per run); with mountHeightM > 0 also the mount
// (`mount: {height_m, pitch_deg}`: optical centre above the ground, pitch down, zero roll / yaw),
// which calibration/multicam_geometry.hpp needs for the flat-ground reconstruction of §5.2.
void writeMultiCamCalib(const std::filesystem::path& dir, const MultiCamModel& model, const PmdParams& pmd,
                        double mountHeightM = 0.0, double mountPitchDeg = 0.0);

// The recorded flat-ground reference of §5.2: the MultiCam at `model.colour.pose` above a flat,
// level, empty ground (SceneDescription defaults: dry soil, no objects), `frames` PMD frames
// averaged per pixel over the frames where the pixel is valid (NaN where never valid: rays above the
// horizon, weak returns). CV_32FC1 radial metres, PMD size. Deterministic for (model, params,
// seed, frames).
cv::Mat renderFlatGroundReference(const MultiCamModel& model, const MultiCamParams& params,
                                  const synth::BandTable& table, std::uint64_t seed, int frames);
// dir/multicam_ground_reference.tiff (the range above) and dir/multicam_ground_reference.yaml
// (height_m, pitch_deg, frames, width, height), atomic.
void writeFlatGroundReference(const std::filesystem::path& dir, const cv::Mat& range, double heightM, double pitchDeg,
                              int frames);

// PMD image (any type) resampled onto the colour grid through the registration (nearest: each
// colour pixel takes the PMD pixel covering it; colour pixels outside the PMD grid get 0).
cv::Mat pmdToColourGrid(const cv::Mat& pmdImage, const MultiCamModel& model);

}  // namespace sylva::sim
