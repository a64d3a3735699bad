#include "sylva/passability/vibration_compensation.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "sylva/core/error.hpp"

namespace sylva::passability {
namespace {

// Normal equations of one Gauss-Newton step: 3 x 3 upper triangle + right-hand side + counts.
struct LsSums {
  std::array<double, 6> ata{};
  std::array<double, 3> atb{};
  double used = 0, inliers = 0;
};

cv::Mat smoothedLevel(const cv::Mat& image, double sigma) {
  if (sigma <= 0) return image.clone();
  cv::Mat out;
  cv::GaussianBlur(image, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  return out;
}

double robustScale(const cv::Mat& residual, const cv::Mat& use) {
  std::vector<float> values;
  values.reserve(static_cast<std::size_t>(residual.total() / 4 + 1));
  // Every other row and column: the scale needs a sample, not every pixel.
  for (int y = 0; y < residual.rows; y += 2) {
    const float* r = residual.ptr<float>(y);
    const std::uint8_t* u = use.ptr<std::uint8_t>(y);
    for (int x = 0; x < residual.cols; x += 2)
      if (u[x]) values.push_back(std::abs(r[x]));
  }
  if (values.empty()) return 0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return 1.4826 * *mid;
}

}  // namespace

const ParamTable<LsMotionParams>& LsMotionParams::table() {
  using P = LsMotionParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .integer("levels", &P::levels, Bounds::between(1, 8), "pyramid levels (coarse to fine)")
          .integer("iterations", &P::iterations, Bounds::between(1, 100), "Gauss-Newton iterations per coarse level")
          .integer("finestIterations", &P::finestIterations, Bounds::between(1, 100),
                   "Gauss-Newton iterations at full resolution")
          .real("smoothingSigma", &P::smoothingSigma, Bounds::between(0, 10), "Gaussian pre-smoothing per level (px)")
          .real("tukeyC", &P::tukeyC, Bounds::above(0), "Tukey biweight constant (robust scales)")
          .real("convergencePx", &P::convergencePx, Bounds::above(0), "converged when the last update is below this (px)");
  return t;
}

const ParamTable<FeatureMotionParams>& FeatureMotionParams::table() {
  using P = FeatureMotionParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .integer("maxCorners", &P::maxCorners, Bounds::between(8, 100000), "Shi-Tomasi corners of the reference")
          .real("qualityLevel", &P::qualityLevel, {0.0, 1.0, true, false}, "corner quality relative to the best")
          .real("minDistancePx", &P::minDistancePx, Bounds::atLeast(0), "minimum corner spacing (px)")
          .integer("windowPx", &P::windowPx, Bounds::between(5, 101), "Lucas-Kanade window (px)")
          .integer("pyramidLevels", &P::pyramidLevels, Bounds::between(0, 8), "Lucas-Kanade pyramid levels")
          .real("ransacThresholdPx", &P::ransacThresholdPx, Bounds::above(0), "RANSAC inlier distance (px)");
  return t;
}

const ParamTable<CompensationParams>& CompensationParams::table() {
  using P = CompensationParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .choice("method", &P::method,
                  {{"ls", CompensationMethod::LeastSquares}, {"features", CompensationMethod::Features},
                   {"none", CompensationMethod::None}},
                  "vision estimate: eq. 7.5 least squares, feature tracks + RANSAC, or none")
          .nested("leastSquares", &P::leastSquares, LsMotionParams::table())
          .nested("features", &P::features, FeatureMotionParams::table())
          .real("minInlierShare", &P::minInlierShare, Bounds::between(0, 1), "trust test: inlier share at least this")
          .real("maxShiftPx", &P::maxShiftPx, Bounds::above(0), "trust test: |shift| at most this (px)")
          .real("maxRotationDeg", &P::maxRotationDeg, Bounds::above(0), "trust test: |rotation| at most this (deg)")
          .real("imuTolerancePx", &P::imuTolerancePx, Bounds::above(0),
                "trust test: vision vs IMU mean endpoint difference at most this (px)");
  return t;
}

void CompensationParams::validate() const { table().validate(*this, "compensation"); }

cv::Mat toGreyFloat(const cv::Mat& frame) {
  if (frame.empty()) throw Error("frame", "empty image");
  cv::Mat grey = frame;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4) cv::cvtColor(frame, grey, cv::COLOR_BGRA2GRAY);
  else if (frame.channels() != 1) throw Error("frame", "expected 1, 3 or 4 channels");
  double scale = 1.0;
  switch (grey.depth()) {
    case CV_8U: scale = 1.0 / 255; break;
    case CV_16U: scale = 1.0 / 65535; break;
    case CV_32F: case CV_64F: scale = 1.0; break;
    default: throw Error("frame", "unsupported pixel type (8/16-bit or float expected)");
  }
  cv::Mat out;
  grey.convertTo(out, CV_32F, scale);
  return out;
}

LsMotionEstimator::LsMotionEstimator(const cv::Mat& reference, const cv::Mat& exclude, LsMotionParams params)
    : params_(params), size_(reference.size()) {
  LsMotionParams::table().validate(params_, "compensation.leastSquares");
  cv::Mat image = toGreyFloat(reference);
  cv::Mat use(image.size(), CV_8UC1, cv::Scalar(255));
  if (!exclude.empty()) {
    if (exclude.size() != image.size()) throw Error("exclude", "mask size differs from the frame");
    use.setTo(0, exclude != 0);
  }
  double scale = 1;
  for (int l = 0; l < params_.levels; ++l) {
    if (l > 0) {
      if (std::min(image.cols, image.rows) < 48) break;  // a coarser level would hold too few pixels
      cv::Mat down, downUse;
      cv::pyrDown(image, down);
      cv::resize(use, downUse, down.size(), 0, 0, cv::INTER_NEAREST);
      image = down;
      use = downUse;
      scale *= 0.5;
    }
    Level level;
    level.image = smoothedLevel(image, params_.smoothingSigma);
    cv::Sobel(level.image, level.gx, CV_32F, 1, 0, 3, 1.0 / 8, 0, cv::BORDER_REPLICATE);
    cv::Sobel(level.image, level.gy, CV_32F, 0, 1, 3, 1.0 / 8, 0, cv::BORDER_REPLICATE);
    level.use = use.clone();
    level.scale = scale;
    levels_.push_back(std::move(level));
  }
}

MotionEstimate LsMotionEstimator::estimate(const cv::Mat& moved, const RigidImageMotion& initial) const {
  const cv::Mat full = toGreyFloat(moved);
  if (full.size() != size_) throw Error("frame", "size differs from the reference frame");
  std::vector<cv::Mat> pyramid{full};
  for (std::size_t l = 1; l < levels_.size(); ++l) {
    cv::Mat down;
    cv::pyrDown(pyramid.back(), down);
    pyramid.push_back(down);
  }
  MotionEstimate est;
  est.motion = initial;
  for (int l = static_cast<int>(levels_.size()) - 1; l >= 0; --l) {
    const Level& ref = levels_[static_cast<std::size_t>(l)];
    const cv::Mat img = smoothedLevel(pyramid[static_cast<std::size_t>(l)], params_.smoothingSigma);
    const double s = ref.scale;
    const cv::Size sz = ref.image.size();
    const double cx = (sz.width - 1) * 0.5, cy = (sz.height - 1) * 0.5;
    const double maxRadius = std::hypot(cx, cy);
    const int iterations = l == 0 ? params_.finestIterations : params_.iterations;
    for (int it = 0; it < iterations; ++it) {
      RigidImageMotion m{est.motion.dx * s, est.motion.dy * s, est.motion.theta};
      const cv::Mat aligned = alignToReference(img, m);
      cv::Mat residual = aligned - ref.image;
      // Used pixels: the reference's, where p' lies inside the moved frame with a 1 px margin
      // (its bilinear footprint is real data); p' is affine in p, so test it per pixel directly.
      cv::Mat use = ref.use.clone();
      {
        const cv::Mat a = motionMatrix(m, sz);
        const double a00 = a.at<double>(0, 0), a01 = a.at<double>(0, 1), a02 = a.at<double>(0, 2);
        const double a10 = a.at<double>(1, 0), a11 = a.at<double>(1, 1), a12 = a.at<double>(1, 2);
        for (int y = 0; y < sz.height; ++y) {
          std::uint8_t* u = use.ptr<std::uint8_t>(y);
          for (int x = 0; x < sz.width; ++x) {
            const double px = a00 * x + a01 * y + a02, py = a10 * x + a11 * y + a12;
            if (px < 1 || py < 1 || px > sz.width - 2 || py > sz.height - 2) u[x] = 0;
          }
        }
      }
      const double sigma = it == 0 && l == static_cast<int>(levels_.size()) - 1 ? 0 : robustScale(residual, use);
      const double cutoff = params_.tukeyC * std::max(sigma, 1e-4);
      // At full resolution of a large frame every other row and column is plenty (>= 40k samples).
      const int stride = l == 0 && sz.area() >= 160000 ? 2 : 1;
      std::vector<LsSums> rows(static_cast<std::size_t>(sz.height));
      cv::parallel_for_(cv::Range(0, sz.height), [&](const cv::Range& range) {
        for (int y = range.start; y < range.end; ++y) {
          const float* r = residual.ptr<float>(y);
          const float* gx = ref.gx.ptr<float>(y);
          const float* gy = ref.gy.ptr<float>(y);
          const std::uint8_t* u = use.ptr<std::uint8_t>(y);
          LsSums acc;
          const double yc = y - cy;
          if (y % stride) {
            rows[static_cast<std::size_t>(y)] = acc;
            continue;
          }
          for (int x = 0; x < sz.width; x += stride) {
            if (!u[x]) continue;
            double w = 1.0;
            if (sigma > 0) {
              const double q = r[x] / cutoff;
              if (std::abs(q) >= 1) { acc.used += 1; continue; }
              w = (1 - q * q) * (1 - q * q);
            }
            const double xc = x - cx;
            // Jacobian of eq. 7.5 (gradients of the reference: the residual's fixed point is the same).
            const double j0 = gx[x], j1 = gy[x], j2 = gx[x] * yc - gy[x] * xc;
            acc.ata[0] += w * j0 * j0; acc.ata[1] += w * j0 * j1; acc.ata[2] += w * j0 * j2;
            acc.ata[3] += w * j1 * j1; acc.ata[4] += w * j1 * j2; acc.ata[5] += w * j2 * j2;
            acc.atb[0] += w * j0 * r[x]; acc.atb[1] += w * j1 * r[x]; acc.atb[2] += w * j2 * r[x];
            acc.used += 1;
            if (w > 0.5) acc.inliers += 1;
          }
          rows[static_cast<std::size_t>(y)] = acc;
        }
      });
      LsSums total;
      for (const LsSums& r : rows) {
        for (int i = 0; i < 6; ++i) total.ata[static_cast<std::size_t>(i)] += r.ata[static_cast<std::size_t>(i)];
        for (int i = 0; i < 3; ++i) total.atb[static_cast<std::size_t>(i)] += r.atb[static_cast<std::size_t>(i)];
        total.used += r.used;
        total.inliers += r.inliers;
      }
      Eigen::Matrix3d a;
      a << total.ata[0], total.ata[1], total.ata[2], total.ata[1], total.ata[3], total.ata[4], total.ata[2],
          total.ata[4], total.ata[5];
      const Eigen::Vector3d b(total.atb[0], total.atb[1], total.atb[2]);
      const Eigen::Vector3d delta = -a.ldlt().solve(b);
      if (!delta.allFinite() || total.used < 16) {
        est.converged = false;
        return est;
      }
      // Residual r = I_k(p'(p)) - I_ref(p) ~ J (change of the moved frame's motion): step by -J+ r.
      est.motion.dx += delta[0] / s;
      est.motion.dy += delta[1] / s;
      est.motion.theta += delta[2];
      est.inlierShare = total.used > 0 ? total.inliers / total.used : 0;
      est.usedSamples = static_cast<int>(total.used);
      const double stepPx = (std::hypot(delta[0], delta[1]) + std::abs(delta[2]) * maxRadius) / s;
      est.converged = stepPx <= params_.convergencePx;
      if (est.converged && l > 0) break;
    }
  }
  return est;
}

FeatureMotionEstimator::FeatureMotionEstimator(const cv::Mat& reference, const cv::Mat& exclude,
                                               FeatureMotionParams params)
    : params_(params) {
  FeatureMotionParams::table().validate(params_, "compensation.features");
  cv::Mat grey = toGreyFloat(reference);
  grey.convertTo(reference_, CV_8U, 255.0);
  cv::Mat mask;
  if (!exclude.empty()) {
    if (exclude.size() != grey.size()) throw Error("exclude", "mask size differs from the frame");
    mask = exclude == 0;
  }
  cv::goodFeaturesToTrack(reference_, corners_, params_.maxCorners, params_.qualityLevel, params_.minDistancePx, mask);
  if (!corners_.empty())
    cv::cornerSubPix(reference_, corners_, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
}

MotionEstimate FeatureMotionEstimator::estimate(const cv::Mat& moved) const {
  cv::Mat grey = toGreyFloat(moved), next;
  if (grey.size() != reference_.size()) throw Error("frame", "size differs from the reference frame");
  grey.convertTo(next, CV_8U, 255.0);
  MotionEstimate est;
  if (corners_.size() < 3) return est;
  std::vector<cv::Point2f> tracked;
  std::vector<std::uint8_t> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(reference_, next, corners_, tracked, status, err,
                           cv::Size(params_.windowPx, params_.windowPx), params_.pyramidLevels);
  // Forward-backward check: a track that does not come back to its corner is dropped.
  std::vector<cv::Point2f> back;
  std::vector<std::uint8_t> backStatus;
  cv::calcOpticalFlowPyrLK(next, reference_, tracked, back, backStatus, err,
                           cv::Size(params_.windowPx, params_.windowPx), params_.pyramidLevels);
  std::vector<cv::Point2f> from, to;
  for (std::size_t i = 0; i < corners_.size(); ++i)
    if (status[i] && backStatus[i] && cv::norm(back[i] - corners_[i]) <= 0.5 * params_.ransacThresholdPx) {
      from.push_back(corners_[i]);
      to.push_back(tracked[i]);
    }
  if (from.size() < 3) return est;
  std::vector<std::uint8_t> inlier;
  const cv::Mat similarity = cv::estimateAffinePartial2D(from, to, inlier, cv::RANSAC, params_.ransacThresholdPx,
                                                         2000, 0.995, 10);
  if (similarity.empty()) return est;
  std::vector<cv::Point2d> a, b;
  for (std::size_t i = 0; i < from.size(); ++i)
    if (inlier[i]) {
      a.emplace_back(from[i]);
      b.emplace_back(to[i]);
    }
  if (a.size() < 2) return est;
  est.motion = fitRigidMotion(a, b, reference_.size());
  est.inlierShare = static_cast<double>(a.size()) / static_cast<double>(corners_.size());
  est.usedSamples = static_cast<int>(a.size());
  est.converged = true;
  return est;
}

std::vector<FrameCompensation> compensateSequence(const std::vector<cv::Mat>& greyFrames, const cv::Mat& exclude,
                                                  const CompensationParams& params,
                                                  const std::vector<RigidImageMotion>& imu) {
  params.validate();
  if (greyFrames.empty()) throw Error("frames", "no frames");
  const cv::Size size = greyFrames.front().size();
  for (std::size_t k = 0; k < greyFrames.size(); ++k)
    if (greyFrames[k].size() != size)
      throw Error("frames", "frame " + std::to_string(k) + " is " + std::to_string(greyFrames[k].cols) + "x" +
                                std::to_string(greyFrames[k].rows) + ", frame 0 is " + std::to_string(size.width) +
                                "x" + std::to_string(size.height));
  if (!imu.empty() && imu.size() != greyFrames.size())
    throw Error("imu", std::to_string(imu.size()) + " motions for " + std::to_string(greyFrames.size()) + " frames");

  std::optional<LsMotionEstimator> ls;
  std::optional<FeatureMotionEstimator> features;
  if (params.method == CompensationMethod::LeastSquares) ls.emplace(greyFrames.front(), exclude, params.leastSquares);
  if (params.method == CompensationMethod::Features) features.emplace(greyFrames.front(), exclude, params.features);

  std::vector<FrameCompensation> out(greyFrames.size());
  for (std::size_t k = 1; k < greyFrames.size(); ++k) {
    FrameCompensation& fc = out[k];
    if (params.method == CompensationMethod::None) {
      if (!imu.empty()) {
        fc.motion = imu[k];
        fc.source = MotionSource::Imu;
      }
      continue;
    }
    // Vibration is white per frame: start from zero, not from the previous frame's motion.
    fc.vision = ls ? ls->estimate(greyFrames[k]) : features->estimate(greyFrames[k]);
    const RigidImageMotion& v = fc.vision.motion;
    if (fc.vision.usedSamples == 0) fc.reason = "no usable pixels or tracks";
    else if (fc.vision.inlierShare < params.minInlierShare) fc.reason = "inlier share below minInlierShare";
    else if (!fc.vision.converged) fc.reason = "did not converge";
    else if (std::hypot(v.dx, v.dy) > params.maxShiftPx) fc.reason = "shift above maxShiftPx";
    else if (std::abs(v.theta) * 180.0 / std::numbers::pi > params.maxRotationDeg) fc.reason = "rotation above maxRotationDeg";
    else if (!imu.empty() && endpointErrorPx(v, imu[k], size) > params.imuTolerancePx)
      fc.reason = "disagrees with the IMU by more than imuTolerancePx";
    fc.trusted = fc.reason.empty();
    if (!fc.trusted && !imu.empty()) {
      fc.motion = imu[k];
      fc.source = MotionSource::Imu;
    } else {
      fc.motion = v;
      fc.source = MotionSource::Vision;
    }
  }
  return out;
}

std::vector<cv::Mat> registerFrames(const std::vector<cv::Mat>& frames, const std::vector<FrameCompensation>& motion,
                                    std::vector<cv::Mat>* valid) {
  if (frames.size() != motion.size()) throw Error("frames", "one compensation per frame expected");
  std::vector<cv::Mat> out(frames.size());
  if (valid) valid->assign(frames.size(), cv::Mat());
  cv::parallel_for_(cv::Range(0, static_cast<int>(frames.size())), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) {
      const auto i = static_cast<std::size_t>(k);
      out[i] = alignToReference(frames[i], motion[i].motion, valid ? &(*valid)[i] : nullptr);
    }
  });
  return out;
}

}  // namespace sylva::passability
