// Synthetic 2-D / n-D classification problems for the ml tests (deterministic for a seed).
#pragma once

#include <opencv2/core.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "sylva/ml/training_set.hpp"

namespace sylva::test {

// Two classes separated by the line x + y = 0 with a margin.
inline ml::TrainingSet linearlySeparable(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  ml::TrainingSet d;
  d.classNames = {"below", "above"};
  d.features.create(0, 2, CV_32F);
  while (static_cast<int>(d.labels.size()) < n) {
    const float x = u(rng), y = u(rng);
    if (std::abs(x + y) < 0.2f) continue;  // margin
    d.features.push_back(cv::Mat(cv::Matx12f(x, y)));
    d.labels.push_back(x + y > 0 ? 1 : 0);
  }
  return d;
}

// Inner disc (class 0) inside an outer ring (class 1): not linearly separable.
inline ml::TrainingSet circles(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ang(0.f, 6.2831853f), rin(0.f, 0.8f), rout(1.4f, 2.0f);
  ml::TrainingSet d;
  d.classNames = {"inner", "outer"};
  d.features.create(n, 2, CV_32F);
  for (int i = 0; i < n; ++i) {
    const int c = i % 2;
    const float a = ang(rng), r = c == 0 ? rin(rng) : rout(rng);
    d.features.at<float>(i, 0) = r * std::cos(a);
    d.features.at<float>(i, 1) = r * std::sin(a);
    d.labels.push_back(c);
  }
  return d;
}

// XOR of the signs of x and y, with a margin around the axes.
inline ml::TrainingSet xorProblem(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.15f, 1.f);
  std::bernoulli_distribution sign;
  ml::TrainingSet d;
  d.classNames = {"same", "different"};
  d.features.create(n, 2, CV_32F);
  for (int i = 0; i < n; ++i) {
    const bool sx = sign(rng), sy = sign(rng);
    d.features.at<float>(i, 0) = sx ? u(rng) : -u(rng);
    d.features.at<float>(i, 1) = sy ? u(rng) : -u(rng);
    d.labels.push_back(sx == sy ? 0 : 1);
  }
  return d;
}

// Gaussian blobs around the given centres (one class each), isotropic sigma, `dims` features
// (centres are padded with zeros).
inline ml::TrainingSet blobs(const std::vector<std::vector<float>>& centres, const std::vector<int>& counts,
                         float sigma, int dims, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, sigma);
  ml::TrainingSet d;
  for (std::size_t k = 0; k < centres.size(); ++k) d.classNames.push_back("c" + std::to_string(k));
  int total = 0;
  for (int c : counts) total += c;
  d.features.create(total, dims, CV_32F);
  int row = 0;
  for (std::size_t k = 0; k < centres.size(); ++k)
    for (int i = 0; i < counts[k]; ++i, ++row) {
      for (int j = 0; j < dims; ++j) {
        const float c = static_cast<std::size_t>(j) < centres[k].size() ? centres[k][static_cast<std::size_t>(j)] : 0.f;
        d.features.at<float>(row, j) = c + g(rng);
      }
      d.labels.push_back(static_cast<int>(k));
    }
  return d;
}

inline double accuracy(const std::vector<int>& truth, const std::vector<int>& pred) {
  int ok = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) ok += truth[i] == pred[i];
  return static_cast<double>(ok) / static_cast<double>(truth.size());
}

}  // namespace sylva::test
