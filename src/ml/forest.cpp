#include "sylva/ml/forest.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <random>

#include <nlohmann/json.hpp>
#include <opencv2/ml.hpp>

#include "sylva/core/error.hpp"
#include "sylva/ml/flat_forest.hpp"
#include "forest_yaml_check.hpp"

namespace sylva::ml {

using nlohmann::json;

struct detail::ForestModel {
  cv::Ptr<cv::ml::RTrees> trees;
  FlatForest flat;  // the same trees as compact node arrays (flat_forest.hpp), used to predict
};

namespace {

std::mutex& trainMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

void ForestParams::validate(int classCount) const {
  if (trees < 1 || trees > 100000) throw Error("forest.trees", "must be in [1, 100000]");
  if (maxDepth < 1 || maxDepth > 64) throw Error("forest.maxDepth", "must be in [1, 64]");
  if (minSampleCount < 1) throw Error("forest.minSampleCount", "must be >= 1");
  if (activeVarCount < 0) throw Error("forest.activeVarCount", "must be >= 0 (0 = sqrt(D))");
  for (double p : classPriors)
    if (!std::isfinite(p) || p <= 0) throw Error("forest.classPriors", "entries must be finite and > 0");
  if (classCount >= 0 && !classPriors.empty() &&
      classPriors.size() != static_cast<std::size_t>(classCount))
    throw Error("forest.classPriors", "expected " + std::to_string(classCount) + " entries, found " +
                                          std::to_string(classPriors.size()));
}

ForestClassifier::ForestClassifier(ForestParams params) : params_(std::move(params)) {
  params_.validate();
  nanPolicy_ = params_.nanPolicy;
}

ForestClassifier::~ForestClassifier() = default;

void ForestClassifier::fit(const cv::Mat& scaled, const std::vector<int>& labels, int classCount) {
  params_.validate(classCount);
  if (params_.activeVarCount > scaled.cols)
    throw Error("forest.activeVarCount", "exceeds the feature count " + std::to_string(scaled.cols));
  // Seed-driven row order: OpenCV's RTrees reseeds its own generator with a constant, so the
  // permutation is what lets the seed choose the bootstrap samples.
  std::vector<int> order(labels.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(params_.seed);
  for (std::size_t i = order.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng() % i);
    std::swap(order[i - 1], order[j]);
  }
  cv::Mat samples(scaled.rows, scaled.cols, CV_32F);
  cv::Mat responses(scaled.rows, 1, CV_32S);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const double* src = scaled.ptr<double>(order[i]);
    float* dst = samples.ptr<float>(static_cast<int>(i));
    for (int c = 0; c < scaled.cols; ++c) dst[c] = static_cast<float>(src[c]);
    responses.at<int>(static_cast<int>(i)) = labels[static_cast<std::size_t>(order[i])];
  }
  cv::Mat varType(1, scaled.cols + 1, CV_8U, cv::Scalar(cv::ml::VAR_ORDERED));
  varType.at<uchar>(scaled.cols) = cv::ml::VAR_CATEGORICAL;
  auto data = cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses, cv::noArray(),
                                        cv::noArray(), cv::noArray(), varType);
  auto rt = cv::ml::RTrees::create();
  rt->setMaxDepth(params_.maxDepth);
  rt->setMinSampleCount(params_.minSampleCount);
  rt->setActiveVarCount(params_.activeVarCount);
  rt->setUseSurrogates(false);
  rt->setCVFolds(0);
  rt->setCalculateVarImportance(false);
  rt->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, params_.trees, 0));
  if (!params_.classPriors.empty()) rt->setPriors(cv::Mat(params_.classPriors, true).reshape(1, 1));
  {
    std::lock_guard<std::mutex> lock(trainMutex());
    cv::theRNG().state = params_.seed;
    try {
      if (!rt->train(data)) throw Error("forest", "OpenCV RTrees failed to train");
    } catch (const cv::Exception& e) {
      throw Error("forest", std::string("OpenCV RTrees failed to train: ") + e.err);
    }
  }
  auto impl = std::make_unique<detail::ForestModel>();
  impl->trees = rt;
  impl->flat = FlatForest::fromRTrees(*rt, classCount, scaled.cols, "forest");
  impl_ = std::move(impl);
}

cv::Mat ForestClassifier::scores(const cv::Mat& scaled) const {
  if (!impl_) throw Error("forest", "not trained");
  cv::Mat x;
  scaled.convertTo(x, CV_32F);
  const cv::Mat votes = impl_->flat.votes(x);
  cv::Mat out;
  votes.convertTo(out, CV_32F, 1.0 / impl_->flat.treeCount());
  return out;
}

std::string ForestClassifier::modelBytes() const {
  if (!impl_) throw Error("forest", "not trained");
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "forest" << "{";
  impl_->trees->write(fs);
  fs << "}";
  return fs.releaseAndGetString();
}

json ForestClassifier::paramsJson() const {
  return {{"trees", params_.trees},
          {"max_depth", params_.maxDepth},
          {"min_sample_count", params_.minSampleCount},
          {"active_var_count", params_.activeVarCount},
          {"class_priors", params_.classPriors},
          {"seed", params_.seed}};
}

void ForestClassifier::restore(const json& j, const std::string& bytes, const std::string& subject) {
  ForestParams p;
  p.trees = j.at("trees").get<int>();
  p.maxDepth = j.at("max_depth").get<int>();
  p.minSampleCount = j.at("min_sample_count").get<int>();
  p.activeVarCount = j.at("active_var_count").get<int>();
  p.classPriors = j.at("class_priors").get<std::vector<double>>();
  p.seed = j.at("seed").get<std::uint64_t>();
  p.nanPolicy = scaler().nanPolicy();
  try {
    p.validate(classCount());
  } catch (const Error& e) {
    throw Error(subject, std::string("sidecar ") + e.what());
  }
  if (bytes.size() < 16 || bytes.compare(0, 5, "%YAML") != 0)
    throw Error(subject, "forest model is not an OpenCV YAML file");
  auto impl = std::make_unique<detail::ForestModel>();
  try {
    cv::FileStorage fs(bytes, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    const cv::FileNode node = fs["forest"];
    if (node.empty() || !node.isMap()) throw Error(subject, "forest model has no 'forest' node");
    detail::checkForestYaml(node, dims(), classCount(), subject);  // RTrees::read trusts its input
    impl->trees = cv::ml::RTrees::create();
    impl->trees->read(node);
    if (!impl->trees->isTrained() || !impl->trees->isClassifier())
      throw Error(subject, "forest model is not a trained classifier");
    if (impl->trees->getVarCount() != dims())
      throw Error(subject, "forest model expects " + std::to_string(impl->trees->getVarCount()) +
                               " features, the sidecar " + std::to_string(dims()));
    impl->flat = FlatForest::fromRTrees(*impl->trees, classCount(), dims(), subject);
  } catch (const Error&) {
    throw;
  } catch (const cv::Exception& e) {
    throw Error(subject, std::string("malformed forest model: ") + e.err);
  } catch (const std::exception& e) {
    // OpenCV's YAML parser lets standard exceptions through on some damaged files (found by
    // fuzz/model_fuzz.cpp: std::length_error from a mangled "%YAML" header).
    throw Error(subject, std::string("malformed forest model: ") + e.what());
  }
  params_ = std::move(p);
  impl_ = std::move(impl);
}

}  // namespace sylva::ml
