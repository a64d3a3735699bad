// Local shadow compensation of the spreading detector's spectral tests (issue 11; red + NIR only).
//
// Why: a cast shadow removes (part of) the direct sun and keeps the diffuse light, whose colour is
// not the sun's: under crops and weeds the diffuse light is NIR-rich (sunlit leaves reflect ~61 %
// of NIR but ~5 % of red), so inside a shadow every surface's NIR/red ratio rises by the same factor
// T_nir / T_red (docs/methods.md "synth — sylva relight": 1.8 in a full umbra) and its brightness
// falls by 5–10×. NDVI is not invariant to that: shadowed soil (NDVI 0.04) reads 0.32 and shadowed
// plants 0.64; and the MNDVI gate (a NIR-brightness test, spreading_exposure.hpp) rejects every
// shadowed plant. A global gain (exposure normalisation) cannot undo a local illuminant.
//
// What: the illuminant of a neighbourhood is read from its soil. Over blocks of `block` × the frame
// width, with B(x) = the median over the block of the band mean (R + N)/2 and Q(x) = the
// `soilQuantile` quantile of ln(N/R) (soil is the low end of the NIR/red distribution: the soil
// line), and B0, Q0 the same statistics over the whole frame,
//   r(x) = B(x) / B0           (local brightness relative to the frame)
//   d(x) = Q(x) − Q0           (local shift of the soil's log NIR/red)
// block values interpolated bilinearly between block centres. A neighbourhood is treated as shadow
// in proportion w(x) = clamp((1 − r) / (1 − shadowLevel), 0, 1): not at all when it is as bright as
// the frame or brighter, fully when it is at shadowLevel of the frame's brightness or darker. The
// spectral tests then read
//   NIR' = NIR · exp(−w · max(d, 0)) · gain,   red' = red · gain,
//   gain = exp(−ln r · min(1, |ln r| / ln(1/shadowLevel)))
// i.e. the shadow's NIR/red shift is taken out (only a rise, only where darker: shadows under
// vegetation raise it), and the neighbourhood's brightness is brought to the frame's (both ways,
// fully beyond a factor 1/shadowLevel: a sun patch, shining, is darkened as a shadow is brightened —
// the MNDVI gate then tests NIR against the local light, and the NIR/red misregistration at the
// edges of sunlit soil clods, bright enough to pass an absolute gate, does not). NDVI is unchanged
// by the gain; MNDVI sees it. Why the shift is one-sided: a block full of plants has a higher
// NIR/red low quantile and is brighter than the frame (plant band mean (51 + 131)/2 > soil
// (67 + 72)/2 on CWFID); correcting it would lower the plants' NDVI. A plant larger than a block in
// a shadow is the failure case (its blocks have no soil): `block` 0.12 of the width (155 px on
// CWFID) keeps soil in most blocks; 0.05 lost the large shadowed leaves (development set, below).
// Invariances: a global gain changes B and B0 alike (r, d unchanged), so the exposure invariance
// of the detector holds; a frame without shadows (r ≈ 1 everywhere) is unchanged up to the blocks
// of dark soil, whose d ≈ 0. Pixels whose ratio is undefined (R or N <= 0, clipped) do not enter Q.
// Only NDVI / MNDVI use the corrected bands; superpixels, texture and colour term do not.
#pragma once

#include <opencv2/core.hpp>

#include "sylva/core/multispectral_image.hpp"

namespace sylva::vegetation {

struct ShadowCompensationParams {
  double block = 0.12;         // block side, share of the frame width (>= 8 px)
  double soilQuantile = 0.25;  // quantile of ln(N/R) taken as the soil line of a block
  double shadowLevel = 0.5;    // relative brightness at and below which a block is fully shadow
};

struct ShadowCompensation {
  cv::Mat nirFactor;  // CV_32FC1 per pixel: NIR' = NIR · nirFactor
  cv::Mat redFactor;  // CV_32FC1 per pixel: red' = red · redFactor
  double shadowShare = 0;  // share of the pixels with w > 0
};

// The per-pixel factors above for a red + NIR frame (`exclude`: CV_8UC1, non-zero = pixels kept
// out of the statistics, e.g. clipped; may be empty). Throws sylva::Error("image", ...) without
// red or NIR.
ShadowCompensation shadowCompensation(const MultispectralImage& image, const cv::Mat& exclude,
                                      const ShadowCompensationParams& p);

// The frame with red and NIR multiplied by the factors (other bands and the valid mask kept).
MultispectralImage applyShadowCompensation(const MultispectralImage& image, const ShadowCompensation& c);

}  // namespace sylva::vegetation
