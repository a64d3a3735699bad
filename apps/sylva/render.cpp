#include "render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "sylva/core/error.hpp"

namespace sylva::cli {
namespace {

cv::Mat to8Bit(const MultispectralImage& image, Band band) {
  cv::Mat out;
  image.band(band).convertTo(out, CV_8U, 255.0 / image.sourceMax());
  return out;
}

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Text in white on the strip; skipped when it would not fit.
void putLabel(cv::Mat& strip, const std::string& text, cv::Point at, double scale) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  if (at.x < 0 || at.x + size.width > strip.cols || size.height + 2 > strip.rows) return;
  cv::putText(strip, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar::all(255), 1, cv::LINE_AA);
}

double textScale(int width) { return std::clamp(width / 1400.0, 0.3, 0.8); }

}  // namespace

cv::Mat displayImage(const MultispectralImage& image) {
  std::vector<cv::Mat> bgr;
  if (image.hasRgb()) {
    bgr = {to8Bit(image, Band::Blue), to8Bit(image, Band::Green), to8Bit(image, Band::Red)};
  } else if (image.has(Band::Nir) && image.has(Band::Red)) {
    // Colour-infrared convention: vegetation (high NIR) shows red.
    const cv::Mat red = to8Bit(image, Band::Red);
    bgr = {image.has(Band::Green) ? to8Bit(image, Band::Green) : red, red, to8Bit(image, Band::Nir)};
  } else {
    const std::vector<Band> bands = image.bands();
    if (bands.empty()) throw Error("image", "has no bands to display");
    const cv::Mat grey = to8Bit(image, bands.front());
    bgr = {grey, grey, grey};
  }
  cv::Mat out;
  cv::merge(bgr, out);
  return out;
}

cv::Mat vegetationOverlay(const MultispectralImage& image, const cv::Mat& mask) {
  cv::Mat out = displayImage(image);
  CV_Assert(mask.type() == CV_8UC1 && mask.size() == out.size());
  for (int y = 0; y < out.rows; ++y) {
    cv::Vec3b* px = out.ptr<cv::Vec3b>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (!m[x]) continue;
      // 40 % image, 60 % pure green: texture stays visible under the tint.
      px[x][0] = static_cast<std::uint8_t>(px[x][0] * 2 / 5);
      px[x][1] = static_cast<std::uint8_t>(px[x][1] * 2 / 5 + 153);
      px[x][2] = static_cast<std::uint8_t>(px[x][2] * 2 / 5);
    }
  }
  return out;
}

cv::Mat colourMap(const cv::Mat& score, double lo, double hi) {
  CV_Assert(score.type() == CV_32FC1);
  if (!(hi > lo)) hi = lo + 1.0;
  const double scale = 255.0 / (hi - lo);
  cv::Mat grey(score.size(), CV_8UC1), nan(score.size(), CV_8UC1);
  for (int y = 0; y < score.rows; ++y) {
    const float* s = score.ptr<float>(y);
    std::uint8_t* g = grey.ptr<std::uint8_t>(y);
    std::uint8_t* n = nan.ptr<std::uint8_t>(y);
    for (int x = 0; x < score.cols; ++x) {
      const bool finite = std::isfinite(s[x]);
      n[x] = finite ? 0 : 255;
      g[x] = finite ? cv::saturate_cast<std::uint8_t>((s[x] - lo) * scale) : 0;
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_VIRIDIS);
  colour.setTo(cv::Scalar::all(0), nan);
  return colour;
}

namespace {

std::vector<float> finiteValues(const cv::Mat& m) {
  std::vector<float> values;
  values.reserve(m.total());
  for (int y = 0; y < m.rows; ++y) {
    const float* s = m.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x)
      if (std::isfinite(s[x])) values.push_back(s[x]);
  }
  return values;
}

double quantileOf(std::vector<float>& values, double q) {
  auto it = values.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), it, values.end());
  return static_cast<double>(*it);
}

}  // namespace

double finitePercentile(const cv::Mat& m, double fraction) {
  std::vector<float> values = finiteValues(m);
  return values.empty() ? 0.0 : quantileOf(values, fraction);
}

std::pair<double, double> displayRange(const cv::Mat& score) {
  std::vector<float> values = finiteValues(score);
  if (values.empty()) return {0.0, 1.0};
  return {quantileOf(values, 0.01), quantileOf(values, 0.99)};
}

int colourBarHeight(int width) { return std::clamp(width / 16, 8, 48); }

cv::Mat withColourBar(const cv::Mat& picture, double lo, double hi, const std::string& label) {
  CV_Assert(picture.type() == CV_8UC3);
  const int h = colourBarHeight(picture.cols);
  cv::Mat ramp(1, picture.cols, CV_8UC1);
  for (int x = 0; x < picture.cols; ++x)
    ramp.at<std::uint8_t>(0, x) = cv::saturate_cast<std::uint8_t>(255.0 * x / std::max(1, picture.cols - 1));
  cv::Mat rampColour;
  cv::applyColorMap(ramp, rampColour, cv::COLORMAP_VIRIDIS);
  cv::Mat bar;
  cv::repeat(rampColour, h, 1, bar);
  const double s = textScale(picture.cols);
  const int baseline = h - std::max(2, h / 4);
  putLabel(bar, shortNumber(lo), {2, baseline}, s);
  int base = 0;
  const std::string hiText = shortNumber(hi);
  const int hiWidth = cv::getTextSize(hiText, cv::FONT_HERSHEY_SIMPLEX, s, 1, &base).width;
  putLabel(bar, hiText, {picture.cols - hiWidth - 2, baseline}, s);
  const int labelWidth = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, s, 1, &base).width;
  putLabel(bar, label, {(picture.cols - labelWidth) / 2, baseline}, s);
  cv::Mat out;
  cv::vconcat(picture, bar, out);
  return out;
}

cv::Mat withLegend(const cv::Mat& picture, const std::vector<std::string>& names,
                   const std::vector<cv::Vec3b>& coloursBgr) {
  CV_Assert(picture.type() == CV_8UC3 && names.size() == coloursBgr.size());
  const int h = colourBarHeight(picture.cols);
  cv::Mat strip(h, picture.cols, CV_8UC3, cv::Scalar::all(32));
  const int cell = names.empty() ? picture.cols : std::max(1, picture.cols / static_cast<int>(names.size()));
  const double s = textScale(picture.cols);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const int x0 = static_cast<int>(k) * cell;
    const int sw = std::min(h - 4, std::max(1, cell / 4));
    cv::rectangle(strip, cv::Rect(x0 + 2, 2, sw, h - 4), cv::Scalar(coloursBgr[k][0], coloursBgr[k][1], coloursBgr[k][2]),
                  cv::FILLED);
    putLabel(strip, names[k], {x0 + sw + 5, h - std::max(2, h / 4)}, s);
  }
  cv::Mat out;
  cv::vconcat(picture, strip, out);
  return out;
}

double linearToSrgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

cv::Mat srgbDisplay(const cv::Mat& linear) {
  CV_Assert(linear.depth() == CV_8U || linear.depth() == CV_16U);
  const int levels = linear.depth() == CV_8U ? 256 : 65536;
  std::vector<std::uint8_t> lut(static_cast<std::size_t>(levels));
  for (int i = 0; i < levels; ++i)
    lut[static_cast<std::size_t>(i)] =
        cv::saturate_cast<std::uint8_t>(255.0 * linearToSrgb(static_cast<double>(i) / (levels - 1)) + 0.5);
  cv::Mat out(linear.size(), CV_MAKETYPE(CV_8U, linear.channels()));
  const int n = linear.cols * linear.channels();
  for (int y = 0; y < linear.rows; ++y) {
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    if (linear.depth() == CV_8U) {
      const std::uint8_t* p = linear.ptr<std::uint8_t>(y);
      for (int x = 0; x < n; ++x) o[x] = lut[p[x]];
    } else {
      const std::uint16_t* p = linear.ptr<std::uint16_t>(y);
      for (int x = 0; x < n; ++x) o[x] = lut[p[x]];
    }
  }
  return out;
}

}  // namespace sylva::cli
