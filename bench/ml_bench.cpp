// Prediction throughput (samples/s) of sylva's SVM and forest on a 20-D, 3-class problem, with
// libsvm's own svm_predict loop over the same model as the reference for the SVM wrapper and
// OpenCV's RTrees::getVotes on the same trees as the reference for the forest (sylva predicts with
// ml::FlatForest, flat_forest.hpp).
//
//   build/bin/ml_bench
//   build/bin/ml_bench --benchmark_filter=Svm
//
// Data: three overlapping Gaussian blobs (sigma 1, centres 1.5 apart along different axes) in 20
// dimensions, 1000 training samples per class, 10 000 probe samples; RBF SVM with C = 75 and
// gamma = 1/20 (libsvm's default), one-vs-one; forest of 100 trees, depth 20. The model is
// trained once per process. "Threads1" variants pin OpenCV to one thread (cv::setNumThreads(1)),
// which is the like-for-like comparison with libsvm's single-threaded loop; the others use every
// core OpenCV sees. At the end the speed-ups over libsvm are printed, by real time and by the
// calling thread's CPU time (the fairer number for the single-thread variants on a loaded machine;
// meaningless for the multi-threaded one, whose workers are not counted).
#include <benchmark/benchmark.h>
#include <libsvm/svm.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "sylva/io/atomic_write.hpp"
#include "sylva/ml/forest.hpp"
#include "sylva/ml/svm.hpp"

namespace {

using namespace sylva::ml;

constexpr int kDims = 20, kTrainPerClass = 1000, kProbe = 10000;

TrainingSet makeData(int perClass, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  TrainingSet d;
  d.classNames = {"scatter", "linear", "surface"};
  d.features.create(3 * perClass, kDims, CV_32F);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < perClass; ++i) {
      float* row = d.features.ptr<float>(k * perClass + i);
      for (int j = 0; j < kDims; ++j) row[j] = g(rng) + (j == k ? 1.5f : 0.f);
      d.labels.push_back(k);
    }
  return d;
}

struct Fixture {
  TrainingSet train = makeData(kTrainPerClass, 1);
  TrainingSet probe = makeData(kProbe / 3 + 1, 2);
  SvmClassifier svm;
  ForestClassifier forest;
  svm_model* ref = nullptr;
  std::vector<svm_node> nodes;  // probe rows scaled by the SVM's scaler, libsvm layout
  cv::Ptr<cv::ml::RTrees> rtrees;  // the same forest read back by OpenCV
  cv::Mat forestSamples;           // probe rows scaled by the forest's scaler, CV_32F

  Fixture() : svm(SvmParams{}) {
    svm.train(train);
    forest.train(train);
    const auto path = std::filesystem::temp_directory_path() /
                      ("sylva_ml_bench_" + std::to_string(::getpid()) + ".svm");
    // ml writes no files: the model documents are written here (libsvm and OpenCV read files).
    sylva::io::writeFileAtomic(path, svm.toFiles(path.filename().string()).model);
    ref = svm_load_model(path.c_str());
    std::filesystem::remove(path);
    sylva::io::writeFileAtomic(path.string() + ".yml", forest.toFiles(path.filename().string() + ".yml").model);
    {
      cv::FileStorage fs(path.string() + ".yml", cv::FileStorage::READ);
      rtrees = cv::ml::RTrees::create();
      rtrees->read(fs["forest"]);
    }
    std::filesystem::remove(path.string() + ".yml");
    forest.scaler().transform(probe.features).convertTo(forestSamples, CV_32F);
    const cv::Mat scaled = svm.scaler().transform(probe.features);
    nodes.reserve(static_cast<std::size_t>(scaled.rows) * (kDims + 1));
    for (int r = 0; r < scaled.rows; ++r) {
      for (int c = 0; c < kDims; ++c) nodes.push_back({c + 1, scaled.at<double>(r, c)});
      nodes.push_back({-1, 0.0});
    }
    std::printf("SVM: %d support vectors; probe %d samples x %d features\n",
                svm.supportVectorCount(), probe.features.rows, kDims);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void record(benchmark::State& state) {
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(fixture().probe.features.rows),
                                                   benchmark::Counter::kIsIterationInvariantRate);
}

void BM_SvmLibsvmPredictLoop(benchmark::State& state) {
  Fixture& f = fixture();
  const int rows = f.probe.features.rows;
  for (auto _ : state) {
    double sum = 0;
    for (int r = 0; r < rows; ++r) sum += svm_predict(f.ref, &f.nodes[static_cast<std::size_t>(r) * (kDims + 1)]);
    benchmark::DoNotOptimize(sum);
  }
  record(state);
}

void svmPredict(benchmark::State& state, int threads) {
  Fixture& f = fixture();
  const int old = cv::getNumThreads();
  if (threads > 0) cv::setNumThreads(threads);
  for (auto _ : state) benchmark::DoNotOptimize(f.svm.predict(f.probe.features));
  cv::setNumThreads(old);
}

void BM_SvmSylvaPredictThreads1(benchmark::State& state) {
  svmPredict(state, 1);
  record(state);
}
void BM_SvmSylvaPredict(benchmark::State& state) {
  svmPredict(state, 0);
  record(state);
}

void forestPredict(benchmark::State& state, int threads) {
  Fixture& f = fixture();
  const int old = cv::getNumThreads();
  if (threads > 0) cv::setNumThreads(threads);
  for (auto _ : state) benchmark::DoNotOptimize(f.forest.predict(f.probe.features));
  cv::setNumThreads(old);
}

void BM_ForestSylvaPredictThreads1(benchmark::State& state) {
  forestPredict(state, 1);
  record(state);
}
void BM_ForestSylvaPredict(benchmark::State& state) {
  forestPredict(state, 0);
  record(state);
}

// OpenCV's own vote computation on the same trees (the reference for the flat forest walk).
void BM_ForestOpenCVGetVotesThreads1(benchmark::State& state) {
  Fixture& f = fixture();
  const int old = cv::getNumThreads();
  cv::setNumThreads(1);
  for (auto _ : state) {
    cv::Mat votes;
    f.rtrees->getVotes(f.forestSamples, votes, 0);
    benchmark::DoNotOptimize(votes.data);
  }
  cv::setNumThreads(old);
  record(state);
}

BENCHMARK(BM_SvmLibsvmPredictLoop)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SvmSylvaPredictThreads1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SvmSylvaPredict)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ForestOpenCVGetVotesThreads1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ForestSylvaPredictThreads1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ForestSylvaPredict)->Unit(benchmark::kMillisecond)->UseRealTime();

// Collects real time per iteration to print the speed-ups over libsvm.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs)
      if (!r.error_occurred) seconds_[r.benchmark_name()] = {r.GetAdjustedRealTime(), r.GetAdjustedCPUTime()};
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    ratios("BM_SvmLibsvmPredictLoop/real_time", "BM_Svm", "libsvm's svm_predict loop");
    ratios("BM_ForestOpenCVGetVotesThreads1/real_time", "BM_ForestSylva", "OpenCV's RTrees::getVotes");
  }
  void ratios(const std::string& refName, const std::string& prefix, const char* what) {
    const auto ref = seconds_.find(refName);
    if (ref == seconds_.end()) return;
    for (const auto& [name, t] : seconds_)
      if (name.rfind(prefix, 0) == 0 && name != ref->first)
        std::printf("%s: %.2fx %s (real time), %.2fx (CPU time of the calling thread)\n", name.c_str(),
                    ref->second.first / t.first, what, ref->second.second / t.second);
  }

 private:
  std::map<std::string, std::pair<double, double>> seconds_;  // real, cpu
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  if (fixture().ref) svm_free_and_destroy_model(&fixture().ref);
  return 0;
}
