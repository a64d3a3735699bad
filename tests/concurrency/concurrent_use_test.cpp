// Concurrency (issue 21 part 4): every detector and classifier is used from several threads at
// once, each thread on its own inputs in its own order, and must give bit for bit what sequential
// calls give. The objects are shared and const: detect() / classify() / segmentImage() promise
// to be thread-safe (their headers), so nothing here is locked.
//
// Built and run three ways: in the Release and ASan + UBSan suites, and under ThreadSanitizer in
// .ci/run's TSan pass (SYLVA_TSAN), which builds only this binary. Under TSan the library's own
// parallelism (OpenCV's thread pool, TBB workers) is switched off, since those runtimes are not
// instrumented and their hand-offs would be reported as races: what is checked there is sylva's
// own state under concurrent callers, which is what users embedding the library create.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <latch>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "sylva/core/point_cloud.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"
#include "sylva/synth/scene.hpp"
#include "sylva/terrain/cloud_classifier.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/vegetation/detector.hpp"
#include "test_data.hpp"

namespace sylva::test {
namespace {

constexpr int kThreads = 4;
// Inputs per test: ThreadSanitizer runs ~10x slower, and two inputs already give every thread a
// different first input and order.
#ifdef SYLVA_TSAN
constexpr int kInputs = 2;
constexpr int kSceneWidth = 160, kSceneHeight = 120;
#else
constexpr int kInputs = 3;
constexpr int kSceneWidth = 240, kSceneHeight = 180;
#endif

// Runs `work(i)` for every input index sequentially, then from kThreads threads at once (thread t
// starts at input t and walks all of them), and compares every concurrent result with the
// sequential one through `same`.
template <class Result>
void expectConcurrentMatchesSequential(std::size_t inputs, const std::function<Result(std::size_t)>& work,
                                       const std::function<bool(const Result&, const Result&)>& same) {
  std::vector<Result> sequential;
  for (std::size_t i = 0; i < inputs; ++i) sequential.push_back(work(i));
  std::vector<std::vector<Result>> concurrent(kThreads, std::vector<Result>(inputs));
  std::latch start(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      start.arrive_and_wait();  // all threads enter the shared object together
      for (std::size_t k = 0; k < inputs; ++k) {
        const std::size_t i = (static_cast<std::size_t>(t) + k) % inputs;
        concurrent[static_cast<std::size_t>(t)][i] = work(i);
      }
    });
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t)
    for (std::size_t i = 0; i < inputs; ++i)
      EXPECT_TRUE(same(sequential[i], concurrent[static_cast<std::size_t>(t)][i]))
          << "thread " << t << ", input " << i << " differs from the sequential result";
}

// Byte equality, so NaN scores compare equal to themselves.
bool sameMat(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return a.empty() == b.empty();
  if (a.size() != b.size() || a.type() != b.type() || !a.isContinuous() || !b.isContinuous()) return false;
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

std::vector<synth::Scene> scenes() {
  std::vector<synth::Scene> out;
  const synth::Lighting lightings[] = {synth::Lighting::Good, synth::Lighting::Shadow, synth::Lighting::Shining};
  for (int i = 0; i < kInputs; ++i) {
    synth::SceneParams p;
    p.width = kSceneWidth;
    p.height = kSceneHeight;
    p.seed = static_cast<std::uint64_t>(101 + i);
    p.lighting = lightings[i];
    out.push_back(synth::generateScene(p));
  }
  return out;
}

// A small Oakland-like cloud: ground grid, two poles, a foliage blob, labelled with Oakland ids.
PointCloud oaklandLikeCloud(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  PointCloud c;
  const auto add = [&c](float x, float y, float z, std::uint32_t label) {
    c.push(x, y, z);
    c.labels.push_back(label);
  };
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) add(-2 + 0.08f * i + noise(rng), -2 + 0.08f * j + noise(rng), noise(rng), 1202);
  for (float px : {1.0f, -1.0f})
    for (int k = 5; k < 120; ++k) add(px + noise(rng), 1.0f + noise(rng), 0.025f * k, 1103);
  for (int k = 0; k < 1500; ++k) add(-1.5f + u(rng), -1.5f + u(rng), 1.5f + u(rng), 1300);
  return c;
}

std::unique_ptr<terrain::CloudClassifier> shippedModel(const std::string& name) {
  const std::filesystem::path folder = sourceDir() / "data" / "models" / name;
  return terrain::loadCloudClassifier(
      io::readJsonFile(folder / "model.json"), [&](const std::string& f) { return io::readFileBytes(folder / f); },
      (folder / "model.json").string());
}

class ConcurrentUse : public ::testing::Test {
 protected:
  void SetUp() override {
#ifdef SYLVA_TSAN
    cv::setNumThreads(0);
    parallelism_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, 1);
#endif
  }

 private:
  std::unique_ptr<tbb::global_control> parallelism_;
};

TEST_F(ConcurrentUse, VegetationDetectorsGiveTheSequentialMasksAndScores) {
  const std::vector<synth::Scene> input = scenes();
  for (const char* spec : {"index:ndvi", "index:exg@otsu", "index:vinorm", "spreading",
                           "spreading@params=data/params/spreading_synthetic.json"}) {
    SCOPED_TRACE(spec);
    const std::unique_ptr<vegetation::Detector> detector = vegetation::makeDetector(spec);
    expectConcurrentMatchesSequential<vegetation::VegetationDetection>(
        input.size(), [&](std::size_t i) { return detector->detect(input[i].image); },
        [](const vegetation::VegetationDetection& a, const vegetation::VegetationDetection& b) {
          return sameMat(a.mask, b.mask) && sameMat(a.score, b.score);
        });
  }
}

TEST_F(ConcurrentUse, SuperpixelsAreTheSame) {
  const std::vector<synth::Scene> input = scenes();
  segmentation::ImageParams params;
  expectConcurrentMatchesSequential<Segmentation>(
      input.size(),
      [&](std::size_t i) {
        return segmentation::segmentImage(input[i].image, {Band::Red, Band::Green, Band::Blue}, params);
      },
      [](const Segmentation& a, const Segmentation& b) { return a.count == b.count && sameMat(a.labels, b.labels); });
}

TEST_F(ConcurrentUse, ShippedCloudModelsAndLalondeClassifyAlike) {
  std::vector<PointCloud> clouds;
  for (int s = 1; s <= kInputs; ++s) clouds.push_back(oaklandLikeCloud(static_cast<unsigned>(s)));
  std::vector<std::unique_ptr<terrain::CloudClassifier>> models;
  models.push_back(shippedModel("oakland-structure"));
  models.push_back(shippedModel("oakland-munoz"));
  auto lalonde = std::make_unique<terrain::LalondeClassifier>();
  lalonde->train({oaklandLikeCloud(9)}, models[0]->grouping());
  models.push_back(std::move(lalonde));
  for (const auto& model : models) {
    SCOPED_TRACE(model->method());
    expectConcurrentMatchesSequential<std::vector<int>>(
        clouds.size(), [&](std::size_t i) { return model->classify(clouds[i]).classOfPoint; },
        [](const std::vector<int>& a, const std::vector<int>& b) { return a == b; });
  }
}

}  // namespace
}  // namespace sylva::test
