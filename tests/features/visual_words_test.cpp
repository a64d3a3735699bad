// RGB-SIFT / opponent-SIFT bags of visual words (features/visual_words.hpp): the grid, the colour
// maps, the invariances van de Sande et al. 2010 derive, a vocabulary that separates two
// synthetic textures, the model document, empty regions, determinism, and two CamVid classes.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/features/visual_words.hpp"
#include "test_data.hpp"

namespace {

using namespace sylva::features;
using sylva::Band;
using sylva::MultispectralImage;

MultispectralImage imageFromPlanes(const cv::Mat& r, const cv::Mat& g, const cv::Mat& b) {
  MultispectralImage image(r.size(), 1.0);
  image.setBand(Band::Red, r);
  image.setBand(Band::Green, g);
  image.setBand(Band::Blue, b);
  return image;
}

// Smooth random texture in [lo, hi]: uniform noise blurred with sigma (pixels), stretched.
cv::Mat smoothNoise(cv::Size size, double sigma, double lo, double hi, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(), sigma);
  double mn = 0, mx = 0;
  cv::minMaxLoc(noise, &mn, &mx);
  cv::Mat out;
  noise.convertTo(out, CV_32F, (hi - lo) / (mx - mn), lo - mn * (hi - lo) / (mx - mn));
  return out;
}

// A colour image whose three channels carry independent textures (so that a per-channel gain
// changes the structure of R - G and R + G - 2B).
MultispectralImage texturedColourImage(cv::Size size, std::uint64_t seed) {
  return imageFromPlanes(smoothNoise(size, 2.0, 0.15, 0.85, seed), smoothNoise(size, 2.0, 0.15, 0.85, seed + 1),
                         smoothNoise(size, 2.5, 0.15, 0.85, seed + 2));
}

MultispectralImage withChannelGains(const MultispectralImage& image, double gainR, double gainG, double gainB) {
  return imageFromPlanes(image.band(Band::Red) * gainR, image.band(Band::Green) * gainG, image.band(Band::Blue) * gainB);
}

// Mean cosine similarity of the 128-value block `channel` of matching rows (rows with a zero
// block on either side are skipped: SIFT of a flat patch).
double meanBlockCosine(const cv::Mat& a, const cv::Mat& b, int channel) {
  double sum = 0;
  int n = 0;
  for (int i = 0; i < a.rows; ++i) {
    const cv::Mat x = a.row(i).colRange(channel * kSiftLength, (channel + 1) * kSiftLength);
    const cv::Mat y = b.row(i).colRange(channel * kSiftLength, (channel + 1) * kSiftLength);
    const double nx = cv::norm(x), ny = cv::norm(y);
    if (nx == 0 || ny == 0) continue;
    sum += x.dot(y) / (nx * ny);
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

// Keypoints away from the border, so every descriptor sees only image pixels.
std::vector<cv::Point2f> interiorGrid(cv::Size size, int margin, int step) {
  std::vector<cv::Point2f> points;
  for (int y = margin; y < size.height - margin; y += step)
    for (int x = margin; x < size.width - margin; x += step) points.emplace_back(static_cast<float>(x), static_cast<float>(y));
  return points;
}

// A segmentation from a CV_32S label image (count = max + 1; size/bbox/mean left empty: the
// visual-words functions read labels and count only).
sylva::Segmentation segmentationOf(const cv::Mat& labels) {
  sylva::Segmentation s;
  s.labels = labels;
  double mx = -1;
  cv::minMaxLoc(labels, nullptr, &mx);
  s.count = static_cast<int>(mx) + 1;
  return s;
}

double l1Distance(const float* a, const float* b, int n) {
  double d = 0;
  for (int i = 0; i < n; ++i) d += std::abs(a[i] - b[i]);
  return d;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const sylva::Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ColourSift, DenseGridStartsAtHalfAStepAndCoversTheImage) {
  const DenseSiftParams p{8, 24.0};
  const auto grid = denseSiftGrid(cv::Size(640, 480), p);
  ASSERT_EQ(grid.size(), 80u * 60u);
  EXPECT_EQ(grid.front(), cv::Point2f(4, 4));
  EXPECT_EQ(grid[1], cv::Point2f(12, 4));
  EXPECT_EQ(grid.back(), cv::Point2f(636, 476));
  EXPECT_EQ(denseSiftGrid(cv::Size(7, 3), DenseSiftParams{4, 24.0}).size(), 2u);  // x = 2, 6; y = 2
  EXPECT_THROW(denseSiftGrid(cv::Size(10, 10), DenseSiftParams{0, 24.0}), sylva::Error);
  EXPECT_THROW(denseSiftGrid(cv::Size(10, 10), DenseSiftParams{8, 2.0}), sylva::Error);
}

TEST(ColourSift, OpponentChannelsFollowEq914MappedOntoEightBits) {
  const cv::Mat one(1, 1, CV_32F, cv::Scalar(1.0)), zero(1, 1, CV_32F, cv::Scalar(0.0));
  const auto red = colourSiftChannels(imageFromPlanes(one, zero, zero), ColourSiftKind::Opponent);
  EXPECT_EQ(red[0].at<unsigned char>(0, 0), 255);  // O1 = 1/√2, its maximum
  EXPECT_EQ(red[1].at<unsigned char>(0, 0), 191);  // 127.5 + 63.75
  EXPECT_EQ(red[2].at<unsigned char>(0, 0), 85);   // O3 = 1/√3 of √3
  const auto blue = colourSiftChannels(imageFromPlanes(zero, zero, one), ColourSiftKind::Opponent);
  EXPECT_EQ(blue[0].at<unsigned char>(0, 0), 128);  // R = G: O1 = 0 at mid-scale (127.5 rounds up)
  EXPECT_EQ(blue[1].at<unsigned char>(0, 0), 0);    // O2 = -2/√6, its minimum
  const auto rgb = colourSiftChannels(imageFromPlanes(one, zero, one), ColourSiftKind::Rgb);
  EXPECT_EQ(rgb[0].at<unsigned char>(0, 0), 255);
  EXPECT_EQ(rgb[1].at<unsigned char>(0, 0), 0);
  MultispectralImage noBlue(cv::Size(1, 1), 1.0);
  noBlue.setBand(Band::Red, one);
  noBlue.setBand(Band::Green, one);
  EXPECT_THROW(colourSiftChannels(noBlue, ColourSiftKind::Rgb), sylva::Error);
}

TEST(ColourSift, PointsOutsideTheImageAndMissingBandsAreRefused) {
  const MultispectralImage image = texturedColourImage(cv::Size(32, 24), 8);
  const DenseSiftParams p;
  EXPECT_NO_THROW(colourSift(image, ColourSiftKind::Rgb, {cv::Point2f(0, 0), cv::Point2f(31, 23)}, p));
  EXPECT_NE(errorOf([&] { colourSift(image, ColourSiftKind::Rgb, {cv::Point2f(3, 3), cv::Point2f(32, 5)}, p); })
                .find("keypoints: point 1 (32.000000, 5.000000) is outside the 32 x 24 image"),
            std::string::npos);
  EXPECT_THROW(colourSift(image, ColourSiftKind::Rgb, {cv::Point2f(std::nanf(""), 3)}, p), sylva::Error);
  EXPECT_THROW(colourSift(image, ColourSiftKind::Opponent, {cv::Point2f(-1, 3)}, p), sylva::Error);
  // An empty image has no bands: refused like any image without red, green and blue.
  EXPECT_THROW(colourSift(MultispectralImage(), ColourSiftKind::Rgb, p), sylva::Error);
}

TEST(ColourSift, DescriptorsAre384WideAndAFlatPatchGivesZeros) {
  const cv::Mat grey(64, 64, CV_32F, cv::Scalar(0.4));
  const auto flat = colourSift(imageFromPlanes(grey, grey, grey), ColourSiftKind::Opponent, DenseSiftParams{});
  ASSERT_EQ(flat.descriptors.rows, 64);
  ASSERT_EQ(flat.descriptors.cols, kColourSiftLength);
  EXPECT_EQ(cv::countNonZero(flat.descriptors), 0);
  const auto textured = colourSift(texturedColourImage(cv::Size(64, 64), 3), ColourSiftKind::Rgb, DenseSiftParams{});
  for (int c = 0; c < 3; ++c)
    EXPECT_GT(cv::countNonZero(textured.descriptors.colRange(c * kSiftLength, (c + 1) * kSiftLength)), 64 * 30) << c;
}

// van de Sande et al. 2010, Table 1: both descriptors are invariant to a light intensity change
// (a global gain); only RGB-SIFT is invariant to a light colour change (a gain per channel).
TEST(ColourSift, GlobalGainInvarianceAndOpponentColourSensitivity) {
  const cv::Size size(160, 120);
  const MultispectralImage base = texturedColourImage(size, 11);
  const auto points = interiorGrid(size, 20, 10);
  const DenseSiftParams p{8, 24.0};
  const MultispectralImage darker = withChannelGains(base, 0.6, 0.6, 0.6);
  const MultispectralImage tinted = withChannelGains(base, 0.4, 1.0, 0.7);
  for (const ColourSiftKind kind : {ColourSiftKind::Rgb, ColourSiftKind::Opponent}) {
    const cv::Mat a = colourSift(base, kind, points, p).descriptors;
    const cv::Mat b = colourSift(darker, kind, points, p).descriptors;
    for (int c = 0; c < 3; ++c) EXPECT_GT(meanBlockCosine(a, b, c), 0.99) << colourSiftName(kind) << " channel " << c;
  }
  const cv::Mat rgb = colourSift(base, ColourSiftKind::Rgb, points, p).descriptors;
  const cv::Mat rgbTinted = colourSift(tinted, ColourSiftKind::Rgb, points, p).descriptors;
  for (int c = 0; c < 3; ++c) EXPECT_GT(meanBlockCosine(rgb, rgbTinted, c), 0.99) << "rgb-sift channel " << c;
  const cv::Mat opp = colourSift(base, ColourSiftKind::Opponent, points, p).descriptors;
  const cv::Mat oppTinted = colourSift(tinted, ColourSiftKind::Opponent, points, p).descriptors;
  // O1 = R - G: with R scaled by 0.4 the channel's gradients follow G more than R — a different pattern.
  EXPECT_LT(meanBlockCosine(opp, oppTinted, 0), 0.95);
  EXPECT_LT(meanBlockCosine(opp, oppTinted, 1), 0.98);  // O2 = R + G - 2B
}

// Horizontal stripes (texture A) against isotropic blobs (texture B), 8 + 8 regions.
struct TwoTextureScene {
  MultispectralImage image;
  sylva::Segmentation regions;  // region r < 8: A, r >= 8: B
};

TwoTextureScene twoTextureScene(std::uint64_t seed) {
  const cv::Size size(256, 128);
  cv::Mat stripes(size, CV_32F), blobs = smoothNoise(size, 2.0, 0.2, 0.8, seed);
  const cv::Mat noise = smoothNoise(size, 1.0, -0.05, 0.05, seed + 7);
  const double phase = static_cast<double>(seed % 5);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) stripes.at<float>(y, x) = static_cast<float>(0.5 + 0.3 * std::sin(2 * CV_PI * (y + phase) / 9.0));
  stripes += noise;
  cv::Mat grey(size, CV_32F), labels(size, CV_32S);
  stripes.colRange(0, 128).copyTo(grey.colRange(0, 128));
  blobs.colRange(128, 256).copyTo(grey.colRange(128, 256));
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) labels.at<int>(y, x) = (x / 128) * 8 + (y / 64) * 4 + (x % 128) / 32;
  return {imageFromPlanes(grey, grey * 0.9, grey * 0.7), segmentationOf(labels)};
}

TEST(VisualVocabulary, SeparatesTwoSyntheticTextures) {
  const DenseSiftParams sift{4, 16.0};
  const TwoTextureScene train = twoTextureScene(1), test = twoTextureScene(2);
  for (const ColourSiftKind kind : {ColourSiftKind::Rgb, ColourSiftKind::Opponent}) {
    const RegionDescriptors d = regionColourSift(train.image, train.regions, kind, sift);
    VocabularyParams vp;
    vp.words = 12;
    const VisualVocabulary vocabulary = VisualVocabulary::learn(d.sift.descriptors, kind, sift, vp);
    const RegionWordHistograms h = regionWordHistograms(test.image, test.regions, vocabulary);
    ASSERT_EQ(h.histograms.count, 16);
    double intra = 0, inter = 0;
    int nIntra = 0, nInter = 0;
    for (int r = 0; r < 16; ++r) {
      ASSERT_TRUE(h.hasWords(r));
      double nearestSame = 1e9, nearestOther = 1e9;
      for (int s = 0; s < 16; ++s) {
        if (s == r) continue;
        const double dist = l1Distance(h.histograms.row(r), h.histograms.row(s), vocabulary.words());
        const bool same = (r < 8) == (s < 8);
        (same ? nearestSame : nearestOther) = std::min(same ? nearestSame : nearestOther, dist);
        (same ? intra : inter) += dist;
        ++(same ? nIntra : nInter);
      }
      EXPECT_LT(nearestSame, nearestOther) << colourSiftName(kind) << " region " << r;
    }
    EXPECT_LT(intra / nIntra, 0.5 * (inter / nInter)) << colourSiftName(kind);
  }
}

VisualVocabulary smallVocabulary(ColourSiftKind kind, int words) {
  const MultispectralImage image = texturedColourImage(cv::Size(96, 96), 5);
  const DenseSiftParams sift{6, 18.0};
  VocabularyParams vp;
  vp.words = words;
  return VisualVocabulary::learn(colourSift(image, kind, sift).descriptors, kind, sift, vp);
}

TEST(VisualVocabulary, JsonRoundTripIsExact) {
  const VisualVocabulary v = smallVocabulary(ColourSiftKind::Opponent, 10);
  const nlohmann::json doc = v.toJson();
  EXPECT_EQ(doc.at("kind"), "sylva-visual-vocabulary");
  EXPECT_EQ(doc.at("descriptor"), "opponent-sift");
  EXPECT_EQ(doc.at("words"), 10);
  const VisualVocabulary back = VisualVocabulary::fromJson(nlohmann::json::parse(doc.dump()), "vocab.json");
  EXPECT_EQ(back.kind(), ColourSiftKind::Opponent);
  EXPECT_EQ(back.words(), 10);
  EXPECT_EQ(back.siftParams().step, 6);
  EXPECT_EQ(back.siftParams().patchSize, 18.0);
  ASSERT_EQ(back.centres().size(), v.centres().size());
  EXPECT_EQ(cv::norm(back.centres(), v.centres(), cv::NORM_INF), 0.0);
  EXPECT_EQ(back.toJson().dump(), doc.dump());
  // Learned centres are multiples of 1/16 (short decimals in the document).
  cv::Mat sixteenths = v.centres() * 16.0, rounded;
  sixteenths.convertTo(rounded, CV_32S);
  rounded.convertTo(rounded, CV_32F);
  EXPECT_EQ(cv::norm(sixteenths, rounded, cv::NORM_INF), 0.0);
}

TEST(VisualVocabulary, MismatchedOrBrokenDocumentsAreRefusedNamingBoth) {
  const VisualVocabulary v = smallVocabulary(ColourSiftKind::Rgb, 8);
  EXPECT_EQ(errorOf([&] { v.requireCompatible(ColourSiftKind::Rgb, 100, "model.json"); }),
            "model.json: vocabulary has 8 words, model expects 100");
  EXPECT_EQ(errorOf([&] { v.requireCompatible(ColourSiftKind::Opponent, 8, "model.json"); }),
            "model.json: vocabulary is rgb-sift, model expects opponent-sift");
  EXPECT_EQ(errorOf([&] { v.requireCompatible(ColourSiftKind::Rgb, 8, "model.json"); }), "no error");

  const nlohmann::json good = v.toJson();
  const auto broken = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json doc = good;
    edit(doc);
    return errorOf([&] { VisualVocabulary::fromJson(doc, "v.json"); });
  };
  EXPECT_NE(broken([](nlohmann::json& d) { d["descriptor"] = "hog"; }).find("unknown descriptor \"hog\""), std::string::npos);
  EXPECT_NE(broken([](nlohmann::json& d) { d["words"] = 9; }).find("9 words but 8 centres"), std::string::npos);
  EXPECT_NE(broken([](nlohmann::json& d) { d["version"] = 2; }).find("version 2 is not supported"), std::string::npos);
  EXPECT_NE(broken([](nlohmann::json& d) { d["kind"] = "sylva-fusion-model"; }).find("not a visual vocabulary"), std::string::npos);
  EXPECT_NE(broken([](nlohmann::json& d) { d["dimensions"] = 128; }).find("128 dimensions, expected 384"), std::string::npos);
  EXPECT_NE(broken([](nlohmann::json& d) { d["centres"][3].erase(0); }).find("centre 3 does not hold 384"), std::string::npos);
  EXPECT_NE(broken([](nlohmann::json& d) { d["centres"][1][5] = "x"; }).find("centre 1 value 5"), std::string::npos);
  EXPECT_NE(broken([](nlohmann::json& d) { d["sift"]["step"] = 0; }).find("sift.step"), std::string::npos);
  EXPECT_NE(broken([](nlohmann::json& d) { d.erase("centres"); }).find("no \"centres\""), std::string::npos);
  EXPECT_NE(errorOf([] { VisualVocabulary::fromJson(nlohmann::json::array(), "v.json"); }).find("not a JSON object"),
            std::string::npos);
}

TEST(VisualVocabulary, LearningRefusesBadInput) {
  const DenseSiftParams sift;
  VocabularyParams vp;
  vp.words = 10;
  EXPECT_THROW(VisualVocabulary::learn(cv::Mat::zeros(5, kColourSiftLength, CV_32F), ColourSiftKind::Rgb, sift, vp), sylva::Error);
  EXPECT_THROW(VisualVocabulary::learn(cv::Mat::zeros(50, 128, CV_32F), ColourSiftKind::Rgb, sift, vp), sylva::Error);
  cv::Mat nan = cv::Mat::zeros(50, kColourSiftLength, CV_32F);
  nan.at<float>(3, 3) = std::nanf("");
  EXPECT_THROW(VisualVocabulary::learn(nan, ColourSiftKind::Rgb, sift, vp), sylva::Error);
  vp.words = 1;
  EXPECT_THROW(vp.validate(), sylva::Error);
}

// A training set of identical descriptors (e.g. only flat sky) has fewer distinct rows than k:
// learning still gives k finite centres, all at that descriptor, and every row gets word 0.
TEST(VisualVocabulary, IdenticalDescriptorsGiveFiniteCentres) {
  VocabularyParams vp;
  vp.words = 8;
  const cv::Mat same(40, kColourSiftLength, CV_32F, cv::Scalar(3.0));
  const VisualVocabulary v = VisualVocabulary::learn(same, ColourSiftKind::Rgb, DenseSiftParams{}, vp);
  ASSERT_EQ(v.words(), 8);
  EXPECT_TRUE(cv::checkRange(v.centres()));
  EXPECT_EQ(cv::norm(v.centres(), cv::Mat(8, kColourSiftLength, CV_32F, cv::Scalar(3.0)), cv::NORM_INF), 0.0);
  for (const int w : v.assign(same)) EXPECT_EQ(w, 0);
}

// The blocked matrix-product assignment is the nearest centre: equal to the per-pair reference,
// or — where float rounding of |c|² - 2 d·c flips a near-tie — a centre at the same distance.
TEST(VisualVocabulary, AssignmentIsTheNearestWord) {
  const VisualVocabulary v = smallVocabulary(ColourSiftKind::Rgb, 16);
  const cv::Mat d = colourSift(texturedColourImage(cv::Size(200, 150), 9), ColourSiftKind::Rgb, DenseSiftParams{4, 18.0}).descriptors;
  ASSERT_GT(d.rows, 1000);
  const std::vector<int> fast = v.assign(d), naive = v.assignNaive(d);
  int differ = 0;
  for (int i = 0; i < d.rows; ++i) {
    if (fast[static_cast<std::size_t>(i)] == naive[static_cast<std::size_t>(i)]) continue;
    ++differ;
    const double a = cv::norm(d.row(i), v.centres().row(fast[static_cast<std::size_t>(i)]), cv::NORM_L2SQR);
    const double b = cv::norm(d.row(i), v.centres().row(naive[static_cast<std::size_t>(i)]), cv::NORM_L2SQR);
    EXPECT_NEAR(a, b, 1e-4 * b) << i;
  }
  EXPECT_LE(differ, d.rows / 1000);
}

TEST(RegionWords, EveryNonEmptyRegionGetsAWordAndAnEmptyOneIsFlagged) {
  const MultispectralImage image = texturedColourImage(cv::Size(64, 48), 21);
  cv::Mat labels(image.size(), CV_32S, cv::Scalar(0));
  labels.at<int>(10, 10) = 1;                                  // one pixel, off the grid (4 + 8i)
  labels(cv::Rect(40, 30, 3, 3)).setTo(cv::Scalar(3));         // 3 x 3 between grid points
  labels(cv::Rect(0, 40, 64, 8)).setTo(cv::Scalar(-1));        // no region
  sylva::Segmentation regions;
  regions.labels = labels;
  regions.count = 5;  // region 2 and region 4 have no pixel
  const VisualVocabulary v = smallVocabulary(ColourSiftKind::Opponent, 6);
  const RegionWordHistograms h = regionWordHistograms(image, regions, v);
  ASSERT_EQ(h.histograms.count, 5);
  ASSERT_EQ(h.histograms.bins, 6);
  EXPECT_EQ(h.keypoints[1], 1);
  EXPECT_EQ(h.keypoints[3], 1);
  EXPECT_FALSE(h.hasWords(2));
  EXPECT_FALSE(h.hasWords(4));
  for (const int r : {0, 1, 3}) {
    double sum = 0;
    for (const float x : h.histograms.histogram(r)) sum += x;
    EXPECT_NEAR(sum, 1.0, 1e-6) << r;
  }
  for (const int r : {2, 4})
    for (const float x : h.histograms.histogram(r)) EXPECT_EQ(x, 0.0f) << r;
  // The 3 x 3 region's keypoint is its centre pixel (41, 31).
  const RegionDescriptors d = regionColourSift(image, regions, ColourSiftKind::Opponent, v.siftParams());
  int found = 0;
  for (std::size_t i = 0; i < d.region.size(); ++i)
    if (d.region[i] == 3) {
      EXPECT_EQ(d.sift.points[i], cv::Point2f(41, 31));
      ++found;
    }
  EXPECT_EQ(found, 1);
}

TEST(RegionWords, BadRegionsAndMismatchedDescriptorsAreRefused) {
  const MultispectralImage image = texturedColourImage(cv::Size(32, 32), 4);
  const VisualVocabulary v = smallVocabulary(ColourSiftKind::Rgb, 4);
  sylva::Segmentation wrongSize = segmentationOf(cv::Mat(16, 16, CV_32S, cv::Scalar(0)));
  EXPECT_THROW(regionWordHistograms(image, wrongSize, v), sylva::Error);
  sylva::Segmentation tooFew = segmentationOf(cv::Mat(32, 32, CV_32S, cv::Scalar(0)));
  tooFew.labels.at<int>(5, 5) = 3;  // label 3 with count 1
  tooFew.count = 1;
  EXPECT_THROW(regionWordHistograms(image, tooFew, v), sylva::Error);
  const sylva::Segmentation one = segmentationOf(cv::Mat(32, 32, CV_32S, cv::Scalar(0)));
  const RegionDescriptors opponent = regionColourSift(image, one, ColourSiftKind::Opponent, v.siftParams());
  EXPECT_NE(errorOf([&] { regionWordHistograms(opponent, v); }).find("descriptors are opponent-sift, vocabulary is rgb-sift"),
            std::string::npos);
}

TEST(RegionWords, ResultsAreIdenticalForAnyThreadCount) {
  const TwoTextureScene scene = twoTextureScene(3);
  const DenseSiftParams sift{4, 16.0};
  VocabularyParams vp;
  vp.words = 20;
  const int before = cv::getNumThreads();
  std::vector<cv::Mat> descriptors, centres;
  std::vector<std::vector<float>> histograms;
  for (const int threads : {1, 2, 4}) {
    cv::setNumThreads(threads);
    const RegionDescriptors d = regionColourSift(scene.image, scene.regions, ColourSiftKind::Opponent, sift);
    const VisualVocabulary v = VisualVocabulary::learn(d.sift.descriptors, ColourSiftKind::Opponent, sift, vp);
    descriptors.push_back(d.sift.descriptors);
    centres.push_back(v.centres());
    histograms.push_back(regionWordHistograms(d, v).histograms.values);
  }
  cv::setNumThreads(before);
  for (std::size_t i = 1; i < descriptors.size(); ++i) {
    EXPECT_EQ(cv::norm(descriptors[i], descriptors[0], cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(cv::norm(centres[i], centres[0], cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(histograms[i], histograms[0]) << i;
  }
}

// ---- CamVid (../shared/data/camvid): classes by words per region ------------------------------
// Regions: the pixels of one class inside a 40 x 40 tile, when that class covers at least half
// of the tile (truth regions: the test is about the descriptor, not the segmentation). Vocabulary
// and per-class models (mean histograms, eq. 4.1) from 8 frames of sequences 0001TP and 0016E5;
// test regions from 8 frames of sequence 0006R0, another drive. Rule: for a pair of classes, the
// one whose model has the larger histogram intersection (eq. 4.5); score: balanced accuracy.
constexpr int kCamvidBuilding = 1, kCamvidRoad = 3, kCamvidTree = 5;
constexpr int kCamvidClasses[] = {kCamvidBuilding, kCamvidRoad, kCamvidTree};

struct CamvidRegions {
  MultispectralImage image;
  sylva::Segmentation regions;
  std::vector<int> cls;  // per region: its CamVid class id
};

CamvidRegions camvidRegions(const std::string& name) {
  const auto dir = sylva::test::dataPath("camvid");
  const cv::Mat bgr = cv::imread((dir / "train" / name).string(), cv::IMREAD_COLOR);
  const cv::Mat truth = cv::imread((dir / "trainannot" / name).string(), cv::IMREAD_UNCHANGED);
  CamvidRegions out;
  if (bgr.empty() || truth.size() != bgr.size() || truth.type() != CV_8UC1) return out;
  std::vector<cv::Mat> planes;
  cv::split(bgr, planes);
  out.image = MultispectralImage(bgr.size(), 255.0);
  out.image.setBand(Band::Blue, planes[0]);
  out.image.setBand(Band::Green, planes[1]);
  out.image.setBand(Band::Red, planes[2]);
  cv::Mat labels(bgr.size(), CV_32S, cv::Scalar(-1));
  const int tile = 40;
  for (int ty = 0; ty + tile <= bgr.rows; ty += tile)
    for (int tx = 0; tx + tile <= bgr.cols; tx += tile) {
      const cv::Rect box(tx, ty, tile, tile);
      for (const int c : kCamvidClasses) {
        const cv::Mat is = truth(box) == c;
        if (cv::countNonZero(is) * 2 < tile * tile) continue;
        labels(box).setTo(cv::Scalar(out.regions.count), is);
        out.cls.push_back(c);
        ++out.regions.count;
      }
    }
  out.regions.labels = labels;
  return out;
}

std::vector<std::string> camvidFrames(const std::string& sequence, int every, int count) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(sylva::test::dataPath("camvid") / "train"))
    if (entry.path().filename().string().rfind(sequence, 0) == 0) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  std::vector<std::string> picked;
  for (std::size_t i = 0; i < names.size() && static_cast<int>(picked.size()) < count; i += static_cast<std::size_t>(every))
    picked.push_back(names[i]);
  return picked;
}

struct CamvidScores {
  double treeVsBuilding = 0, roadVsBuilding = 0;
};

// Balanced accuracy of the nearest-model rule on held-out regions, for two class pairs.
CamvidScores camvidBalancedAccuracies(ColourSiftKind kind) {
  const DenseSiftParams sift;
  VocabularyParams vp;
  vp.maxDescriptors = 8000;  // k-means sample: keeps the test at seconds
  std::vector<CamvidRegions> train, test;
  for (const std::string& name : camvidFrames("0001TP", 8, 4)) train.push_back(camvidRegions(name));
  for (const std::string& name : camvidFrames("0016E5", 25, 4)) train.push_back(camvidRegions(name));
  for (const std::string& name : camvidFrames("0006R0", 6, 8)) test.push_back(camvidRegions(name));
  std::vector<RegionDescriptors> trainDescriptors;
  cv::Mat pooled;
  for (const CamvidRegions& f : train) {
    if (f.regions.count == 0) continue;
    RegionDescriptors d = regionColourSift(f.image, f.regions, kind, sift);
    for (int i = 0; i < d.sift.descriptors.rows; ++i)
      if (d.region[static_cast<std::size_t>(i)] >= 0) pooled.push_back(d.sift.descriptors.row(i));
    trainDescriptors.push_back(std::move(d));
  }
  const VisualVocabulary vocabulary = VisualVocabulary::learn(pooled, kind, sift, vp);
  std::map<int, std::vector<std::vector<float>>> perClass;
  std::size_t used = 0;
  for (const CamvidRegions& f : train) {
    if (f.regions.count == 0) continue;
    const RegionWordHistograms h = regionWordHistograms(trainDescriptors[used++], vocabulary);
    for (int r = 0; r < h.histograms.count; ++r)
      if (h.hasWords(r)) perClass[f.cls[static_cast<std::size_t>(r)]].push_back(h.histograms.histogram(r));
  }
  std::map<int, std::vector<float>> model;
  for (const int c : kCamvidClasses) {
    EXPECT_GE(perClass[c].size(), 20u) << c;
    if (perClass[c].empty()) return {};
    model[c] = histogramModel(perClass[c]);
  }
  std::vector<std::pair<int, std::vector<float>>> held;  // (class, histogram)
  for (const CamvidRegions& f : test) {
    if (f.regions.count == 0) continue;
    const RegionWordHistograms h = regionWordHistograms(f.image, f.regions, vocabulary);
    for (int r = 0; r < h.histograms.count; ++r)
      if (h.hasWords(r)) held.emplace_back(f.cls[static_cast<std::size_t>(r)], h.histograms.histogram(r));
  }
  const auto balanced = [&](int a, int b) {
    int correct[2] = {0, 0}, total[2] = {0, 0};
    for (const auto& [c, x] : held) {
      if (c != a && c != b) continue;
      const int actual = c == a ? 0 : 1;
      const int predicted = histogramIntersection(x, model[a]) >= histogramIntersection(x, model[b]) ? 0 : 1;
      ++total[actual];
      correct[actual] += predicted == actual;
    }
    EXPECT_GE(total[0], 20) << a;
    EXPECT_GE(total[1], 20) << b;
    if (total[0] == 0 || total[1] == 0) return 0.0;
    const double score = 0.5 * (static_cast<double>(correct[0]) / total[0] + static_cast<double>(correct[1]) / total[1]);
    std::printf("camvid %s: class %d vs %d balanced accuracy %.3f (%d + %d held-out regions)\n",
                std::string(colourSiftName(kind)).c_str(), a, b, score, total[0], total[1]);
    return score;
  };
  return {balanced(kCamvidTree, kCamvidBuilding), balanced(kCamvidRoad, kCamvidBuilding)};
}

TEST(RegionWordsCamvid, WordsSeparateTreeFromBuildingAndRoadFromBuilding) {
  SYLVA_REQUIRE_DATA("camvid");
  for (const ColourSiftKind kind : {ColourSiftKind::Rgb, ColourSiftKind::Opponent}) {
    const CamvidScores s = camvidBalancedAccuracies(kind);
    // Chance is 0.5; measured 0.69–0.74 (docs/methods.md "visual words (ch. 9)").
    EXPECT_GT(s.treeVsBuilding, 0.62) << colourSiftName(kind);
    EXPECT_GT(s.roadVsBuilding, 0.62) << colourSiftName(kind);
  }
}

}  // namespace
