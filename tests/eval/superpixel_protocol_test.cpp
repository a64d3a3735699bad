// The §6.5 superpixel protocol on hand-made superpixels and masks: the majority rule, its ties,
// invalid pixels, and the Table 6.1 layout.
#include <gtest/gtest.h>

#include <cmath>

#include "sylva/core/error.hpp"
#include "sylva/eval/superpixel_protocol.hpp"

namespace sylva::eval {
namespace {

// Four superpixels of 2x2 pixels side by side (a 2x8 image): ids 0 1 2 3 from left to right.
cv::Mat fourSuperpixels() {
  cv::Mat labels(2, 8, CV_32SC1);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 8; ++x) labels.at<int>(y, x) = x / 2;
  return labels;
}

// A 2x8 mask with `counts[s]` pixels of superpixel s set (raster order inside the superpixel).
cv::Mat maskWith(const std::vector<int>& counts) {
  cv::Mat m(2, 8, CV_8UC1, cv::Scalar(0));
  for (int s = 0; s < static_cast<int>(counts.size()); ++s) {
    int left = counts[static_cast<std::size_t>(s)];
    for (int y = 0; y < 2 && left > 0; ++y)
      for (int x = 2 * s; x < 2 * s + 2 && left > 0; ++x, --left) m.at<std::uint8_t>(y, x) = 255;
  }
  return m;
}

TEST(SuperpixelTruth, MajorityLabelsAndTruthTiesAreExcluded) {
  // Truth: 4 of 4, 3 of 4, 2 of 4 (tie), 1 of 4 vegetation pixels.
  const SuperpixelTruth t(fourSuperpixels(), 4, maskWith({4, 3, 2, 1}));
  EXPECT_EQ(t.regions(), 4);
  EXPECT_EQ(t.positives(), 2);
  EXPECT_EQ(t.negatives(), 1);
  EXPECT_EQ(t.truthTies(), 1);
  EXPECT_EQ(t.empty(), 0);
  EXPECT_EQ(t.labels(), (std::vector<std::int8_t>{1, 1, -1, 0}));
}

TEST(SuperpixelTruth, PredictionMajorityAndPredictionTieIsNegative) {
  const SuperpixelTruth t(fourSuperpixels(), 4, maskWith({4, 3, 2, 1}));
  // Predicted: superpixel 0 covered 2 of 4 (tie -> negative: FN), 1 covered 3 of 4 (TP),
  // 2 excluded whatever is predicted, 3 covered 3 of 4 (FP).
  const SuperpixelTruth::Score s = t.score(maskWith({2, 3, 4, 3}));
  EXPECT_EQ(s.confusion.tp, 1u);
  EXPECT_EQ(s.confusion.fn, 1u);
  EXPECT_EQ(s.confusion.fp, 1u);
  EXPECT_EQ(s.confusion.tn, 0u);
  EXPECT_EQ(s.predictionTies, 1);  // superpixel 0 (superpixel 2 is excluded, not counted)

  // A perfect prediction of the majority labels, although it differs pixel-wise from the truth.
  const SuperpixelTruth::Score p = t.score(maskWith({3, 4, 0, 0}));
  EXPECT_EQ(p.confusion.tp, 2u);
  EXPECT_EQ(p.confusion.tn, 1u);
  EXPECT_EQ(p.confusion.fp + p.confusion.fn, 0u);
}

TEST(SuperpixelTruth, EverySuperpixelWeighsOneWhateverItsSize) {
  // Superpixel 0 = 15 pixels of vegetation, superpixel 1 = one soil pixel. Predicting nothing
  // gives one FN and one TN — a pixel count would say 15 FN and 1 TN.
  cv::Mat labels(4, 4, CV_32SC1, cv::Scalar(0));
  labels.at<int>(3, 3) = 1;
  cv::Mat truth(4, 4, CV_8UC1, cv::Scalar(255));
  truth.at<std::uint8_t>(3, 3) = 0;
  const SuperpixelTruth t(labels, 0, truth);  // regionCount from the labels
  EXPECT_EQ(t.regions(), 2);
  const auto s = t.score(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)));
  EXPECT_EQ(s.confusion.fn, 1u);
  EXPECT_EQ(s.confusion.tn, 1u);
  EXPECT_DOUBLE_EQ(s.confusion.recall(), 0.0);
  EXPECT_DOUBLE_EQ(s.confusion.tnr(), 1.0);
}

TEST(SuperpixelTruth, InvalidPixelsAndUnlabelledPixelsDoNotVote) {
  cv::Mat labels = fourSuperpixels();
  labels.at<int>(0, 0) = -1;  // superpixel 0 loses one pixel to "no superpixel"
  cv::Mat valid(2, 8, CV_8UC1, cv::Scalar(255));
  valid.at<std::uint8_t>(0, 2) = 0;  // superpixel 1 loses its first pixel
  valid(cv::Rect(6, 0, 2, 2)).setTo(0);  // superpixel 3 has no valid pixel
  // Truth 3 of 4 in superpixel 0, but pixel (0,0) is unlabelled: 2 of the 3 counted pixels -> veg.
  // Superpixel 1: truth {(0,2), (0,3)} set; (0,2) invalid -> 1 of 3 -> not vegetation.
  const SuperpixelTruth t(labels, 4, maskWith({3, 2, 0, 4}), valid);
  EXPECT_EQ(t.labels(), (std::vector<std::int8_t>{1, 0, 0, -1}));
  EXPECT_EQ(t.empty(), 1);
  // Prediction in superpixel 1 only at the invalid pixel and one valid one: 1 of 3 -> negative.
  cv::Mat pred(2, 8, CV_8UC1, cv::Scalar(0));
  pred.at<std::uint8_t>(0, 2) = 255;
  pred.at<std::uint8_t>(0, 3) = 255;
  const auto s = t.score(pred);
  EXPECT_EQ(s.confusion.tn, 2u);
  EXPECT_EQ(s.confusion.fn, 1u);
}

TEST(SuperpixelTruth, SizeAndTypeErrors) {
  const cv::Mat labels = fourSuperpixels();
  EXPECT_THROW(SuperpixelTruth(labels, 4, cv::Mat(3, 8, CV_8UC1, cv::Scalar(0))), Error);
  EXPECT_THROW(SuperpixelTruth(labels, 4, cv::Mat(2, 8, CV_16UC1, cv::Scalar(0))), Error);
  EXPECT_THROW(SuperpixelTruth(labels, 2, maskWith({0})), Error);  // label 3 >= regionCount
  const SuperpixelTruth t(labels, 4, maskWith({4}));
  EXPECT_THROW(t.score(cv::Mat(2, 7, CV_8UC1, cv::Scalar(0))), Error);
}

TEST(EvaluationSuperpixels, UniformHalvesGiveTwoSuperpixelsForAnyBitDepth) {
  // Left half green plant, right half grey soil, on 8-bit and on 16-bit values: the same
  // superpixels (k is in 8-bit units), two of them, split at the colour edge.
  for (double sourceMax : {255.0, 65535.0}) {
    MultispectralImage img({40, 20}, sourceMax);
    const double s = sourceMax / 255.0;
    cv::Mat r(20, 40, CV_32F, cv::Scalar(100 * s)), g(20, 40, CV_32F, cv::Scalar(90 * s)),
        b(20, 40, CV_32F, cv::Scalar(80 * s));
    r.colRange(0, 20).setTo(40 * s);
    g.colRange(0, 20).setTo(120 * s);
    b.colRange(0, 20).setTo(30 * s);
    img.setBand(Band::Red, r);
    img.setBand(Band::Green, g);
    img.setBand(Band::Blue, b);
    img.setBand(Band::Nir, cv::Mat(20, 40, CV_32F, cv::Scalar(150 * s)));
    SuperpixelProtocolParams p;
    p.segmentation.minSize = 50;  // the blurred edge columns (20 px each) join a half
    const Segmentation seg = evaluationSuperpixels(img, p);
    EXPECT_EQ(seg.count, 2) << sourceMax;
    EXPECT_NE(seg.labels.at<int>(5, 19), seg.labels.at<int>(5, 20)) << sourceMax;
  }
}

TEST(SuperpixelProtocolParams, ValidationNamesTheSuperpixelField) {
  SuperpixelProtocolParams p;
  p.segmentation.k = -1;
  try {
    p.validate();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "superpixel.k");
  }
}

TEST(LightingTable, RatesPerGroupInTable61Order) {
  MethodReport m{"index:ndvi@0.3", {}};
  // shadow first in the data, but the table's column order is Table 6.1's.
  BinaryConfusion shadow;
  shadow.tp = 3, shadow.fn = 1, shadow.fp = 2, shadow.tn = 8;
  BinaryConfusion good;
  good.tp = 9, good.fn = 1, good.fp = 0, good.tn = 10;
  m.report.add({"s1", "shadow", shadow});
  m.report.add({"g1", "good", good});
  m.report.add({"x1", "dusk", good});
  const std::vector<MethodReport> methods = {m};
  EXPECT_EQ(tableGroups(methods), (std::vector<std::string>{"good", "shadow", "dusk", "all"}));

  const nlohmann::json j = lightingTableJson(methods);
  const nlohmann::json& c = j["methods"][0]["cells"];
  EXPECT_DOUBLE_EQ(c["shadow"]["tpr"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(c["shadow"]["fnr"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(c["shadow"]["fpr"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(c["shadow"]["tnr"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(c["good"]["fpr"].get<double>(), 0.0);
  // all = pooled: tp 21, fn 3, fp 2, tn 28
  EXPECT_DOUBLE_EQ(c["all"]["tpr"].get<double>(), 21.0 / 24.0);
  EXPECT_EQ(c["all"]["positives"].get<int>(), 24);
  EXPECT_EQ(c["all"]["negatives"].get<int>(), 30);

  const std::string text = formatLightingTable(methods, "superpixels");
  EXPECT_NE(text.find("superpixels"), std::string::npos);
  EXPECT_NE(text.find("75.00"), std::string::npos) << text;
  EXPECT_NE(text.find("80.00"), std::string::npos) << text;
  EXPECT_LT(text.find("good"), text.find("shadow")) << text;
  EXPECT_NE(text.find("  Pos"), std::string::npos) << text;
  EXPECT_NE(text.find("  Neg"), std::string::npos) << text;
}

TEST(LightingTable, GroupWithoutNegativesHasUndefinedNegativeRates) {
  MethodReport m{"x", {}};
  BinaryConfusion c;
  c.tp = 2;
  m.report.add({"a", "good", c});
  const nlohmann::json j = lightingTableJson({m});
  EXPECT_TRUE(j["methods"][0]["cells"]["good"]["tnr"].is_null());
  EXPECT_DOUBLE_EQ(j["methods"][0]["cells"]["good"]["tpr"].get<double>(), 1.0);
  EXPECT_NE(formatLightingTable({m}, "pixels").find(" -"), std::string::npos);
}

TEST(Protocol, Names) {
  EXPECT_EQ(parseProtocol("pixel"), Protocol::Pixel);
  EXPECT_EQ(parseProtocol("superpixel"), Protocol::Superpixel);
  EXPECT_FALSE(parseProtocol("region").has_value());
  EXPECT_EQ(protocolName(Protocol::Superpixel), "superpixel");
}

}  // namespace
}  // namespace sylva::eval
