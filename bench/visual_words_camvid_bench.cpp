// visual_words_camvid_bench — how the grid step, the patch size and the vocabulary size k change
// the separation of CamVid classes by RGB-SIFT / opponent-SIFT words per region (the sweep of
// docs/methods.md "visual words (ch. 9)"). One benchmark per setting runs the whole protocol once:
//   regions   the pixels of one class (sky, building, road, tree) inside a 40 × 40 tile where the
//             class covers ≥ 50 % of the tile (truth regions: the descriptor is measured, not a
//             segmentation);
//   training  12 frames: sequence 0001TP every 5th (6), 0016E5 every 17th (6); the vocabulary is
//             learned on the descriptors of their regions, class models are mean histograms (eq. 4.1);
//   held out  16 frames of sequence 0006R0 (every 3rd), another drive;
//   rule      for a class pair, the model with the larger histogram intersection (eq. 4.5);
//   counters  balanced accuracy (chance 0.5) of tree/building, road/building, sky/tree, road/tree
//             and their mean; sift_ms = descriptor time per frame. The time column is the whole run.
// Usage: visual_words_camvid_bench [--benchmark_filter=...]   (SYLVA_DATA_DIR overrides the data
//        folder; every setting is skipped with a message when CamVid is absent).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sylva/features/visual_words.hpp"

namespace {

using namespace sylva::features;

std::filesystem::path camvidDir() {
  const char* env = std::getenv("SYLVA_DATA_DIR");
  return std::filesystem::path(env && *env ? env : SYLVA_DEFAULT_DATA_DIR) / "camvid";
}

constexpr int kSky = 0, kBuilding = 1, kRoad = 3, kTree = 5;

struct TileRegions {
  sylva::MultispectralImage image;
  sylva::Segmentation regions;
  std::vector<int> classOf;  // CamVid id per region
};

TileRegions tileRegions(const std::string& name) {
  const cv::Mat bgr = cv::imread((camvidDir() / "train" / name).string(), cv::IMREAD_COLOR);
  const cv::Mat truth = cv::imread((camvidDir() / "trainannot" / name).string(), cv::IMREAD_UNCHANGED);
  TileRegions t;
  if (bgr.empty() || truth.size() != bgr.size()) return t;
  std::vector<cv::Mat> bgrPlanes;
  cv::split(bgr, bgrPlanes);
  t.image = sylva::MultispectralImage(bgr.size(), 255.0);
  t.image.setBand(sylva::Band::Red, bgrPlanes[2]);
  t.image.setBand(sylva::Band::Green, bgrPlanes[1]);
  t.image.setBand(sylva::Band::Blue, bgrPlanes[0]);
  t.regions.labels = cv::Mat(bgr.size(), CV_32S, cv::Scalar(-1));
  constexpr int kTile = 40;
  for (int y = 0; y + kTile <= bgr.rows; y += kTile)
    for (int x = 0; x + kTile <= bgr.cols; x += kTile)
      for (const int c : {kSky, kBuilding, kRoad, kTree}) {
        const cv::Mat inTile = truth(cv::Rect(x, y, kTile, kTile)) == c;
        if (2 * cv::countNonZero(inTile) < kTile * kTile) continue;
        t.regions.labels(cv::Rect(x, y, kTile, kTile)).setTo(cv::Scalar(t.regions.count++), inTile);
        t.classOf.push_back(c);
      }
  return t;
}

std::vector<TileRegions> sequenceFrames(const std::string& sequence, std::size_t every, std::size_t count) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(camvidDir() / "train"))
    if (e.path().filename().string().rfind(sequence, 0) == 0) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::vector<TileRegions> frames;
  for (std::size_t i = 0; i < names.size() && frames.size() < count; i += every) frames.push_back(tileRegions(names[i]));
  return frames;
}

void BM_CamvidSeparation(benchmark::State& state, ColourSiftKind kind) {
  if (!std::filesystem::exists(camvidDir())) {
    state.SkipWithError(("dataset missing: " + camvidDir().string()).c_str());
    return;
  }
  const DenseSiftParams sift{static_cast<int>(state.range(0)), static_cast<double>(state.range(1))};
  VocabularyParams vocabularyParams;
  vocabularyParams.words = static_cast<int>(state.range(2));
  std::map<std::string, double> score;
  for (auto _ : state) {
    std::vector<TileRegions> train = sequenceFrames("0001TP", 5, 6), held = sequenceFrames("0006R0", 3, 16);
    for (TileRegions& f : sequenceFrames("0016E5", 17, 6)) train.push_back(std::move(f));
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<RegionDescriptors> trainWords, heldWords;
    cv::Mat pooled;
    for (const TileRegions& f : train) {
      trainWords.push_back(regionColourSift(f.image, f.regions, kind, sift));
      const RegionDescriptors& d = trainWords.back();
      for (int i = 0; i < d.sift.descriptors.rows; ++i)
        if (d.region[static_cast<std::size_t>(i)] >= 0) pooled.push_back(d.sift.descriptors.row(i));
    }
    for (const TileRegions& f : held) heldWords.push_back(regionColourSift(f.image, f.regions, kind, sift));
    state.counters["sift_ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
                                static_cast<double>(train.size() + held.size());
    const VisualVocabulary vocabulary = VisualVocabulary::learn(pooled, kind, sift, vocabularyParams);
    std::map<int, std::vector<std::vector<float>>> byClass;
    for (std::size_t f = 0; f < train.size(); ++f) {
      const RegionWordHistograms h = regionWordHistograms(trainWords[f], vocabulary);
      for (int r = 0; r < h.histograms.count; ++r)
        if (h.hasWords(r)) byClass[train[f].classOf[static_cast<std::size_t>(r)]].push_back(h.histograms.histogram(r));
    }
    std::map<int, std::vector<float>> model;
    for (const auto& [c, hs] : byClass) model[c] = histogramModel(hs);
    std::vector<std::pair<int, std::vector<float>>> test;
    for (std::size_t f = 0; f < held.size(); ++f) {
      const RegionWordHistograms h = regionWordHistograms(heldWords[f], vocabulary);
      for (int r = 0; r < h.histograms.count; ++r)
        if (h.hasWords(r)) test.emplace_back(held[f].classOf[static_cast<std::size_t>(r)], h.histograms.histogram(r));
    }
    const auto balancedAccuracy = [&](int a, int b) {
      double hits[2] = {0, 0}, seen[2] = {0, 0};
      for (const auto& [c, x] : test) {
        if ((c != a && c != b) || !model.count(a) || !model.count(b)) continue;
        const int truthIndex = c == a ? 0 : 1;
        const int chosen = histogramIntersection(x, model[a]) >= histogramIntersection(x, model[b]) ? 0 : 1;
        seen[truthIndex] += 1;
        hits[truthIndex] += chosen == truthIndex;
      }
      return seen[0] > 0 && seen[1] > 0 ? 0.5 * (hits[0] / seen[0] + hits[1] / seen[1]) : 0.0;
    };
    score["tree_building"] = balancedAccuracy(kTree, kBuilding);
    score["road_building"] = balancedAccuracy(kRoad, kBuilding);
    score["sky_tree"] = balancedAccuracy(kSky, kTree);
    score["road_tree"] = balancedAccuracy(kRoad, kTree);
  }
  double mean = 0;
  for (const auto& [name, value] : score) state.counters[name] = value, mean += value / 4.0;
  state.counters["mean"] = mean;
}

// Args: step, patch size (pixels), k — the rows of the docs' table.
void sweepSettings(benchmark::internal::Benchmark* b) {
  for (const int k : {25, 50, 100, 200}) b->Args({8, 24, k});
  for (const int k : {50, 100, 200}) b->Args({8, 16, k});
  b->Args({8, 32, 100})->Args({6, 24, 100})->Args({12, 24, 100})->Args({12, 36, 100})->Args({16, 48, 100});
  b->ArgNames({"step", "patch", "k"})->Iterations(1)->Unit(benchmark::kSecond);
}
BENCHMARK_CAPTURE(BM_CamvidSeparation, rgb_sift, ColourSiftKind::Rgb)->Apply(sweepSettings);
BENCHMARK_CAPTURE(BM_CamvidSeparation, opponent_sift, ColourSiftKind::Opponent)->Apply(sweepSettings);

}  // namespace

BENCHMARK_MAIN();
