// A learned linear colour index for the RGB-only mode of the spreading detector (issue 11).
//
// Why: the published RGB indices are fixed directions in chromaticity space (ExG = 3g − 1, ExGR =
// 4g − 1.4r − 1). A camera with a colour cast, pale or clipped leaves and dark, noisy soil (weedNet)
// needs another direction, and brightness carries information the chromaticities drop. So:
//   L(x) = wR · r + wG · g + wV · ln(S / S_med) − bias,   S = R + G + B, r = R / S, g = G / S,
// S_med the frame's median S (so L does not change under a global gain: r, g are ratios and
// S / S_med is too). Pixels with S = 0 are NaN. L >= 0 is the learned plant side.
// The weights are Fisher's linear discriminant of (r, g, ln(S / S_med)) between truth-plant and
// background pixels (pooled within-class covariance), and bias puts 0 halfway between the two
// class means' projections; learnColourIndex() computes them from a training set, and
// `sylva train spreading --learn index,...` writes them into the parameter file.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/core/labelled_image.hpp"

namespace sylva::vegetation {

struct SpreadingParams;

struct ColourIndexWeights {
  double r = 0, g = 0, brightness = 0, bias = 0;
  static const ParamTable<ColourIndexWeights>& table();  // core/param_table.hpp (finite numbers)
};

// L of the image (needs red, green, blue; CV_32FC1, NaN where S <= 0 or invalid).
cv::Mat colourIndex(const MultispectralImage& image, const ColourIndexWeights& w);

struct ColourIndexLearningResult {
  ColourIndexWeights weights;
  std::size_t plantSamples = 0, backgroundSamples = 0;  // every stride-th pixel in x and y
};
// Fisher LDA over every `stride`-th pixel (in x and y) of the samples' images (samples in order,
// loaded one at a time). Throws sylva::Error("dataset", ...) without samples, without truth, or
// when a class has no sample, and Error(sample id, ...) for an image without red, green and blue
// or a truth mask that is not CV_8UC1 of the image's size.
ColourIndexLearningResult learnColourIndex(const LabelledImages& samples, int stride = 3);

}  // namespace sylva::vegetation
