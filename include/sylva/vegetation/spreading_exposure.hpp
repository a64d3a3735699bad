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
// Clipped samples: a sample at or above clipLevel · sourceMax is clipped; its true value is
// unknown (only a lower bound). A clipped band carries no ratio information, so the detector
// treats a pixel as "spectrally undecided" when its seed index depends on a clipped band in a
// direction that could make it look like vegetation:
//   - red + NIR: red clipped (NDVI, MNDVI would be over-estimated or meaningless). NIR alone
//     clipped keeps its index: the measured NDVI is then a lower bound of the true one (NDVI grows
//     with NIR), so a pixel that passes a threshold truly passes it.
//   - RGB-only: red or blue clipped (ExG = 3g − 1, ExGR, GLI fall with red and blue). Green alone
//     clipped keeps its index: they all grow with green, so it is a lower bound (VARI too where
//     G + R > B). Bright plants of a cheap camera clip in green first (weedNet: up to half of
//     the plant pixels of a frame).
// An undecided pixel is never a seed and, by default, never vegetation. With clippedFollowVision
// it joins sVeg exactly when its spreading-graph node is in the vision-based set VbS (its
// superpixel was reached through colour and texture); off by default because on CWFID at gain
// 2.5 the soil clips in red and spreading into it cost 0.34 mean IoU (0.83 -> 0.49).
#pragma once

#include <opencv2/core.hpp>

#include "sylva/core/multispectral_image.hpp"

namespace sylva::vegetation {

struct SpreadingParams;

// The robust brightness statistic s above (normalised units, 0 for a frame with no valid pixel).
double exposureStatistic(const MultispectralImage& image);

struct ExposureNormalised {
  MultispectralImage image;  // every band × gain, same sourceMax and valid mask (shares nothing)
  double statistic = 0;      // s of the input frame
  double gain = 1;           // g applied (1 when normalisation is off or s = 0)
  // CV_8UC1, 255 where the pixel is spectrally undecided (rule above); empty when no pixel is.
  cv::Mat undecided;
};

// The normalised frame for the stages after step 1 (p.exposureNormalise off: gain 1, a copy that
// shares the planes). `rgbOnly` picks the clipping rule of the RGB-only mode.
ExposureNormalised normaliseExposure(const MultispectralImage& image, const SpreadingParams& p, bool rgbOnly);

}  // namespace sylva::vegetation
