// RGB-SIFT and opponent-SIFT descriptors at given or dense keypoints: cv::SIFT on each of the
// three 8-bit channels, concatenated. Contract: include/sylva/features/visual_words.hpp.
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <string>

#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/features/visual_words.hpp"

namespace sylva::features {

std::string_view colourSiftName(ColourSiftKind kind) noexcept {
  return kind == ColourSiftKind::Rgb ? "rgb-sift" : "opponent-sift";
}

ColourSiftKind parseColourSiftKind(std::string_view name, const std::string& subject) {
  if (equalsIgnoreCase(name, "rgb-sift")) return ColourSiftKind::Rgb;
  if (equalsIgnoreCase(name, "opponent-sift")) return ColourSiftKind::Opponent;
  throw Error(subject, "unknown descriptor \"" + std::string(name) + "\" (rgb-sift, opponent-sift)");
}

const ParamTable<DenseSiftParams>& DenseSiftParams::table() {
  using P = DenseSiftParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .integer("step", &P::step, Bounds::between(1, 4096), "dense keypoint grid step (pixels)")
          .real("patchSize", &P::patchSize, Bounds::between(6, 1024),
                "side of the descriptor's 4 x 4-cell support (pixels); SIFT scale sigma = patchSize/12");
  return t;
}

void DenseSiftParams::validate() const { table().validate(*this, "sift"); }

std::vector<cv::Point2f> denseSiftGrid(cv::Size size, const DenseSiftParams& params) {
  params.validate();
  std::vector<cv::Point2f> points;
  const int first = params.step / 2;
  for (int y = first; y < size.height; y += params.step)
    for (int x = first; x < size.width; x += params.step) points.emplace_back(static_cast<float>(x), static_cast<float>(y));
  return points;
}

namespace {

// gain · plane + offset (plane may hold NaN), rounded and saturated to CV_8U; NaN → 0.
cv::Mat colourSiftEightBit(const cv::Mat& plane, double gain, double offset) {
  cv::Mat scaled;
  plane.convertTo(scaled, CV_32F, gain, offset);
  cv::patchNaNs(scaled, 0.0);
  cv::Mat out;
  scaled.convertTo(out, CV_8U);
  return out;
}

}  // namespace

std::vector<cv::Mat> colourSiftChannels(const MultispectralImage& image, ColourSiftKind kind) {
  for (const Band band : {Band::Red, Band::Green, Band::Blue})
    if (!image.has(band)) throw Error(std::string(bandName(band)), "band is absent (colour SIFT needs red, green and blue)");
  const cv::Mat r = image.normalised(Band::Red), g = image.normalised(Band::Green), b = image.normalised(Band::Blue);
  if (kind == ColourSiftKind::Rgb)
    return {colourSiftEightBit(r, 255.0, 0.0), colourSiftEightBit(g, 255.0, 0.0), colourSiftEightBit(b, 255.0, 0.0)};
  // Eq. 9.14 without its constant factors (an affine map of a channel does not change its SIFT
  // descriptor), each sent onto [0, 255]: R - G in [-1, 1], R + G - 2B in [-2, 2], R + G + B in [0, 3].
  const cv::Mat o1 = r - g, o2 = r + g - 2.0 * b, o3 = r + g + b;
  return {colourSiftEightBit(o1, 127.5, 127.5), colourSiftEightBit(o2, 63.75, 127.5), colourSiftEightBit(o3, 85.0, 0.0)};
}

ColourSiftDescriptors colourSift(const MultispectralImage& image, ColourSiftKind kind,
                                 const std::vector<cv::Point2f>& points, const DenseSiftParams& params) {
  params.validate();
  const std::vector<cv::Mat> channels = colourSiftChannels(image, kind);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2f& p = points[i];
    if (!(p.x >= 0.0f && p.y >= 0.0f && p.x <= static_cast<float>(image.cols() - 1) && p.y <= static_cast<float>(image.rows() - 1)))
      throw Error("keypoints", "point " + std::to_string(i) + " (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                                   ") is outside the " + std::to_string(image.cols()) + " x " + std::to_string(image.rows()) + " image");
  }
  ColourSiftDescriptors out;
  out.kind = kind;
  out.points = points;
  out.descriptors = cv::Mat::zeros(static_cast<int>(points.size()), kColourSiftLength, CV_32F);
  if (points.empty()) return out;

  // Upright keypoints of size 2σ = patchSize/6 at octave 0, layer 0 (the packed octave field 0):
  // cv::SIFT then builds only the first octave and describes each point on its σ = 1.6 layer.
  std::vector<cv::KeyPoint> keypoints;
  keypoints.reserve(points.size());
  for (const cv::Point2f& p : points) keypoints.emplace_back(p, static_cast<float>(params.patchSize / 6.0), 0.0f);
  // nOctaveLayers = 1: the smallest pyramid that still has layer 0 (the others are never used).
  const cv::Ptr<cv::SIFT> sift = cv::SIFT::create(0, 1);
  for (int c = 0; c < 3; ++c) {
    std::vector<cv::KeyPoint> kept = keypoints;
    cv::Mat d;
    sift->compute(channels[static_cast<std::size_t>(c)], kept, d);
    if (d.rows != out.descriptors.rows || d.cols != kSiftLength || d.type() != CV_32F)
      throw Error("colour sift", "cv::SIFT returned " + std::to_string(d.rows) + " x " + std::to_string(d.cols) +
                                     " descriptors for " + std::to_string(points.size()) + " keypoints");
    d.copyTo(out.descriptors.colRange(c * kSiftLength, (c + 1) * kSiftLength));
  }
  return out;
}

ColourSiftDescriptors colourSift(const MultispectralImage& image, ColourSiftKind kind, const DenseSiftParams& params) {
  return colourSift(image, kind, denseSiftGrid(image.size(), params), params);
}

}  // namespace sylva::features
