#include "sylva/passability/passability_estimator.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"

namespace sylva::passability {
namespace {

constexpr float kNoResistance = std::numeric_limits<float>::quiet_NaN();

cv::Mat greyU8(const cv::Mat& frame) {
  if (frame.channels() == 1) return frame;
  cv::Mat g;
  cv::cvtColor(frame, g, cv::COLOR_BGR2GRAY);
  return g;
}

// Mean |flow| over consecutive pairs of `frames` (grey 8-bit), in full-resolution pixels per frame.
cv::Mat meanFlowMagnitude(const std::vector<cv::Mat>& frames, FlowMethod method, double scale) {
  const cv::Size full = frames.front().size();
  std::vector<cv::Mat> small;
  for (const cv::Mat& f : frames) {
    cv::Mat s = f;
    if (scale != 1.0) cv::resize(f, s, cv::Size(), scale, scale, cv::INTER_AREA);
    small.push_back(s);
  }
  cv::Mat sum = cv::Mat::zeros(small.front().size(), CV_32F);
  cv::Ptr<cv::DISOpticalFlow> dis;
  if (method == FlowMethod::Dis) dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST);
  for (std::size_t k = 1; k < small.size(); ++k) {
    cv::Mat flow;
    if (method == FlowMethod::Dis) dis->calc(small[k - 1], small[k], flow);
    else cv::calcOpticalFlowFarneback(small[k - 1], small[k], flow, 0.5, 3, 15, 3, 5, 1.2, 0);
    cv::Mat parts[2], mag;
    cv::split(flow, parts);
    cv::magnitude(parts[0], parts[1], mag);
    sum += mag;
  }
  cv::Mat mean = sum / static_cast<double>(std::max<std::size_t>(1, small.size() - 1)) / scale;
  if (scale != 1.0) cv::resize(mean, mean, full, 0, 0, cv::INTER_LINEAR);
  return mean;
}

}  // namespace

const ParamTable<PassabilityParams>& PassabilityParams::table() {
  using P = PassabilityParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .nested("compensation", &P::compensation, CompensationParams::table())
          .nested("background", &P::background, BackgroundParams::table())
          .choice("flow", &P::flow, {{"farneback", FlowMethod::Farneback}, {"dis", FlowMethod::Dis}},
                  "dense optical flow: Farnebäck (§7.4) or DIS (fast path)")
          .real("flowScale", &P::flowScale, {0.0, 1.0, true, false}, "flow on frames resized by this factor")
          .flag("jetNormalise", &P::jetNormalise, "divide the mobility by the jet strength (with a jet map)")
          .real("minJet", &P::minJet, {0.0, 1.0, true, false}, "jet strength below this: outside the jet, not scored")
          .real("mobilityScale", &P::mobilityScale, Bounds::above(0), "normalised mobility of resistance 0.5 (px/frame)")
          .real("minMovingShare", &P::minMovingShare, Bounds::between(0, 1),
                "a superpixel with fewer MPDV pixels (share of its vegetation) resists fully")
          .real("passableResistance", &P::passableResistance, Bounds::between(0, 1),
                "superpixel resistance at most this: passable")
          .real("lowHeightM", &P::lowHeightM, Bounds::atLeast(0), "§7.5: vegetation at most this high is passable (m)")
          .nested("superpixels", &P::superpixels, segmentation::ImageParams::table());
  return t;
}

void PassabilityParams::validate() const { table().validate(*this, "passability"); }

PassabilityEstimator::PassabilityEstimator(PassabilityParams params) : params_(std::move(params)) { params_.validate(); }

PassabilityResult PassabilityEstimator::estimate(const BlowSequence& seq) const {
  const int total = static_cast<int>(seq.frames.size());
  const int m = seq.before, n = total - seq.before;
  if (m < 2) throw Error("frames", "needs at least 2 frames before the blow (M = " + std::to_string(m) + ")");
  if (n < 1) throw Error("frames", "needs at least 1 frame after the blow (N = " + std::to_string(n) + ")");
  const cv::Size size = seq.frames.front().size();
  for (int k = 0; k < total; ++k) {
    const cv::Mat& f = seq.frames[static_cast<std::size_t>(k)];
    if (f.size() != size)
      throw Error("frames", "frame " + std::to_string(k) + " is " + std::to_string(f.cols) + "x" + std::to_string(f.rows) +
                                ", frame 0 is " + std::to_string(size.width) + "x" + std::to_string(size.height));
    if (f.depth() != CV_8U || (f.channels() != 1 && f.channels() != 3))
      throw Error("frames", "frame " + std::to_string(k) + " is not 8-bit grey or BGR");
  }
  const auto checkMap = [&](const cv::Mat& map, const char* name, int type) {
    if (map.empty()) return;
    if (map.size() != size || map.type() != type) throw Error("frames", std::string(name) + " map has the wrong size or type");
  };
  if (seq.vegetation.empty()) throw Error("frames", "no vegetation mask (MDV)");
  checkMap(seq.vegetation, "vegetation", CV_8UC1);
  checkMap(seq.jet, "jet", CV_32FC1);
  checkMap(seq.height, "height", CV_32FC1);

  PassabilityResult out;
  for (const char* s : kPassabilityStages) out.timings.declare(s);
  const cv::Mat mdv = seq.vegetation != 0;

  std::vector<cv::Mat> registered, valid;
  {
    ScopedStage stage(&out.timings, "compensation");
    std::vector<cv::Mat> grey(seq.frames.size());
    cv::parallel_for_(cv::Range(0, total), [&](const cv::Range& r) {
      for (int k = r.start; k < r.end; ++k)
        grey[static_cast<std::size_t>(k)] = toGreyFloat(seq.frames[static_cast<std::size_t>(k)]);
    });
    out.motion = compensateSequence(grey, mdv, params_.compensation, seq.imu);
    registered = registerFrames(seq.frames, out.motion, &valid);
  }
  {
    ScopedStage stage(&out.timings, "background");
    const auto mid = static_cast<std::ptrdiff_t>(m);
    out.background = accumulateForeground({registered.begin(), registered.begin() + mid},
                                          {registered.begin() + mid, registered.end()}, params_.background,
                                          {valid.begin(), valid.begin() + mid}, {valid.begin() + mid, valid.end()});
    out.mpdv = out.background.maf & mdv;
  }
  {
    ScopedStage stage(&out.timings, "flow");
    std::vector<cv::Mat> grey;
    for (int k = m - 1; k < total; ++k) grey.push_back(greyU8(registered[static_cast<std::size_t>(k)]));
    out.flowMagnitude = meanFlowMagnitude(grey, params_.flow, params_.flowScale);
  }
  ScopedStage stage(&out.timings, "resistance");
  const bool useJet = !seq.jet.empty();
  out.scored = useJet ? cv::Mat(seq.jet >= params_.minJet) : cv::Mat(size, CV_8UC1, cv::Scalar(255));
  out.resistance = cv::Mat(size, CV_32FC1, cv::Scalar(kNoResistance));
  for (int y = 0; y < size.height; ++y) {
    const std::uint8_t* veg = mdv.ptr<std::uint8_t>(y);
    const std::uint8_t* moving = out.mpdv.ptr<std::uint8_t>(y);
    const float* mob = out.flowMagnitude.ptr<float>(y);
    const float* g = useJet ? seq.jet.ptr<float>(y) : nullptr;
    float* r = out.resistance.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      if (!veg[x]) continue;
      if (!moving[x]) {
        r[x] = 1.0f;
        continue;
      }
      double nm = mob[x];
      if (useJet && params_.jetNormalise) nm /= std::max(static_cast<double>(g[x]), params_.minJet);
      r[x] = static_cast<float>(1.0 / (1.0 + nm / params_.mobilityScale));
    }
  }
  out.superpixels = segmentation::segmentImage(seq.frames.front(), params_.superpixels);
  // Per superpixel: the median resistance of its moving (MPDV) pixels when they are at least
  // minMovingShare of its vegetation pixels, else 1 (too little of it moved to be dynamic).
  const std::size_t regions = static_cast<std::size_t>(std::max(0, out.superpixels.count));
  std::vector<std::vector<float>> moving(regions);
  std::vector<int> vegetationPixels(regions, 0);
  for (int y = 0; y < size.height; ++y) {
    const int* lab = out.superpixels.labels.ptr<int>(y);
    const float* r = out.resistance.ptr<float>(y);
    const std::uint8_t* dyn = out.mpdv.ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      if (lab[x] < 0 || !std::isfinite(r[x])) continue;
      const auto i = static_cast<std::size_t>(lab[x]);
      ++vegetationPixels[i];
      if (dyn[x]) moving[i].push_back(r[x]);
    }
  }
  std::vector<float> regionMedian(regions, kNoResistance);
  for (std::size_t i = 0; i < regions; ++i) {
    auto& v = moving[i];
    if (vegetationPixels[i] == 0) continue;
    if (static_cast<double>(v.size()) < params_.minMovingShare * vegetationPixels[i] || v.empty()) {
      regionMedian[i] = 1.0f;
      continue;
    }
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    regionMedian[i] = *mid;
  }
  out.superpixelResistance = cv::Mat(size, CV_32FC1, cv::Scalar(kNoResistance));
  out.classes = cv::Mat(size, CV_8UC1, cv::Scalar(static_cast<int>(PassClass::NotVegetation)));
  for (int y = 0; y < size.height; ++y) {
    const int* lab = out.superpixels.labels.ptr<int>(y);
    const float* r = out.resistance.ptr<float>(y);
    const float* h = seq.height.empty() ? nullptr : seq.height.ptr<float>(y);
    float* sr = out.superpixelResistance.ptr<float>(y);
    std::uint8_t* c = out.classes.ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      if (!std::isfinite(r[x])) continue;
      const float region = lab[x] >= 0 ? regionMedian[static_cast<std::size_t>(lab[x])] : r[x];
      sr[x] = region;
      const bool low = h && std::isfinite(h[x]) && h[x] <= params_.lowHeightM;
      c[x] = static_cast<std::uint8_t>(low || region <= params_.passableResistance ? PassClass::Passable
                                                                                    : PassClass::NonPassable);
    }
  }
  return out;
}

}  // namespace sylva::passability
