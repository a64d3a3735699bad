// Issue 18's goal on real data, one pair (Middlebury Cones, 450x375): with holes counted bad at
// 1 px, the corrected BM map beats SGBM + WLS, and the corrected SGBM map beats SGBM + WLS and the
// corrected BM map, all computed in this run with the default parameters.
#include <gtest/gtest.h>

#include "sylva/depth/plane_fit_corrector.hpp"
#include "sylva/depth/stereo_matching.hpp"
#include "sylva/eval/depth_metrics.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/disparity_io.hpp"
#include "test_data.hpp"

namespace sylva::depth {
namespace {

TEST(DepthQuality, CorrectedMatchersBeatTheWlsBaselinesOnCones) {
  SYLVA_REQUIRE_DATA("middlebury-cones");
  const auto file = [](const char* name) { return test::dataPath(std::string("middlebury-cones/") + name); };
  const cv::Mat left = io::readImageFile(file("left_rgb.tif")), right = io::readImageFile(file("right_rgb.tif"));
  const cv::Mat truth = io::readDisparity(file("disp_left.tif"));
  const PlaneFitCorrector corrector;
  const auto bad1 = [&](const cv::Mat& d) { return eval::evaluateDisparity(d, truth).bad1; };
  double raw[2], wls[2], corrected[2];
  for (MatcherKind kind : {MatcherKind::Bm, MatcherKind::Sgbm}) {
    StereoMatchParams p;
    p.matcher = kind;
    const int k = kind == MatcherKind::Bm ? 0 : 1;
    const StereoMatch m = matchStereo(left, right, p);
    raw[k] = bad1(m.disparity);
    corrected[k] = bad1(corrector.correct(toGuideColour(left), m.disparity).disparity);
    p.wls = true;
    wls[k] = bad1(matchStereo(left, right, p).disparity);
  }
  RecordProperty("bm", raw[0]);
  RecordProperty("bm_corrected", corrected[0]);
  RecordProperty("sgbm_wls", wls[1]);
  RecordProperty("sgbm_corrected", corrected[1]);
  // The baselines are what issue 18 measured (31.3 / 29.7 / 23.5 / 21.8 %): a sanity floor that
  // the matchers ran with their usual settings, loose enough for OpenCV version drift.
  EXPECT_GT(raw[0], 0.25);
  EXPECT_GT(raw[1], 0.18);
  EXPECT_LT(wls[1], raw[1]);
  // The goal.
  EXPECT_LT(corrected[0], wls[1]) << "corrected BM " << corrected[0] << " vs SGBM+WLS " << wls[1];
  EXPECT_LT(corrected[1], wls[1]) << "corrected SGBM " << corrected[1] << " vs SGBM+WLS " << wls[1];
  EXPECT_LT(corrected[1], corrected[0]);
  EXPECT_LT(corrected[0], wls[0]);
}

}  // namespace
}  // namespace sylva::depth
