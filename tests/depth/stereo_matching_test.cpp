// Block matchers: a shifted random texture gives its shift; WLS links from Debian's contrib and
// fills the map; mismatched views and bad parameters are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "sylva/core/error.hpp"
#include "sylva/depth/stereo_matching.hpp"

namespace sylva::depth {
namespace {

// A random texture and the same texture seen from a camera shifted right: u_right = u_left - d.
std::pair<cv::Mat, cv::Mat> shiftedPair(int d) {
  cv::RNG rng(3);
  cv::Mat wide(120, 200 + d, CV_8UC1);
  rng.fill(wide, cv::RNG::UNIFORM, 0, 255);
  return {wide.colRange(0, 200).clone(), wide.colRange(d, 200 + d).clone()};
}

TEST(StereoMatching, BothMatchersFindAConstantShift) {
  const auto [left, right] = shiftedPair(12);
  for (MatcherKind kind : {MatcherKind::Bm, MatcherKind::Sgbm}) {
    StereoMatchParams p;
    p.matcher = kind;
    p.numDisparities = 32;
    const StereoMatch m = matchStereo(left, right, p);
    int good = 0, known = 0;
    for (int y = 10; y < 110; ++y)
      for (int x = 50; x < 190; ++x) {
        const float v = m.disparity.at<float>(y, x);
        if (!std::isfinite(v)) continue;
        ++known;
        good += std::abs(v - 12.0f) <= 0.5f;
      }
    SCOPED_TRACE(matcherName(kind));
    EXPECT_GT(known, 0.9 * 100 * 140);
    EXPECT_GT(good, 0.98 * known);
    EXPECT_TRUE(m.timings.ran("matcher"));
    // BM cannot search the left band of numDisparities columns.
    if (kind == MatcherKind::Bm) {
      EXPECT_TRUE(std::isnan(m.disparity.at<float>(60, 5)));
    }
  }
}

TEST(StereoMatching, WlsFilterRunsAndCoversTheMap) {
  const auto [left, right] = shiftedPair(8);
  StereoMatchParams p;
  p.numDisparities = 16;
  p.wls = true;
  const StereoMatch m = matchStereo(left, right, p);
  EXPECT_TRUE(m.timings.ran("wls"));
  EXPECT_NEAR(m.disparity.at<float>(60, 100), 8.0f, 0.5f);
}

TEST(StereoMatching, RefusesViewsOfDifferentSizesAndBadParameters) {
  const auto [left, right] = shiftedPair(4);
  try {
    matchStereo(left, right.colRange(0, 150), StereoMatchParams{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "right");
  }
  StereoMatchParams p;
  p.numDisparities = 40;
  EXPECT_THROW(p.validate(), Error);
  p.numDisparities = 32;
  p.blockSize = 4;
  EXPECT_THROW(p.validate(), Error);
}

}  // namespace
}  // namespace sylva::depth
