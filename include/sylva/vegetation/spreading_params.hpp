// SpreadingParams — every parameter of the spreading detector (spreading_detector.hpp), with the
// dissertation's defaults (§6.4) or ours where the text gives none (docs/methods.md says which).
//
// Contract
// - One table (SpreadingParams::table(), core/param_table.hpp) declares every field: key, range,
//   default and doc; validate(), applyOverride(), the JSON documents and the docs table of
//   docs/methods.md come from it. Errors are sylva::Error("spreading.<dotted key>", ...).
// - Parameter files: {"spreading": {key: value, ...}} (or the bare object), keys dotted for the
//   nested structs ("segmentation.k"); the nested form reads alike; unknown keys are errors.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/param_table.hpp"
#include "sylva/features/texture.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/vegetation/spreading_colour_index.hpp"
#include "sylva/vegetation/spreading_illumination.hpp"

namespace sylva::vegetation {

// Where the seeds and the spectral-reflectance spreading come from.
enum class SeedSource {
  Auto,       // NdviMndvi when red + nir are present, else RgbIndex
  NdviMndvi,  // §6.4: NDVI >= τ && MNDVI >= η
  RgbIndex,   // RGB-only mode: rgbIndex >= t (thresholds from rgbThreshold)
};
enum class RgbThreshold {
  Otsu,   // per image: t_low = Otsu over all finite values, t_up = Otsu over the values >= t_low
  Fixed,  // rgbTauUp / rgbTauLow (set by hand, or learned with `sylva train spreading` on RGB data)
};
// Which planes give the colour term C_ij.
enum class ColourSpace {
  Auto,           // Opponent with red + green + blue, else VisibleAndNir
  Opponent,       // (O1, O2) of eq. 6.2 (needs red, green, blue)
  VisibleAndNir,  // Helmert contrasts of the visible bands present + nir (red+nir: (N − R)/√2)
};
enum class TextureSign { Absolute, Signed };  // T_ij = |T_R(i) − T_R(j)| or signed (eq. 6.16)
enum class SpreadUnit { Superpixel, Pixel };  // nodes of the vision-based spreading graph
enum class TextureBand { Auto, VisibleGrey, Nir };  // grey image of the Gabor bank
enum class Lighting { Good, Harsh };  // Harsh = strong shine or shadow (§6.4: c = 1.8)

struct SpreadingParams {
  // Step 1 / step 5 thresholds, §6.4 ("τ0 = 0.429, η0 = 0.961, τ_low = 0.231, η_low = 0.956").
  double tauUp = 0.429;
  double etaUp = 0.961;
  double tauLow = 0.231;
  double etaLow = 0.956;
  SeedSource seedSource = SeedSource::Auto;
  // false: the MNDVI half of the seed and SRbS tests is dropped (NDVI only). §6.5: without an
  // active NIR light source "the MNDVI is no longer useful" — e.g. CWFID's passive camera.
  bool useMndvi = true;
  spectral::IndexParams indexParams;  // MNDVI ε and digital-number scale (spectral/indices.hpp)

  // Exposure normalisation (spreading_exposure.hpp): before every stage that uses absolute
  // intensity (MNDVI, lighting check, superpixels, texture, colour term), every band is scaled by
  // exposureReference / s, s = the frame's median band mean (normalised units). Default 0.29: the
  // median of s over CWFID's even half (per image 0.265–0.302), so a normally exposed CWFID frame
  // keeps a gain within 0.9–1.1 (docs/methods.md "Exposure invariance").
  bool exposureNormalise = true;
  double exposureReference = 0.29;
  // A sample >= clipLevel · sourceMax is clipped. Pixels whose seed index depends on a clipped
  // band it falls with (red + NIR: red; RGB: red or blue) are spectrally undecided: never
  // seeds and never vegetation, or with clippedFollowVision vegetation when their node is in VbS
  // (off: on CWFID at gain 2.5 the soil clips in red, and spreading into it cost 0.34 mean IoU).
  double clipLevel = 1.0;
  // Clipping read from the data (spreading_exposure.hpp): a band is also clipped at its maximum
  // code when at least clipMass of the valid pixels hold it and that code is >= clipSearchFloor ·
  // sourceMax (clipMass 1 = off). 0.2 %: a saturated band piles several per cent onto its top
  // code (re-lit CWFID over-exposure: 90–97 % of the plants' NIR pixels); on the normal CWFID
  // frames the whole clipping change moves mean IoU by 0.001 (docs/methods.md).
  double clipMass = 0.002;
  double clipSearchFloor = 0.5;
  bool clippedFollowVision = false;
  // NIR clipped, red not (NDVI a lower bound): a pixel whose bound lies between the soil's level
  // (halfway from the frame's median NDVI to tauLow) and the round's threshold is decided by the
  // vision step from round 1 (spreading_exposure.hpp).
  bool boundFollowVision = true;
  // Local shadow compensation of NDVI / MNDVI (red + NIR; spreading_illumination.hpp): the
  // NIR/red shift and the darkness of neighbourhoods darker than the frame are taken out before
  // the spectral tests. Off by default (the dissertation has none); on in spreading_cwfid.json.
  bool shadowCompensate = false;
  ShadowCompensationParams shadow;

  // RGB-only mode (not in the dissertation): ExG (Woebbecke 1995) or ExGR (Meyer & Neto 2008).
  spectral::IndexKind rgbIndex = spectral::IndexKind::ExG;
  RgbThreshold rgbThreshold = RgbThreshold::Otsu;
  double rgbTauUp = 0.10;   // Fixed mode, seeds
  double rgbTauLow = 0.02;  // Fixed mode, lower bound of step 5
  // true: the RGB-only index is the learned linear colour index (spreading_colour_index.hpp) with
  // these weights instead of rgbIndex (`train spreading --learn index` sets both).
  bool rgbColourIndex = false;
  ColourIndexWeights colourIndex;
  // RGB-only mode: the index of every pixel is replaced by the mean over its superpixel (step 2)
  // before seeds and step 5 — noisy soil specks and leaf glints take their region's value.
  bool regionMeanIndex = false;

  // Spreading scale c, §6.4: 2.4 in good light, 1.8 under strong shine or shadow. With
  // autoSpreadScale the lighting check below picks one per image; otherwise spreadScale is used.
  double spreadScale = 2.4;
  double spreadScaleHarsh = 1.8;
  bool autoSpreadScale = true;
  // Lighting check (ours; the text only says "an early step of checking lighting conditions"):
  // Harsh when more than saturatedShare of the valid pixels have a visible band >= saturatedLevel
  // (normalised) — highlights: shine, glare, over-exposure, and the sunlit parts of a frame whose
  // exposure was opened for a large shadow — or more than darkShare of the pixels have a visible
  // mean <= darkLevel. Defaults measured on synth v1 scenes (docs/methods.md "Lighting check"):
  // the brightest visible band reaches half of full scale on <= 0.3 % of the pixels of good-light
  // scenes and on >= 3.4 % under shining, shadow and over-exposure. The dark test is off
  // (darkShare = 1): plants are dark in every visible band (green grass at 5–7 % of full scale), so
  // a visible-darkness share mistakes a well-lit meadow for shadow. CWFID's parameter file keeps
  // the earlier levels (0.98 / 0.05 / 0.08 / 0.30), under which all of its images are Good.
  double saturatedLevel = 0.5;
  double saturatedShare = 0.015;
  double darkLevel = 0.08;
  double darkShare = 1.0;

  // Eq. 6.17 weights, w1 + w2 = 1 (validate() checks it to 1e-9). Learned with
  // `sylva train spreading` on CWFID's even half (data/params/spreading_cwfid.json; the command is
  // in docs/methods.md): the constraint D_ij <= D_ip is best met with almost only colour.
  double w1 = 0.03;  // texture
  double w2 = 0.97;  // colour
  double colourScale = 1.0;  // multiplies C_ij (chromatic coordinates of normalised values)
  ColourSpace colourSpace = ColourSpace::Auto;
  TextureSign textureSign = TextureSign::Absolute;
  TextureBand textureBand = TextureBand::Auto;  // Auto: visible grey with RGB, else nir
  features::UnstructuredTextureParams texture;

  SpreadUnit spreadUnit = SpreadUnit::Superpixel;
  int connectivity = 4;  // 4 or 8: pixel neighbours (and region adjacency) of the spreading graph
  // A superpixel is a tree node when it holds at least one sVeg pixel and at least this share of
  // its pixels is in sVeg. 0 (any sVeg pixel) measured best on CWFID's training half (0.5 lost
  // 0.06–0.14 mean IoU: seeds of small plants rarely fill half a superpixel); docs/methods.md.
  double treeShare = 0.0;
  // Step 7: stop when |added| / |VbS ∪ SRbS| <= tolerance; never more than maxIterations rounds.
  // 0 = repeat until a round adds nothing: SRbS holds many pixels far from every tree node, so
  // the ratio is small from round 1 on and a tolerance of a few percent stops after one round
  // (docs/methods.md has the CWFID numbers).
  double tolerance = 0.0;
  int maxIterations = 30;

  // Step 2 superpixels (segmentation of the colour bands; red + nir for a red+NIR image). k in
  // 8-bit units: 100 (finer than the segmentation module's 300, which merged small plants with
  // soil; docs/methods.md has the CWFID numbers).
  segmentation::ImageParams segmentation = [] {
    segmentation::ImageParams p;
    p.sigma = 0.5;
    p.k = 100.0;
    p.minSize = 100;
    return p;
  }();

  // The one description of every field (key, range, default, doc): validate(), applyOverride(),
  // JSON, help and the docs table come from it (core/param_table.hpp). Keys as below, nested
  // structs dotted ("segmentation.k", "texture.bank.omega0", "indexParams.mndviEpsilon").
  static const ParamTable<SpreadingParams>& table();
  // Throws sylva::Error("spreading.<field>", ...) naming the bad field, e.g.
  // "spreading.texture.bank.kernelSize".
  void validate() const;
  // `key` = a field name, optionally prefixed "spreading." ("tauUp", "segmentation.k",
  // "texture.t0", "seedSource", ...); value as text. Throws sylva::Error("spreading.<key>", ...)
  // for unknown keys or values that do not parse. Does not validate (call validate()).
  void applyOverride(std::string_view key, std::string_view value);
  static std::vector<std::string> overrideKeys();
};

// JSON: {"spreading": {field: value, ...}} or the bare object, the flat form of the table
// (dotted keys: {"segmentation.k": 100}; nested objects read too); unknown keys are errors.
nlohmann::json toJson(const SpreadingParams& params);
SpreadingParams spreadingParamsFromJson(const nlohmann::json& j, const SpreadingParams& base = {});
// Reads a params file written by `sylva train spreading` (or by hand). Throws sylva::Error(path, ...).
SpreadingParams loadSpreadingParams(const std::filesystem::path& path, const SpreadingParams& base = {});

}  // namespace sylva::vegetation
