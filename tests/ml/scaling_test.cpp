// FeatureScaler: svm-scale's [-1, 1] mapping, constant columns, NaN policies, ±Inf, JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/ml/scaling.hpp"
#include "sylva/ml/svm.hpp"

using namespace sylva;
using namespace sylva::ml;

namespace {
const float kNaN = std::numeric_limits<float>::quiet_NaN();
}

TEST(Scaling, MapsTrainingRangeToMinusOneOne) {
  const cv::Mat x = (cv::Mat_<float>(3, 3) << 0, 10, 5,  //
                     5, 20, 5,                             //
                     10, 30, 5);
  FeatureScaler s;
  s.fit(x, {"a", "b", "c"}, NanPolicy::ImputeMean);
  const cv::Mat y = s.transform(x);
  ASSERT_EQ(y.type(), CV_64F);
  EXPECT_DOUBLE_EQ(y.at<double>(0, 0), -1);
  EXPECT_DOUBLE_EQ(y.at<double>(1, 0), 0);
  EXPECT_DOUBLE_EQ(y.at<double>(2, 1), 1);
  for (int r = 0; r < 3; ++r) EXPECT_DOUBLE_EQ(y.at<double>(r, 2), 0) << "constant column -> 0";
  // Beyond the training range: not clipped.
  const cv::Mat out = s.transform((cv::Mat_<float>(1, 3) << 20, 0, 7));
  EXPECT_DOUBLE_EQ(out.at<double>(0, 0), 3);
  EXPECT_DOUBLE_EQ(out.at<double>(0, 1), -2);
  EXPECT_DOUBLE_EQ(out.at<double>(0, 2), 0);
}

TEST(Scaling, NanIsImputedWithTheTrainingMeanOrRejectedByName) {
  const cv::Mat x = (cv::Mat_<float>(4, 2) << 0, 1, 2, kNaN, 4, 3, kNaN, 5);
  FeatureScaler s;
  s.fit(x, {"height", "ndvier"}, NanPolicy::ImputeMean);
  EXPECT_DOUBLE_EQ(s.mean()[0], 2.0);
  EXPECT_DOUBLE_EQ(s.mean()[1], 3.0);
  std::size_t imputed = 0;
  const cv::Mat y = s.transform(x, &imputed);
  EXPECT_EQ(imputed, 2u);
  EXPECT_DOUBLE_EQ(y.at<double>(3, 0), 0.0);  // mean 2 of [0, 4] -> 0
  EXPECT_DOUBLE_EQ(y.at<double>(1, 1), 0.0);  // mean 3 of [1, 5] -> 0

  FeatureScaler r;
  try {
    r.fit(x, {"height", "ndvier"}, NanPolicy::Reject);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'height' is NaN in row 3"), std::string::npos) << e.what();
  }
  const cv::Mat allNan = (cv::Mat_<float>(2, 2) << 1, kNaN, 2, kNaN);
  try {
    s.fit(allNan, {"height", "ndvier"}, NanPolicy::ImputeMean);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'ndvier' has no finite training value"), std::string::npos);
  }
  const cv::Mat inf = (cv::Mat_<float>(2, 2) << 1, 2, std::numeric_limits<float>::infinity(), 3);
  EXPECT_THROW(s.fit(inf, {}, NanPolicy::ImputeMean), Error);
}

TEST(Scaling, JsonRoundTripAndValidation) {
  const cv::Mat x = (cv::Mat_<double>(2, 2) << 0, 1, 2, 3);
  FeatureScaler s;
  s.fit(x, {}, NanPolicy::Reject);
  const auto back = FeatureScaler::fromJson(s.toJson(), "m");
  EXPECT_EQ(back.min(), s.min());
  EXPECT_EQ(back.max(), s.max());
  EXPECT_EQ(back.names(), (std::vector<std::string>{"f0", "f1"}));
  EXPECT_EQ(back.nanPolicy(), NanPolicy::Reject);
  auto j = s.toJson();
  j["max"][0] = -5;
  EXPECT_THROW(FeatureScaler::fromJson(j, "m"), Error);
  j = s.toJson();
  j["mean"] = nlohmann::json::array({1});
  EXPECT_THROW(FeatureScaler::fromJson(j, "m"), Error);
}

TEST(Scaling, ClassifierImputesAtPredictionAndReportsTheCount) {
  TrainingSet d;
  d.classNames = {"a", "b"};
  d.features = (cv::Mat_<float>(4, 1) << 0, 1, 9, 10);
  d.labels = {0, 0, 1, 1};
  SvmClassifier svm;
  svm.train(d);
  std::size_t imputed = 0;
  const auto pred = svm.predict((cv::Mat_<float>(2, 1) << kNaN, 9.5f), &imputed);
  EXPECT_EQ(imputed, 1u);
  EXPECT_EQ(pred[1], 1);
}
