// terrain::LalondeClassifier — the baseline of Lalonde et al. 2006 (dissertation §4.3, §8.2):
// the three saliencies of the covariance over a fixed-size support volume, one Gaussian mixture
// per class fitted by EM (cv::ml::EM), Bayes rule.
//
// Contract
// - Features per point: scatter = lambda2, linear = lambda0 - lambda1, surface = lambda1 - lambda2
//   (m^2, raw eigenvalues, Lalonde's definitions; features/geometry.hpp) over
//   features::LalondeSupport{supportRadius} (every point within the radius, no segmentation).
// - Training: per class at most maxSamplesPerClass points with finite saliencies (cloud_model.hpp
//   draw); a GMM with full covariances is fitted by cv::ml::EM for every component count
//   1..maxComponents and the one with the lowest BIC is kept (Lalonde chose the model order
//   automatically; BIC is our stand-in, docs/methods.md). The saliencies are fitted in units of
//   (cm)^2 — a fixed rescaling (1e4) that keeps EM's covariance floor far below the data spread.
// - Classification: argmax_k log p(x | k) + log P(k); P(k) uniform (maximum likelihood, default)
//   or the training frequencies (usePriors). Points with fewer than 3 neighbours in the support
//   (NaN saliencies) get `isolatedClass`: the class most frequent among such training points.
// - Model: one JSON document without companions (cloud_model.hpp header + the GMM weights, means
//   and covariances of every class); prediction evaluates the mixtures itself (no OpenCV model
//   files). A CloudClassifier (cloud_classifier.hpp).
// - Deterministic: cv::theRNG() is seeded before every EM fit under a process-wide mutex.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sylva/core/point_cloud.hpp"
#include "sylva/core/label_grouping.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/terrain/cloud_classifier.hpp"
#include "sylva/terrain/cloud_model.hpp"

namespace sylva::terrain {

struct LalondeParams {
  float supportRadius = 0.4f;  // metres (features::LalondeSupport default)
  int maxComponents = 4;
  std::size_t maxSamplesPerClass = 5000;
  bool usePriors = false;
  std::uint64_t seed = 1;
  void validate() const;  // throws sylva::Error("lalonde.<field>", ...)
  static const ParamTable<LalondeParams>& table();  // core/param_table.hpp
};

struct GaussianMixture3 {
  std::vector<double> weights;
  std::vector<Eigen::Vector3d> means;
  std::vector<Eigen::Matrix3d> covs;
  // Inverses and log normalisers; call after setting the parameters (throws on a covariance
  // that is not positive definite).
  void prepare(const std::string& subject);
  // log sum_c w_c N(x; mu_c, Sigma_c); needs prepare().
  double logLikelihood(const Eigen::Vector3d& x) const;

 private:
  std::vector<Eigen::Matrix3d> inverse_;
  std::vector<double> logNorm_;  // log w_c - 0.5 (3 log 2 pi + log det Sigma_c)
};

class LalondeClassifier final : public CloudClassifier {
 public:
  explicit LalondeClassifier(LalondeParams params = {});

  void train(const std::vector<PointCloud>& clouds, const LabelGrouping& grouping,
             const ProgressFn& progress = {});
  const char* method() const noexcept override { return "lalonde"; }
  CloudClassification classify(const PointCloud& cloud) const override;

  bool trained() const noexcept { return !mixtures_.empty(); }
  const LalondeParams& params() const noexcept { return params_; }
  const LabelGrouping& grouping() const noexcept override { return grouping_; }
  const std::vector<GaussianMixture3>& mixtures() const noexcept { return mixtures_; }
  int isolatedClass() const noexcept { return isolatedClass_; }

  // The model document alone (no companions); throws when untrained.
  ModelFiles toModelFiles(const std::string& documentName) const override;
  static LalondeClassifier fromModelFiles(const nlohmann::json& document, const std::string& subject);

 private:
  LalondeParams params_;
  LabelGrouping grouping_;
  std::vector<GaussianMixture3> mixtures_;
  std::vector<double> logPriors_;
  int isolatedClass_ = 0;
};

}  // namespace sylva::terrain
