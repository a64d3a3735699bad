// The ch. 9 terrain classifier on real data, 2D-only path: CamVid (the dissertation's six classes
// minus trunk, which CamVid lacks), trained on six frames and scored per pixel on three others of
// other clips' parts (frames at least 30 s from every training frame of their clip). Asserted: per-class IoU
// floors for sky, vegetation and road and a mean IoU well above what a majority guess gives (0 for
// every class but road), and the model document round trip
// (same predictions, so the SIFT vocabularies round-trip) and its refusals (other classes, other
// HSV bin count, another vocabulary size, another format).
#include <gtest/gtest.h>

#include <cstdio>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/eval/multiclass_metrics.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/terrain/terrain_classifier.hpp"
#include "test_data.hpp"

namespace sylva::terrain {
namespace {

TerrainTruth camvidTruth(const Frame& f, const LabelGrouping& g) {
  TerrainTruth t;
  const cv::Mat& ids = f.camera()->truth->classes;
  t.pixelClasses = cv::Mat(ids.size(), CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x) {
      const int c = g.classOf(ids.at<std::uint8_t>(y, x));
      if (c >= 0) t.pixelClasses.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(c);
    }
  return t;
}

struct CamVidSplit {
  std::vector<Frame> train, test;
  std::vector<TerrainTruth> trainTruth, testTruth;
};

CamVidSplit camvidSplit() {
  const io::FrameDataset ds = io::openFrameDataset("camvid:" + test::dataPath("camvid").string());
  const LabelGrouping g = io::builtinGrouping("camvid-terrain");
  const std::vector<std::string> train = {"train/0001TP_006690", "train/0006R0_f01890", "train/0006R0_f02430",
                                          "train/0016E5_00420",  "train/0016E5_01440",  "train/0016E5_05340"};
  const std::vector<std::string> test = {"train/0001TP_008490", "train/0006R0_f03570", "train/0016E5_07920"};
  CamVidSplit s;
  for (const io::FrameItem& item : ds.items) {
    const bool tr = std::find(train.begin(), train.end(), item.id) != train.end();
    const bool te = std::find(test.begin(), test.end(), item.id) != test.end();
    if (!tr && !te) continue;
    Frame f = io::loadFrame(ds, item);
    TerrainTruth t = camvidTruth(f, g);
    (tr ? s.train : s.test).push_back(std::move(f));
    (tr ? s.trainTruth : s.testTruth).push_back(std::move(t));
  }
  return s;
}

TerrainParams fastParams() {
  TerrainParams p;
  p.learner = TerrainLearner::MultiClass;
  p.grid.log2C = {1, 5, 2};
  p.grid.log2Gamma = {-5, -1, 2};
  return p;
}

eval::MulticlassConfusion score(const TerrainClassifier& m, const CamVidSplit& s) {
  eval::MulticlassConfusion c(terrainClassNames());
  for (std::size_t i = 0; i < s.test.size(); ++i) {
    const TerrainResult r = m.classify(s.test[i]);
    for (int y = 0; y < r.classes.rows; ++y)
      for (int x = 0; x < r.classes.cols; ++x) {
        const int t = s.testTruth[i].pixelClasses.at<std::uint8_t>(y, x);
        if (t < 7 && r.classes.at<std::uint8_t>(y, x) < 7) c.add(t, r.classes.at<std::uint8_t>(y, x));
      }
  }
  return c;
}

TEST(TerrainCamVid, TwoDimensionalPathBeatsFloorsAndRoundTrips) {
  SYLVA_REQUIRE_DATA("camvid");
  const CamVidSplit s = camvidSplit();
  ASSERT_EQ(s.train.size(), 6u);
  ASSERT_EQ(s.test.size(), 3u);
  const TerrainClassifier m = TerrainClassifier::train(s.train, s.trainTruth, fastParams());
  EXPECT_FALSE(m.uses3d());
  const eval::MulticlassConfusion c = score(m, s);
  double miou = 0;
  int present = 0;
  for (int k = 0; k < c.classCount(); ++k) {
    std::printf("camvid %-14s precision %.3f recall %.3f iou %.3f support %llu\n", c.classNames()[k].c_str(),
                c.precision(k), c.recall(k), c.iou(k), static_cast<unsigned long long>(c.truthCount(k)));
    if (c.truthCount(k) > 0) {
      miou += c.iou(k);
      ++present;
    }
  }
  miou /= present;
  std::printf("camvid mean IoU %.3f, balanced accuracy %.3f\n", miou, c.balancedAccuracy());
  // Floors against the majority guess (every pixel road: road IoU 0.33, every other class 0,
  // mean IoU 0.06 over the six classes present).
  EXPECT_GT(c.iou(3), 0.7);   // sky
  EXPECT_GT(c.iou(4), 0.4);   // vegetation
  EXPECT_GT(c.iou(5), 0.25);  // road
  EXPECT_GT(miou, 0.25);

  // Round trip: the document rebuilds a classifier with the same per-pixel answer.
  const nlohmann::json doc = m.toDocument();
  const TerrainClassifier back = TerrainClassifier::fromDocument(nlohmann::json::parse(doc.dump()), "m.json");
  const TerrainResult a = m.classify(s.test[0]), b = back.classify(s.test[0]);
  EXPECT_EQ(cv::countNonZero(a.classes != b.classes), 0);
  // Refusals name both sides.
  nlohmann::json other = doc;
  other["classes"][0] = "tree_trunk";
  try {
    (void)TerrainClassifier::fromDocument(other, "m.json");
    ADD_FAILURE() << "other classes accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tree_trunk"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wall_building"), std::string::npos) << e.what();
  }
  nlohmann::json bins = doc;
  bins["hsv_bins"] = 100;
  try {
    (void)TerrainClassifier::fromDocument(bins, "m.json");
    ADD_FAILURE() << "other bin count accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("100"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("240"), std::string::npos) << e.what();
  }
  // A model whose vocabulary size is not its parameters' (another vocabulary) is refused, naming both.
  nlohmann::json vocab = doc;
  vocab["params"]["siftWords"] = 100;
  try {
    (void)TerrainClassifier::fromDocument(vocab, "m.json");
    ADD_FAILURE() << "other vocabulary size accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("200"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("100"), std::string::npos) << e.what();
  }
  EXPECT_EQ(doc["vocabularies"].size(), 2u);
  EXPECT_EQ(doc["vocabularies"][0]["words"], 200);
  nlohmann::json fusion = doc;
  fusion["format"] = "sylva-fusion-model";
  EXPECT_THROW((void)TerrainClassifier::fromDocument(fusion, "m.json"), Error);
  nlohmann::json damaged = doc;
  damaged.erase("classifiers");
  EXPECT_THROW((void)TerrainClassifier::fromDocument(damaged, "m.json"), Error);
}

TEST(TerrainParams, ValidateNamesTheField) {
  TerrainParams p;
  p.blockPx = 1;
  try {
    p.validate();
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("terrain.blockPx"), std::string::npos) << e.what();
  }
  EXPECT_EQ(terrainClassNames().size(), 7u);
  EXPECT_EQ(terrainFeatureGroups(true).size(), 8u);
  EXPECT_EQ(terrainFeatureGroups(false),
            (std::vector<std::string>{"hi", "hq", "hwogf", "rgb_sift", "opponent_sift"}));
}

}  // namespace
}  // namespace sylva::terrain
