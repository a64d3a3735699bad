// Exposure normalisation and clipped samples of the spreading detector (issue 11).
//
// Why: FH superpixels (absolute intensity differences against k in 8-bit units), the Gabor texture
// energy (T0 in grey units), the colour term C_ij (chromatic coordinates of normalised values, set
// against D_ip = 1/ζ, which has no intensity unit), MNDVI (logs of 8-bit digital numbers) and the
// lighting check (absolute levels) all change when a frame is darker or brighter. Scaling every
// band of the frame by one common gain g = exposureReference / s, with s a robust brightness
// statistic of the frame itself, makes all of them invariant to a global exposure gain: a frame
// multiplied by any a > 0 that clips nothing has s' = a·s, so g'·a = g and the normalised frame
// is the same. One common gain (not one per band) keeps every band ratio — NDVI, the RGB indices
// and the direction of the chromatic coordinates are unchanged by it.
//
// s = median over the valid pixels (every second pixel of every second row) of the mean of the
// frame's bands, in normalised units; exact (not binned), so s is homogeneous of degree 1. The
// median ignores glints and deep shadows as long as they cover less than half of the frame. A
// black frame (s = 0) keeps gain 1.
//
// Clipped samples. Where a band is clipped is read from the frame itself, band by band: its
// clip level is clipLevel · sourceMax, lowered to the band's maximum code M when at least clipMass
// of the valid pixels sit exactly at M and M >= clipSearchFloor · sourceMax (a sensor saturates
// at one code and piles the clipped samples onto it; an unclipped natural frame holds a few
// pixels at its maximum; a pile-up in the lower half of the range is content, e.g. a flat
// synthetic patch, not saturation). A sample >= its band's level is clipped: its true value is
// unknown, only bounded below by the level. What that means for the seed index:
//   - red + NIR, NIR clipped, red not: true NIR >= the measured code c, NDVI grows with NIR, so
//     the measured NDVI (c − R)/(c + R) is a lower bound of the true one — kept as the pixel's
//     NDVI: a pixel that passes a threshold truly passes it (high where red is low). The MNDVI
//     gate of §6.4 is, with CWFID's thresholds, a NIR-brightness test (N_dn >= 19–24 ln(R_dn + 1))
//     that rejects NIR-dark soil specks whose NDVI is noise. A clipped NIR is as bright as the
//     sensor can tell, and its absolute value after exposure normalisation says nothing about the
//     true one (over-exposure 3.5: the plants' NIR clips at 255, the normalising gain 0.3 makes it
//     78, below the gate, true value ~131): the gate passes for such a pixel (`lowerBound`).
//     Such a pixel whose bound is below the round's threshold but above the soil's level (halfway
//     between the frame's median NDVI and tauLow) is undecided for the spectral test and decided
//     by the vision step from round 1 (SpreadingParams::boundFollowVision, on by default).
//   - red clipped (alone or with NIR): NDVI and MNDVI fall with red, so the measured values are
//     upper bounds (red alone) or carry no ratio information at all (both): the pixel is
//     "spectrally undecided".
//   - RGB-only: red or blue clipped is undecided (ExG = 3g − 1, ExGR, GLI fall with red and
//     blue). Green alone clipped keeps its index: they all grow with green, so it is a lower
//     bound (VARI too where G + R > B). Bright plants of a cheap camera clip in green first
//     (weedNet: up to half of the plant pixels of a frame).
// An undecided pixel is never a seed and, by default, never vegetation. With clippedFollowVision
// it joins sVeg exactly when its spreading-graph node is in the vision-based set VbS (its
// superpixel was reached through colour and texture); off by default because on CWFID at gain
// 2.5 the soil clips in red and spreading into it cost 0.34 mean IoU (0.83 -> 0.49).
#pragma once

#include <opencv2/core.hpp>

#include "sylva/core/multispectral_image.hpp"

namespace sylva::vegetation {

struct SpreadingParams;

// The clip level of one band (source units) by the rule above: clipLevel · sourceMax, or the
// band's maximum code over the valid pixels when its mass and level say the band saturated there.
double bandClipLevel(const cv::Mat& band, const cv::Mat& valid, double sourceMax, const SpreadingParams& p);

// The robust brightness statistic s above (normalised units, 0 for a frame with no valid pixel).
double exposureStatistic(const MultispectralImage& image);

struct ExposureNormalised {
  MultispectralImage image;  // every band × gain, same sourceMax and valid mask (shares nothing)
  double statistic = 0;      // s of the input frame
  double gain = 1;           // g applied (1 when normalisation is off or s = 0)
  // CV_8UC1, 255 where the pixel is spectrally undecided (rule above); empty when no pixel is.
  cv::Mat undecided;
  // CV_8UC1, 255 where NIR is clipped and red is not (NDVI mode: NDVI is a lower bound, the MNDVI
  // gate passes); empty when no pixel is.
  cv::Mat lowerBound;
};

// The normalised frame for the stages after step 1 (p.exposureNormalise off: gain 1, a copy that
// shares the planes). `rgbOnly` picks the clipping rule of the RGB-only mode.
ExposureNormalised normaliseExposure(const MultispectralImage& image, const SpreadingParams& p, bool rgbOnly);

}  // namespace sylva::vegetation
