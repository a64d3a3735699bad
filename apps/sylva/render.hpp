// Pictures for people: display images, overlays, colour-mapped float maps with a colour bar, and
// class pictures with a legend. Every function returns 8-bit BGR (OpenCV order).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "sylva/core/multispectral_image.hpp"

namespace sylva::cli {

// 8-bit BGR view of an image: RGB when it has red, green and blue; else false colour
// (R <- NIR, G <- red, B <- green or red); else the single band in grey.
cv::Mat displayImage(const MultispectralImage& image);
// displayImage with mask pixels (non-zero) tinted green.
cv::Mat vegetationOverlay(const MultispectralImage& image, const cv::Mat& mask);
// Colour-mapped (viridis) view of a float map over [lo, hi]; NaN pixels black.
cv::Mat colourMap(const cv::Mat& score, double lo, double hi);
// Display range for an index map: the 1st..99th percentile of its finite values (a fixed [-1, 1]
// leaves real scenes, whose NDVI spans ~[-0.1, 0.7], as a flat wash of one colour).
std::pair<double, double> displayRange(const cv::Mat& score);
// The value below which `fraction` of the finite values of a float map lie (0 when none is).
double finitePercentile(const cv::Mat& m, double fraction);

// `picture` (a colourMap view over [lo, hi]) with a colour bar appended below it: the viridis
// ramp from lo (left) to hi (right), labelled with both ends and `label` where the width allows.
// The picture keeps its pixels; the result is taller by colourBarHeight(picture.cols).
cv::Mat withColourBar(const cv::Mat& picture, double lo, double hi, const std::string& label);
int colourBarHeight(int width);

// `picture` with a legend strip appended below: one swatch + name per class, in order.
cv::Mat withLegend(const cv::Mat& picture, const std::vector<std::string>& names,
                   const std::vector<cv::Vec3b>& coloursBgr);

// Linear [0, 1] -> sRGB-encoded [0, 1] (IEC 61966-2-1), for display images of linear renders.
double linearToSrgb(double v);
// 8/16-bit linear BGR picture -> 8-bit sRGB-encoded BGR picture.
cv::Mat srgbDisplay(const cv::Mat& linear);

}  // namespace sylva::cli
