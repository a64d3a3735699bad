// The shipped synthetic parameter files (data/params/spreading_synthetic.json: sun + sky only;
// spreading_synthetic_led.json: with the active 870 nm source), learned with `sylva train
// spreading` on synth v1 scenes of seeds 1001–1020, on freshly generated scenes of other seeds
// (two per lighting group and light set-up). Floors come from the baseline in the same run: the
// learned spreading detector must not be behind NDVI >= 0.3 (the index rule it competes with) by
// more than 0.02 mean pixel IoU, and must have a lower mean false-positive rate than NDVI. The lighting check must
// call every good-light scene Good and every shining / shadow scene Harsh (docs/methods.md).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <vector>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/synth/scene.hpp"
#include "sylva/synth/scene_writer.hpp"
#include "sylva/io/labelled_images.hpp"
#include "sylva/vegetation/spreading_detector.hpp"
#include "sylva/vegetation/spreading_training.hpp"
#include "test_data.hpp"

namespace sylva::vegetation {
namespace {

struct Counts {
  double tp = 0, fp = 0, fn = 0, tn = 0;
  double iou() const { return tp + fp + fn > 0 ? tp / (tp + fp + fn) : 1.0; }
};

Counts count(const cv::Mat& mask, const cv::Mat& truth) {
  Counts c;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const bool p = mask.at<unsigned char>(y, x) != 0, t = truth.at<unsigned char>(y, x) != 0;
      c.tp += p && t;
      c.fp += p && !t;
      c.fn += !p && t;
      c.tn += !p && !t;
    }
  return c;
}

void checkParamsFile(const std::string& file, bool activeNir) {
  const SpreadingParams params = loadSpreadingParams(test::sourceDir() / "data/params" / file);
  const SpreadingDetector det(params);
  double iouSpread = 0, iouNdvi = 0, fprSpread = 0, fprNdvi = 0;
  int n = 0;
  for (synth::Lighting l : synth::allLightings()) {
    for (std::uint64_t seed : {50001u, 50002u}) {  // disjoint from training (1001–1020) and the study (1–100)
      synth::SceneParams sp;
      sp.width = 240;
      sp.height = 180;
      sp.seed = seed;
      sp.lighting = l;
      sp.activeNir = activeNir;
      const synth::Scene scene = synth::generateScene(sp);
      const SpreadingResult r = det.detect(scene.image);
      const cv::Mat ndvi = spectral::computeIndex(spectral::IndexKind::Ndvi, scene.image);
      cv::Mat ndviMask = ndvi >= 0.3f;  // NaN compares false: never vegetation
      const Counts s = count(r.mask, scene.vegetationMask), b = count(ndviMask, scene.vegetationMask);
      iouSpread += s.iou();
      iouNdvi += b.iou();
      fprSpread += s.fp / std::max(1.0, s.fp + s.tn);
      fprNdvi += b.fp / std::max(1.0, b.fp + b.tn);
      ++n;
      const std::string name(synth::lightingName(l));
      if (l == synth::Lighting::Good) {
        EXPECT_EQ(r.lighting, Lighting::Good) << file << " seed " << seed;
      }
      if (l == synth::Lighting::Shining || l == synth::Lighting::Shadow) {
        EXPECT_EQ(r.lighting, Lighting::Harsh) << file << " " << name << " seed " << seed;
      }
    }
  }
  iouSpread /= n, iouNdvi /= n, fprSpread /= n, fprNdvi /= n;
  std::printf("%s: mean pixel IoU spreading %.3f, NDVI >= 0.3 %.3f; mean FP rate %.3f vs %.3f\n", file.c_str(),
              iouSpread, iouNdvi, fprSpread, fprNdvi);
  // Measured (docs/benchmarks.md): on synthetic scenes the learned spreading ties NDVI >= 0.3 in
  // pixel IoU (the truth's dry plants, NDVI 0.07–0.2, are out of reach of both) and makes fewer
  // false positives. The floor: not behind NDVI by more than 0.02 IoU (the spread of the two
  // over 10 scenes), and strictly fewer false positives on average.
  EXPECT_GE(iouSpread, iouNdvi - 0.02) << file << ": spreading mean IoU " << iouSpread << " vs NDVI >= 0.3 " << iouNdvi;
  EXPECT_LT(fprSpread, fprNdvi) << file << ": spreading mean FP rate " << fprSpread << " vs NDVI " << fprNdvi;
}

TEST(SpreadingSynthetic, LearnedSunParametersMatchNdviWithFewerFalsePositives) { checkParamsFile("spreading_synthetic.json", false); }

TEST(SpreadingSynthetic, LearnedLedParametersMatchNdviWithFewerFalsePositives) {
  checkParamsFile("spreading_synthetic_led.json", true);
}

// learnSpreadingThresholds on dataset items (loaded, prepared and scored in parallel) gives the
// same result for 1 and 2 threads, and equals the prepared-inputs overload run serially.
// A 96 x 64 synthetic scene: big enough for several superpixels, small enough for many candidates.
synth::Scene smallScene(std::uint64_t seed, synth::Lighting lighting) {
  synth::SceneParams sp;
  sp.width = 96;
  sp.height = 64;
  sp.seed = seed;
  sp.lighting = lighting;
  return synth::generateScene(sp);
}

TEST(SpreadingThresholdLearning, ItemsRunIsThreadCountIndependent) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sylva_spreading_learning_items";
  std::filesystem::remove_all(dir);
  std::vector<io::DatasetItem> items;
  std::vector<SpreadingInputs> prepared;
  std::vector<cv::Mat> truths;
  SpreadingParams p;
  const SpreadingDetector det(p);
  int k = 0;
  for (synth::Lighting l : {synth::Lighting::Good, synth::Lighting::Shadow, synth::Lighting::Shining}) {
    const synth::Scene scene = smallScene(60001, l);
    items.push_back(synth::writeScene(scene, dir, "s" + std::to_string(k++)));
    prepared.push_back(det.prepare(scene.image));
    truths.push_back(scene.vegetationMask);
  }
  ThresholdLearningOptions o;
  o.tauUp = {0.4, 0.6};
  o.tauLow = {0.2, 0.35};
  o.etaUp = {0.961};
  o.etaLow = {0.9};
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  const ThresholdLearningResult a = learnSpreadingThresholds(io::labelledImages(items), p, o);
  cv::setNumThreads(2);
  const ThresholdLearningResult b = learnSpreadingThresholds(io::labelledImages(items), p, o);
  cv::setNumThreads(saved);
  const ThresholdLearningResult c = learnSpreadingThresholds(prepared, truths, p, o);
  ASSERT_EQ(a.candidates.size(), 8u);
  ASSERT_EQ(b.candidates.size(), a.candidates.size());
  ASSERT_EQ(c.candidates.size(), a.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].meanIou, b.candidates[i].meanIou) << i;
    EXPECT_EQ(a.candidates[i].tpRate, b.candidates[i].tpRate) << i;
    EXPECT_EQ(a.candidates[i].meanIou, c.candidates[i].meanIou) << i;
  }
  EXPECT_EQ(a.best.tauUp, b.best.tauUp);
  EXPECT_EQ(a.best.tauLow, b.best.tauLow);
  EXPECT_EQ(a.lighting, b.lighting);
  EXPECT_EQ(a.lighting, c.lighting);
  std::filesystem::remove_all(dir);
}

// The learners take labelled images from memory as well as from a dataset (no files involved), and
// a truth mask of the wrong size names the sample.
TEST(SpreadingThresholdLearning, InMemorySamplesMatchPreparedInputs) {
  std::vector<LabelledImage> samples;
  std::vector<SpreadingInputs> prepared;
  std::vector<cv::Mat> truths;
  SpreadingParams p;
  const SpreadingDetector det(p);
  for (synth::Lighting l : {synth::Lighting::Good, synth::Lighting::Shining}) {
    const synth::Scene scene = smallScene(60011, l);
    samples.push_back({"scene" + std::to_string(samples.size()), scene.image, scene.vegetationMask});
    prepared.push_back(det.prepare(scene.image));
    truths.push_back(scene.vegetationMask);
  }
  ThresholdLearningOptions o;
  o.tauUp = {0.4, 0.6};
  o.tauLow = {0.2, 0.35};
  o.tryMndvi = false;
  const ThresholdLearningResult a = learnSpreadingThresholds(LabelledImages::of(samples), p, o);
  const ThresholdLearningResult c = learnSpreadingThresholds(prepared, truths, p, o);
  ASSERT_EQ(a.candidates.size(), c.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) EXPECT_EQ(a.candidates[i].meanIou, c.candidates[i].meanIou) << i;
  // Small superpixels, so that adjacent vegetation nodes exist on these small scenes.
  SpreadingParams fine = p;
  fine.segmentation.k = 20;
  fine.segmentation.minSize = 8;
  const WeightLearningResult w = learnSpreadingWeights(LabelledImages::of(samples), fine);
  EXPECT_GT(w.positives, 0u);
  EXPECT_GT(w.negatives, 0u);
  samples[1].truth = cv::Mat(8, 8, CV_8UC1, cv::Scalar(0));
  try {
    (void)learnSpreadingWeights(LabelledImages::of(samples), fine);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "scene1");
  }
  samples[1].truth = cv::Mat();
  EXPECT_THROW((void)learnSpreadingThresholds(LabelledImages::of(samples), p, o), Error);
}

}  // namespace
}  // namespace sylva::vegetation
