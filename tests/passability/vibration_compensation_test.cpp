// Vibration compensation (§7.4, eq. 7.4-7.5): analytic checks of the motion model, then recovery of
// known random shifts (<= 3 px) and rotations (<= 0.5 deg) applied to real frames of plants moving
// in wind (Wallflower "Waving Trees", CDnet "fall"), the trust test and the IMU fallback.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/passability/image_motion.hpp"
#include "sylva/passability/vibration_compensation.hpp"
#include "test_data.hpp"

namespace sylva::passability {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The frame seen after motion m: moved(p') = frame(p).
cv::Mat applyMotion(const cv::Mat& frame, const RigidImageMotion& m) {
  cv::Mat out;
  cv::warpAffine(frame, out, motionMatrix(m, frame.size()), frame.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

std::vector<RigidImageMotion> randomMotions(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> shift(-3.0, 3.0), rot(-0.5 * kDeg, 0.5 * kDeg);
  std::vector<RigidImageMotion> out;
  for (int i = 0; i < count; ++i) out.push_back({shift(rng), shift(rng), rot(rng)});
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Error of each method on pairs (frame k, frame k + 1 moved by a known motion): the plants move
// between the two frames as well, so the estimator must ignore them.
std::vector<double> recoveryErrors(const std::vector<cv::Mat>& frames, CompensationMethod method, unsigned seed) {
  const auto truth = randomMotions(static_cast<int>(frames.size()) - 1, seed);
  std::vector<double> errors;
  CompensationParams params;
  for (std::size_t k = 0; k + 1 < frames.size(); ++k) {
    const cv::Mat moved = applyMotion(frames[k + 1], truth[k]);
    MotionEstimate est;
    if (method == CompensationMethod::LeastSquares)
      est = LsMotionEstimator(frames[k], {}, params.leastSquares).estimate(moved);
    else
      est = FeatureMotionEstimator(frames[k], {}, params.features).estimate(moved);
    errors.push_back(endpointErrorPx(est.motion, truth[k], frames[k].size()));
  }
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  std::printf("[ compensation ] %s: median %.4f px, max %.4f px over %zu pairs\n",
              method == CompensationMethod::LeastSquares ? "least squares" : "feature tracks", sorted[sorted.size() / 2],
              sorted.back(), sorted.size());
  return errors;
}

// Grey frames first .. first + count - 1 of a numbered sequence: `pattern` is a printf pattern.
std::vector<cv::Mat> numberedFrames(const std::string& folder, const char* pattern, int first, int count) {
  std::vector<cv::Mat> out;
  for (int i = first; i < first + count; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, pattern, i);
    out.push_back(cv::imread((test::dataPath(folder) / name).string(), cv::IMREAD_GRAYSCALE));
  }
  return out;
}

std::vector<cv::Mat> wallflowerFrames(int first, int count) {
  return numberedFrames("wallflower-waving-trees", "b%05d.bmp", first, count);
}
std::vector<cv::Mat> cdnetFrames(int first, int count) { return numberedFrames("cdnet-fall/input", "in%06d.jpg", first, count); }

TEST(ImageMotion, MatrixMatchesTheModelAndAlignmentInvertsIt) {
  const cv::Size size(64, 48);
  const RigidImageMotion m{1.5, -2.0, 0.3 * kDeg};
  const cv::Mat a = motionMatrix(m, size);
  for (const cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(63, 47), cv::Point2d(10.5, 30.25)}) {
    const cv::Point2d q = movedPosition(m, p, size);
    EXPECT_NEAR(a.at<double>(0, 0) * p.x + a.at<double>(0, 1) * p.y + a.at<double>(0, 2), q.x, 1e-9);
    EXPECT_NEAR(a.at<double>(1, 0) * p.x + a.at<double>(1, 1) * p.y + a.at<double>(1, 2), q.y, 1e-9);
  }
  // The centre moves by exactly d rotated: at theta = 0 every pixel moves by d.
  EXPECT_NEAR(endpointErrorPx({1, 2, 0}, {}, size), std::sqrt(5.0), 1e-9);
  // A smooth image moved and aligned back equals itself away from the border.
  cv::Mat img(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) img.at<float>(y, x) = static_cast<float>(std::sin(x * 0.2) * std::cos(y * 0.15));
  cv::Mat valid;
  const cv::Mat back = alignToReference(applyMotion(img, m), m, &valid);
  const cv::Rect inner(6, 6, size.width - 12, size.height - 12);
  cv::Mat diff;
  cv::absdiff(back(inner), img(inner), diff);
  double maxDiff = 0;
  cv::minMaxLoc(diff, nullptr, &maxDiff);
  EXPECT_LT(maxDiff, 0.02);
  EXPECT_EQ(valid.at<std::uint8_t>(0, 0), 0);  // shifted out of the frame
  EXPECT_EQ(valid.at<std::uint8_t>(24, 32), 255);
}

TEST(ImageMotion, FitRecoversExactCorrespondencesAndRejectsTooFew) {
  const cv::Size size(100, 80);
  const RigidImageMotion m{-1.25, 0.75, -0.004};
  std::vector<cv::Point2d> a, b;
  for (int i = 0; i < 20; ++i) {
    a.emplace_back(5.0 * i, 3.0 * i + 7);
    b.push_back(movedPosition(m, a.back(), size));
  }
  const RigidImageMotion fit = fitRigidMotion(a, b, size);
  EXPECT_LT(endpointErrorPx(fit, m, size), 0.01);
  EXPECT_THROW(fitRigidMotion({a[0]}, {b[0]}, size), Error);
}

TEST(VibrationCompensation, LeastSquaresRecoversKnownMotionOnWallflower) {
  SYLVA_REQUIRE_DATA("wallflower-waving-trees");
  const auto frames = wallflowerFrames(100, 13);
  const auto errors = recoveryErrors(frames, CompensationMethod::LeastSquares, 1);
  EXPECT_LE(median(errors), 0.1);
}

TEST(VibrationCompensation, LeastSquaresRecoversKnownMotionOnCdnetFall) {
  SYLVA_REQUIRE_DATA("cdnet-fall");
  const auto frames = cdnetFrames(1460, 9);
  const auto errors = recoveryErrors(frames, CompensationMethod::LeastSquares, 2);
  EXPECT_LE(median(errors), 0.1);
}

TEST(VibrationCompensation, FeatureTracksRecoverKnownMotionOnBothSets) {
  SYLVA_REQUIRE_DATA("wallflower-waving-trees");
  SYLVA_REQUIRE_DATA("cdnet-fall");
  EXPECT_LE(median(recoveryErrors(wallflowerFrames(100, 13), CompensationMethod::Features, 3)), 0.1);
  EXPECT_LE(median(recoveryErrors(cdnetFrames(1460, 9), CompensationMethod::Features, 4)), 0.1);
}

TEST(VibrationCompensation, UntrustedEstimateFallsBackToTheImu) {
  SYLVA_REQUIRE_DATA("wallflower-waving-trees");
  const auto base = wallflowerFrames(100, 1).front();
  // Frame 1 is a small known motion; frame 2 is a 25 px jump (a slope: the small-motion model fails).
  const RigidImageMotion small{1.0, -0.5, 0.1 * kDeg}, jump{25.0, 3.0, 0.2 * kDeg};
  const std::vector<cv::Mat> frames{base, applyMotion(base, small), applyMotion(base, jump)};
  const std::vector<RigidImageMotion> imu{{}, small, jump};
  const auto out = compensateSequence(frames, {}, CompensationParams{}, imu);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out[1].trusted);
  EXPECT_EQ(out[1].source, MotionSource::Vision);
  EXPECT_LT(endpointErrorPx(out[1].motion, small, base.size()), 0.1);
  EXPECT_FALSE(out[2].trusted);
  EXPECT_EQ(out[2].source, MotionSource::Imu);
  EXPECT_EQ(out[2].motion, jump);
  // Without an IMU the untrusted estimate is kept but flagged.
  const auto alone = compensateSequence(frames, {}, CompensationParams{});
  EXPECT_FALSE(alone[2].trusted);
  EXPECT_EQ(alone[2].source, MotionSource::Vision);
}

TEST(VibrationCompensation, RejectsMixedSizesAndWrongImuCount) {
  const cv::Mat a(40, 50, CV_8UC1, cv::Scalar(10)), b(41, 50, CV_8UC1, cv::Scalar(10));
  EXPECT_THROW(compensateSequence({a, b}, {}, CompensationParams{}), Error);
  EXPECT_THROW(compensateSequence({a, a}, {}, CompensationParams{}, {RigidImageMotion{}}), Error);
}

}  // namespace
}  // namespace sylva::passability
