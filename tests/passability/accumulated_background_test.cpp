// Accumulated background subtraction (§7.4, Fig. 7.3): on real sequences of trees in wind shaken by
// a known random vibration, compensated frames give fewer false foreground pixels on the static
// background than uncompensated ones (both models, in the same run); analytic checks of the vote.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/passability/accumulated_background.hpp"
#include "sylva/passability/image_motion.hpp"
#include "sylva/passability/vibration_compensation.hpp"
#include "test_data.hpp"

namespace sylva::passability {
namespace {

struct ShakenSequence {
  std::vector<cv::Mat> frames;  // BGR, vibrated
  cv::Mat staticBackground;     // CV_8U 255 where the unshaken sequence does not change
};

// Frames of a numbered real sequence (every one vibrated by a random shift <= 1.5 px and rotation
// <= 0.3 deg, except frame 0) and its static background: pixels whose grey range over the unshaken
// frames stays below 12 / 255, shrunk by 2 px, and (when given) where `allowed` is non-zero.
ShakenSequence shaken(const std::string& folder, const char* pattern, int first, int count, double scale,
                      unsigned seed, const cv::Mat& allowed = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> shift(-1.5, 1.5), rot(-0.3 * std::numbers::pi / 180, 0.3 * std::numbers::pi / 180);
  ShakenSequence s;
  cv::Mat lo, hi;
  for (int i = 0; i < count; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, pattern, first + i);
    cv::Mat f = cv::imread((test::dataPath(folder) / name).string(), cv::IMREAD_COLOR);
    if (scale != 1.0) cv::resize(f, f, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::Mat g;
    cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
    if (i == 0) lo = g.clone(), hi = g.clone();
    cv::min(lo, g, lo);
    cv::max(hi, g, hi);
    const RigidImageMotion m = i == 0 ? RigidImageMotion{} : RigidImageMotion{shift(rng), shift(rng), rot(rng)};
    cv::Mat moved;
    cv::warpAffine(f, moved, motionMatrix(m, f.size()), f.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    s.frames.push_back(moved);
  }
  s.staticBackground = (hi - lo) < 12;
  cv::erode(s.staticBackground, s.staticBackground, cv::Mat(), cv::Point(-1, -1), 2);
  if (!allowed.empty()) {
    cv::Mat a;
    cv::resize(allowed, a, s.staticBackground.size(), 0, 0, cv::INTER_NEAREST);
    s.staticBackground &= a;
  }
  return s;
}

// False foreground share on the static background, without and with compensation.
std::pair<double, double> falseForeground(const ShakenSequence& s, BackgroundMethod method) {
  const int m = static_cast<int>(s.frames.size()) / 2;
  BackgroundParams bp;
  bp.method = method;
  double shares[2] = {0, 0};
  for (int withCompensation = 0; withCompensation < 2; ++withCompensation) {
    CompensationParams cp;
    cp.method = withCompensation ? CompensationMethod::LeastSquares : CompensationMethod::None;
    std::vector<cv::Mat> grey;
    for (const cv::Mat& f : s.frames) grey.push_back(toGreyFloat(f));
    std::vector<cv::Mat> valid;
    const auto registered = registerFrames(s.frames, compensateSequence(grey, {}, cp), &valid);
    const std::vector<cv::Mat> before(registered.begin(), registered.begin() + m), after(registered.begin() + m, registered.end());
    const std::vector<cv::Mat> vb(valid.begin(), valid.begin() + m), va(valid.begin() + m, valid.end());
    const AccumulatedForeground acc = accumulateForeground(before, after, bp, vb, va);
    const cv::Mat scored = s.staticBackground & acc.valid;
    shares[withCompensation] = static_cast<double>(cv::countNonZero(acc.maf & scored)) / cv::countNonZero(scored);
  }
  std::printf("[ background ] false foreground on the static background: %.4f without, %.4f with compensation\n",
              shares[0], shares[1]);
  return {shares[0], shares[1]};
}

TEST(AccumulatedBackground, CompensationReducesFalseForegroundOnWallflower) {
  SYLVA_REQUIRE_DATA("wallflower-waving-trees");
  const ShakenSequence s = shaken("wallflower-waving-trees", "b%05d.bmp", 100, 20, 1.0, 5);
  for (const BackgroundMethod method : {BackgroundMethod::Mog2, BackgroundMethod::MeanThreshold}) {
    const auto [without, with] = falseForeground(s, method);
    EXPECT_LT(with, 0.5 * without);
    EXPECT_LT(with, 0.05);
  }
}

TEST(AccumulatedBackground, CompensationReducesFalseForegroundOnCdnetFall) {
  SYLVA_REQUIRE_DATA("cdnet-fall");
  // CDnet's static pixels (0) outside the moving objects; the tree is labelled 0 too, so the range
  // rule above removes it.
  const cv::Mat gt = cv::imread((test::dataPath("cdnet-fall/groundtruth") / "gt001460.png").string(), cv::IMREAD_GRAYSCALE);
  const ShakenSequence s = shaken("cdnet-fall/input", "in%06d.jpg", 1460, 20, 0.5, 6, gt == 0);
  for (const BackgroundMethod method : {BackgroundMethod::Mog2, BackgroundMethod::MeanThreshold}) {
    const auto [without, with] = falseForeground(s, method);
    EXPECT_LT(with, 0.5 * without);
    EXPECT_LT(with, 0.05);
  }
}

TEST(AccumulatedBackground, VoteShareAndValidityAreHonoured) {
  const cv::Mat still(20, 30, CV_8UC1, cv::Scalar(100));
  std::vector<cv::Mat> before{still, still.clone(), still.clone()}, after;
  for (int k = 0; k < 10; ++k) {
    cv::Mat f = still.clone();
    if (k < 3) f(cv::Rect(5, 5, 6, 6)).setTo(200);    // moves in 3 of 10 frames
    if (k < 1) f(cv::Rect(18, 5, 6, 6)).setTo(200);   // moves in 1 of 10 frames
    after.push_back(f);
  }
  for (const BackgroundMethod method : {BackgroundMethod::Mog2, BackgroundMethod::MeanThreshold}) {
    BackgroundParams p;
    p.method = method;
    p.minVoteShare = 0.2;
    const AccumulatedForeground a = accumulateForeground(before, after, p);
    EXPECT_EQ(a.maf.at<std::uint8_t>(8, 8), 255);
    EXPECT_EQ(a.maf.at<std::uint8_t>(8, 20), 0);  // one vote < ceil(0.2 * 10)
    EXPECT_EQ(a.maf.at<std::uint8_t>(15, 2), 0);
    EXPECT_EQ(a.votes.at<std::uint16_t>(8, 8), 3);
    // A pixel invalid in one frame is never foreground.
    std::vector<cv::Mat> validAfter(after.size(), cv::Mat(still.size(), CV_8UC1, cv::Scalar(255)));
    validAfter[4] = validAfter[4].clone();
    validAfter[4](cv::Rect(0, 0, 15, 20)).setTo(0);
    const AccumulatedForeground b = accumulateForeground(before, after, p, {}, validAfter);
    EXPECT_EQ(b.maf.at<std::uint8_t>(8, 8), 0);
  }
  EXPECT_THROW(accumulateForeground({still}, after, BackgroundParams{}), Error);
  EXPECT_THROW(accumulateForeground(before, {}, BackgroundParams{}), Error);
}

}  // namespace
}  // namespace sylva::passability
