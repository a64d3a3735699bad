#include "sylva/passability/accumulated_background.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include <algorithm>
#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva::passability {
namespace {

cv::Mat greyUnit(const cv::Mat& frame) {
  cv::Mat grey = frame, out;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(out, CV_32F, 1.0 / 255);
  return out;
}

void checkFrames(const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>& valid, cv::Size size, int type,
                 const char* what) {
  for (const cv::Mat& f : frames) {
    if (f.size() != size) throw Error("background", std::string(what) + " frames differ in size");
    if (f.type() != type) throw Error("background", std::string(what) + " frames differ in type");
  }
  if (!valid.empty() && valid.size() != frames.size())
    throw Error("background", std::string("one validity mask per ") + what + " frame expected");
}

// Foreground masks (CV_8U 0/255) of the frames after the blow by Mean & Threshold.
std::vector<cv::Mat> meanThresholdForeground(const std::vector<cv::Mat>& before, const std::vector<cv::Mat>& after,
                                             const BackgroundParams& p) {
  const cv::Size size = before.front().size();
  cv::Mat sum = cv::Mat::zeros(size, CV_64F), sumSq = cv::Mat::zeros(size, CV_64F);
  for (const cv::Mat& f : before) {
    cv::Mat g;
    greyUnit(f).convertTo(g, CV_64F);
    sum += g;
    sumSq += g.mul(g);
  }
  const double m = static_cast<double>(before.size());
  cv::Mat mean = sum / m, var = sumSq / m - mean.mul(mean), sd;
  cv::max(var, 0.0, var);
  cv::sqrt(var, sd);
  cv::max(sd, p.minStd, sd);
  cv::Mat meanF, limit;
  mean.convertTo(meanF, CV_32F);
  sd.convertTo(limit, CV_32F, p.meanThreshold);
  std::vector<cv::Mat> out;
  for (const cv::Mat& f : after) {
    cv::Mat dev;
    cv::absdiff(greyUnit(f), meanF, dev);
    out.push_back(dev > limit);
  }
  return out;
}

std::vector<cv::Mat> mog2Foreground(const std::vector<cv::Mat>& before, const std::vector<cv::Mat>& after,
                                    const BackgroundParams& p) {
  auto mog = cv::createBackgroundSubtractorMOG2(static_cast<int>(before.size()), p.mog2VarThreshold, false);
  cv::Mat fg;
  for (const cv::Mat& f : before) mog->apply(f, fg, -1);
  std::vector<cv::Mat> out;
  for (const cv::Mat& f : after) {
    mog->apply(f, fg, 0.0);
    out.push_back(fg > 127);
  }
  return out;
}

}  // namespace

const ParamTable<BackgroundParams>& BackgroundParams::table() {
  using P = BackgroundParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .choice("method", &P::method, {{"mog2", BackgroundMethod::Mog2}, {"mean", BackgroundMethod::MeanThreshold}},
                  "background model: Mixture of Gaussians (MOG2) or Mean & Threshold")
          .real("meanThreshold", &P::meanThreshold, Bounds::above(0), "Mean & Threshold: foreground beyond this many std")
          .real("minStd", &P::minStd, Bounds::above(0), "Mean & Threshold: floor of the std (grey in [0, 1])")
          .real("mog2VarThreshold", &P::mog2VarThreshold, Bounds::above(0), "MOG2: squared Mahalanobis threshold")
          .real("minVoteShare", &P::minVoteShare, {0.0, 1.0, true, false},
                "MAF: foreground in at least this share of the frames after the blow");
  return t;
}

void BackgroundParams::validate() const { table().validate(*this, "background"); }

AccumulatedForeground accumulateForeground(const std::vector<cv::Mat>& before, const std::vector<cv::Mat>& after,
                                           const BackgroundParams& params, const std::vector<cv::Mat>& validBefore,
                                           const std::vector<cv::Mat>& validAfter) {
  params.validate();
  if (before.size() < 2) throw Error("background", "needs at least 2 frames before the blow");
  if (after.empty()) throw Error("background", "needs at least 1 frame after the blow");
  const cv::Size size = before.front().size();
  const int type = before.front().type();
  if (type != CV_8UC3 && type != CV_8UC1) throw Error("background", "frames must be 8-bit BGR or grey");
  checkFrames(before, validBefore, size, type, "before");
  checkFrames(after, validAfter, size, type, "after");

  AccumulatedForeground out;
  out.valid = cv::Mat(size, CV_8UC1, cv::Scalar(255));
  for (const auto* masks : {&validBefore, &validAfter})
    for (const cv::Mat& v : *masks) out.valid &= (v != 0);

  const std::vector<cv::Mat> fg = params.method == BackgroundMethod::Mog2 ? mog2Foreground(before, after, params)
                                                                          : meanThresholdForeground(before, after, params);
  out.votes = cv::Mat::zeros(size, CV_16UC1);
  for (const cv::Mat& f : fg) {
    const cv::Mat counted = f & out.valid;
    out.foregroundPerFrame.push_back(cv::countNonZero(counted));
    cv::add(out.votes, cv::Scalar(1), out.votes, counted, CV_16U);
  }
  const int needed = std::max(1, static_cast<int>(std::ceil(params.minVoteShare * static_cast<double>(after.size()) - 1e-9)));
  out.maf = out.votes >= needed;
  cv::medianBlur(out.maf, out.maf, 3);
  out.maf &= out.valid;
  return out;
}

}  // namespace sylva::passability
