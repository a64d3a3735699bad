// OpenCV block matchers and the WLS baseline (contract in the header).
#include "sylva/depth/stereo_matching.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/disparity_filter.hpp>

#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"

namespace sylva::depth {
namespace {

void checkStereoView(const cv::Mat& image, const char* subject) {
  if (image.empty()) throw Error(subject, "empty image");
  const int d = image.depth();
  if ((d != CV_8U && d != CV_16U && d != CV_32F) || (image.channels() != 1 && image.channels() != 3))
    throw Error(subject, "expected an 8-bit, 16-bit or float image with 1 or 3 channels");
}

cv::Mat stereoTo8Bit(const cv::Mat& image) {
  if (image.depth() == CV_8U) return image;
  cv::Mat out;
  if (image.depth() == CV_16U) {
    image.convertTo(out, CV_8U, 1.0 / 257.0);
    return out;
  }
  double lo = 0, hi = 0;
  cv::minMaxLoc(image.reshape(1), &lo, &hi);
  image.convertTo(out, CV_8U, hi > 1.0 ? 1.0 : 255.0);  // saturate_cast clamps to [0, 255]
  return out;
}

// OpenCV's CV_16S fixed-point disparity (x 16) to float pixels, NaN where invalid.
cv::Mat fromFixedPoint(const cv::Mat& fixed, int minDisparity) {
  cv::Mat out(fixed.size(), CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int invalidBelow = (minDisparity - 1) * 16;
  for (int y = 0; y < fixed.rows; ++y) {
    const short* in = fixed.ptr<short>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < fixed.cols; ++x) o[x] = (in[x] <= invalidBelow || in[x] <= 0) ? nan : in[x] / 16.0f;
  }
  return out;
}

cv::Ptr<cv::StereoMatcher> makeStereoMatcher(const StereoMatchParams& p) {
  const int b = p.effectiveBlockSize();
  if (p.matcher == MatcherKind::Bm) {
    auto bm = cv::StereoBM::create(p.numDisparities, b);
    bm->setPreFilterCap(31);
    bm->setTextureThreshold(10);
    bm->setUniquenessRatio(15);
    bm->setSpeckleWindowSize(100);
    bm->setSpeckleRange(2);
    bm->setDisp12MaxDiff(1);
    return bm;
  }
  return cv::StereoSGBM::create(0, p.numDisparities, b, 8 * 3 * b * b, 32 * 3 * b * b, 1, 63, 10, 100, 2,
                                cv::StereoSGBM::MODE_SGBM);
}

}  // namespace

const char* matcherName(MatcherKind kind) { return kind == MatcherKind::Bm ? "bm" : "sgbm"; }

const ParamTable<StereoMatchParams>& StereoMatchParams::table() {
  using P = StereoMatchParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .choice("matcher", &P::matcher, {{"bm", MatcherKind::Bm}, {"sgbm", MatcherKind::Sgbm}},
                  "OpenCV StereoBM or StereoSGBM")
          .integer("numDisparities", &P::numDisparities, Bounds::between(16, 1024),
                   "disparity search range, pixels (a multiple of 16)")
          .integer("blockSize", &P::blockSize, Bounds::between(0, 255), "matching window (odd; 0 = BM 15, SGBM 5)")
          .flag("wls", &P::wls, "post-filter with ximgproc::DisparityWLSFilter")
          .real("wlsLambda", &P::wlsLambda, Bounds::above(0), "WLS smoothness weight")
          .real("wlsSigmaColor", &P::wlsSigmaColor, Bounds::above(0), "WLS colour sensitivity")
          .rule("numDisparities", [](const P& p) { return p.numDisparities % 16 == 0; }, "must be a multiple of 16")
          .rule("blockSize", [](const P& p) { return p.blockSize == 0 || p.blockSize % 2 == 1; }, "must be odd (or 0)")
          .rule("blockSize",
                [](const P& p) { return p.matcher != MatcherKind::Bm || p.blockSize == 0 || p.blockSize >= 5; },
                "StereoBM needs a block of at least 5");
  return t;
}

void StereoMatchParams::validate() const { table().validate(*this, "stereo"); }

cv::Mat toMatchingGrey(const cv::Mat& image) {
  checkStereoView(image, "image");
  const cv::Mat eight = stereoTo8Bit(image);
  if (eight.channels() == 1) return eight;
  cv::Mat grey;
  cv::cvtColor(eight, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

cv::Mat toGuideColour(const cv::Mat& image) {
  checkStereoView(image, "image");
  const cv::Mat eight = stereoTo8Bit(image);
  if (eight.channels() == 3) return eight;
  cv::Mat colour;
  cv::cvtColor(eight, colour, cv::COLOR_GRAY2BGR);
  return colour;
}

StereoMatch matchStereo(const cv::Mat& left, const cv::Mat& right, const StereoMatchParams& params) {
  params.validate();
  checkStereoView(left, "left");
  checkStereoView(right, "right");
  if (left.size() != right.size())
    throw Error("right", "size " + std::to_string(right.cols) + "x" + std::to_string(right.rows) +
                             " differs from the left view's " + std::to_string(left.cols) + "x" +
                             std::to_string(left.rows));
  StereoMatch m;
  const cv::Mat gl = toMatchingGrey(left), gr = toMatchingGrey(right);
  cv::Ptr<cv::StereoMatcher> matcher = makeStereoMatcher(params);
  cv::Mat fixedLeft;
  {
    ScopedStage t(&m.timings, "matcher");
    matcher->compute(gl, gr, fixedLeft);
  }
  if (!params.wls) {
    m.disparity = fromFixedPoint(fixedLeft, 0);
    return m;
  }
  ScopedStage t(&m.timings, "wls");
  auto wls = cv::ximgproc::createDisparityWLSFilter(matcher);
  cv::Ptr<cv::StereoMatcher> rightMatcher = cv::ximgproc::createRightMatcher(matcher);
  cv::Mat fixedRight, filtered;
  rightMatcher->compute(gr, gl, fixedRight);
  wls->setLambda(params.wlsLambda);
  wls->setSigmaColor(params.wlsSigmaColor);
  wls->filter(fixedLeft, toGuideColour(left), filtered, fixedRight);
  m.disparity = fromFixedPoint(filtered, 0);
  return m;
}

}  // namespace sylva::depth
