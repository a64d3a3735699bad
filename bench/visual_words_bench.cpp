// visual_words_bench — RGB-SIFT / opponent-SIFT bags of words on a 640x480 frame (ch. 9): dense
// colour-SIFT descriptors (default grid: step 8, 16-px patch → 4 800 keypoints × 384 values),
// nearest-word assignment to a vocabulary of the default k = 200 words by our blocked matrix product against the naive
// per-pair loop (VisualVocabulary::assignNaive) and cv::BFMatcher (NORM_L2, brute force), and the
// whole per-region path (descriptors + assignment + histograms over 16x16-px blocks), in one run.
//
// Usage: visual_words_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
//        The frame is CamVid 0001TP_006690 resized to 640x480 (SYLVA_DATA_DIR overrides the data
//        folder); seeded smooth noise when it is absent. Arg = OpenCV threads.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "sylva/features/texture.hpp"
#include "sylva/features/visual_words.hpp"

namespace {

using namespace sylva::features;

sylva::MultispectralImage benchColourFrame() {
  const char* env = std::getenv("SYLVA_DATA_DIR");
  const std::filesystem::path dir = env && *env ? env : SYLVA_DEFAULT_DATA_DIR;
  cv::Mat bgr = cv::imread((dir / "camvid/train/0001TP_006690.png").string(), cv::IMREAD_COLOR);
  if (bgr.empty()) {
    cv::Mat noise(480, 640, CV_8UC3);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(noise, bgr, cv::Size(), 2.0);
  }
  cv::resize(bgr, bgr, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
  std::vector<cv::Mat> planes;
  cv::split(bgr, planes);
  sylva::MultispectralImage image(bgr.size(), 255.0);
  image.setBand(sylva::Band::Blue, planes[0]);
  image.setBand(sylva::Band::Green, planes[1]);
  image.setBand(sylva::Band::Red, planes[2]);
  return image;
}

struct Fixture {
  sylva::MultispectralImage image = benchColourFrame();
  DenseSiftParams sift;
  ColourSiftDescriptors descriptors = colourSift(image, ColourSiftKind::Opponent, sift);
  VisualVocabulary vocabulary = VisualVocabulary::learn(descriptors.descriptors, ColourSiftKind::Opponent, sift, VocabularyParams{});
  sylva::Segmentation blocks = blockSegmentation(image.size(), 16);
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ColourSiftDescriptors(benchmark::State& state, ColourSiftKind kind) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(colourSift(f.image, kind, f.sift).descriptors.data);
  state.counters["keypoints"] = static_cast<double>(f.descriptors.points.size());
}
BENCHMARK_CAPTURE(BM_ColourSiftDescriptors, rgb, ColourSiftKind::Rgb)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ColourSiftDescriptors, opponent, ColourSiftKind::Opponent)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AssignMatrixProduct(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(f.vocabulary.assign(f.descriptors.descriptors).data());
}
BENCHMARK(BM_AssignMatrixProduct)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AssignNaive(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(f.vocabulary.assignNaive(f.descriptors.descriptors).data());
}
BENCHMARK(BM_AssignNaive)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AssignBFMatcher(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  Fixture& f = fixture();
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<cv::DMatch> matches;
  for (auto _ : state) {
    matcher.match(f.descriptors.descriptors, f.vocabulary.centres(), matches);
    benchmark::DoNotOptimize(matches.data());
  }
}
BENCHMARK(BM_AssignBFMatcher)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RegionWordHistograms(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(regionWordHistograms(f.image, f.blocks, f.vocabulary).keypoints.data());
  state.counters["regions"] = f.blocks.count;
}
BENCHMARK(BM_RegionWordHistograms)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
