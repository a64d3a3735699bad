// Re-lighting of real images into the lighting groups of Table 6.1 (§6.5): under-exposure,
// over-exposure, shadow and strong shining, applied band by band to a real multispectral image
// (any subset of red, green, blue, NIR) so that its truth mask stays valid.
//
// Model (docs/methods.md, "sylva relight"). Every effect is a per-pixel, per-band change of the
// light reaching the sensor, pushed through the same camera model as synth v1 (sensor_model.hpp):
//   linear value L = transfer⁻¹(v)             v = input value (source units, 0..sourceMax)
//   new mean      M = G_b(x) · L + A(x)         G = irradiance gain per band, A = glint radiance
//   noise            variance topped up so that a darker exposure has the shot and read noise of a
//                    real shorter exposure (see below); no noise is removed where G > 1
//   output        round(clamp(transfer(M + noise), 0, sourceMax))
// Units: electrons e = L / sourceMax · fullWellElectrons. An input that already carries shot noise
// (variance e) and read noise (r²) is scaled to G²·(e + r²); a real exposure G·e has variance
// G·e + r², so for G < 1 the top-up variance is (G − G²)·e + (1 − G²)·r² (exact for Poisson +
// Gaussian noise), plus the shot noise of the glint electrons. Integer inputs are first spread over
// their quantisation step with a uniform dither in (−0.5, 0.5) so that gains > 1 do not leave a
// comb-shaped histogram. Pixels whose gain is exactly 1 with no glint are copied bit-exactly.
//
// Effects and their strength (RelightParams):
//   good     identity (a copy), for a reference group written by the same tool
//   under    G = underGain (< 1) everywhere: the frame collected a fraction of the light.
//   over     G = overGain (> 1) everywhere, clipping at sourceMax band by band (bands with higher
//            levels clip first: on CWFID the NIR of plants, then the soil's red).
//   shadow   soft cast shadows: a smooth random field thresholded at shadowCoverage, edges blurred
//            over a penumbra; inside the umbra a fraction shadowDepth of the direct sun is blocked
//            and the pixel keeps the diffuse light: skylight (blue-rich, NIR-poor) plus light
//            scattered and transmitted by the sunlit vegetation around it (NIR-rich), in proportion
//            shadowVegetationLight. shadowTransmission() gives the per-band umbra gain, derived from
//            the band-integrated spectra of spectral_library.hpp (the sky illuminant, green leaves
//            and grass). With the defaults red falls more than NIR; with shadowVegetationLight = 0
//            (open sky, opaque occluder) NIR falls more than red — documented in docs/methods.md.
//   shining  bright sun patches (gain 1 + sunBoost · directShare_b inside, soft edges) and specular
//            glints: small spots covering glintCoverage of the frame whose radiance is spectrally
//            flat (equal in every white-balanced band: glintStrength × the white level × sourceMax,
//            times the local sun irradiance), so they push NDVI towards 0; saturating where they
//            exceed sourceMax.
//
// Transfer curve: TransferCurve::Linear assumes the file stores values proportional to the light
// (machine-vision cameras with gamma off, such as CWFID's); Srgb decodes the IEC 61966-2-1 curve
// first and re-encodes it after (consumer RGB cameras).
//
// Determinism: the same (image, effect, params, seed) give bit-identical output on any machine and
// thread count — shapes come from one std::mt19937_64 stream per call, per-pixel noise from a
// counter-based hash of seed, band and pixel index (sensor_model.hpp).
// Cost: O(pixels · bands) plus a few Gaussian blurs; a 1296x966 CWFID frame takes ~0.1 s.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "sylva/core/band.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/synth/scene.hpp"

namespace sylva::synth {

enum class RelightEffect { Good, Under, Over, Shadow, Shining };
// Short names used on the command line: "good", "under", "over", "shadow", "shining".
std::string_view relightEffectName(RelightEffect e) noexcept;
// Accepts the short names and the lighting-group names ("under-exposure", ...).
std::optional<RelightEffect> parseRelightEffect(std::string_view name) noexcept;
std::vector<RelightEffect> allRelightEffects();  // good, under, over, shadow, shining
// The lighting group of Table 6.1 the effect produces (the manifest's group column).
Lighting relightLighting(RelightEffect e) noexcept;

enum class TransferCurve { Linear, Srgb };
std::string_view transferCurveName(TransferCurve t) noexcept;  // "linear", "srgb"

struct RelightParams {
  // Camera (defaults = synth v1's sensor model).
  double fullWellElectrons = kFullWellElectrons;    // electrons at sourceMax (sets shot noise)
  double readNoiseElectrons = kReadNoiseElectrons;  // rms electrons added per read
  double whiteLevel = kWhiteLevel;  // fraction of sourceMax a white reflector under sun gives (glints)
  TransferCurve transfer = TransferCurve::Linear;

  double underGain = 0.25;  // under: light collected relative to the input, in (0, 1)

  double overGain = 2.5;  // over: light collected relative to the input, in (1, 64]

  double shadowDepth = 0.9;            // shadow: blocked fraction of the direct sun, in (0, 1]
  double shadowCoverage = 0.45;        // fraction of the frame inside shadows, in (0, 1)
  double shadowSize = 0.3;             // shadow feature size, fraction of the image width, (0, 4]
  double penumbra = 0.015;             // penumbra width (Gaussian sigma), fraction of width, [0, 0.2]
  double shadowVegetationLight = 0.2;  // share of the diffuse light in shadow that comes from sunlit
                                       // vegetation instead of the sky, in [0, 1]

  double sunBoost = 1.0;           // shining: extra direct sun inside patches, in suns, (0, 16]
  double sunPatchCoverage = 0.4;   // fraction of the frame inside sun patches, in (0, 1)
  double sunPatchSize = 0.25;      // patch feature size, fraction of the image width, (0, 4]
  double glintCoverage = 0.02;     // fraction of the frame covered by glints, in [0, 0.5]
  double glintSize = 2.5;          // glint spot size in pixels, [1, 64]
  double glintStrength = 1.5;      // peak glint radiance, in white-under-sun units, [0, 16]

  // Throws sylva::Error naming the field ("relight.underGain", ...) for a value out of range.
  void validate() const;

  // The effect's strength: underGain, overGain, shadowDepth or sunBoost (good: none).
  // strengthField() names it ("underGain", ...; empty for good).
  double strength(RelightEffect e) const noexcept;
  void setStrength(RelightEffect e, double value) noexcept;
  static std::string_view strengthField(RelightEffect e) noexcept;
};

// Gain of each band (sylva::Band order) in the umbra of a shadow (shadow fraction 1), relative to
// the sunlit pixel: ((1 − depth) + diffuse_b) / (1 + sky_b) with diffuse_b = (1 − f)·sky_b +
// f·veg_b·(1 + sky_b), sky_b the band-integrated white reflector under the sky illuminant relative
// to the direct sun and veg_b the mean band reflectance of green grass and green leaves
// (bakedBandTable()). f = shadowVegetationLight, depth = shadowDepth.
std::array<double, kBandCount> shadowTransmission(const RelightParams& p);
// Extra gain per band per sun of additional direct light, 1 / (1 + sky_b): a pixel already lit by
// sun + sky receives direct-sun-coloured light only.
std::array<double, kBandCount> directShare();

struct RelightResult {
  MultispectralImage image;  // same size, bands, sourceMax and valid mask as the input
  // shadow: shadow fraction 0..1 (1 = umbra); shining: sun-patch fraction 0..1; else empty. CV_32F.
  cv::Mat lightMap;
  // shining: glint radiance in white-under-sun units before the patch gain (0 = no glint); else
  // empty. CV_32F.
  cv::Mat glints;
};

// Re-lights `image` (which must have at least one band; integer sources must hold integers in
// [0, sourceMax]). Throws sylva::Error("relight", ...) for an empty image and the validate()
// errors of `params`.
RelightResult relight(const MultispectralImage& image, RelightEffect effect, const RelightParams& params,
                      std::uint64_t seed);

}  // namespace sylva::synth
