// Lalonde et al. 2006 baseline. Contract: include/sylva/terrain/lalonde_classifier.hpp.
#include "sylva/terrain/lalonde_classifier.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>

#include <Eigen/Cholesky>
#include <nlohmann/json.hpp>
#include <opencv2/ml.hpp>

#include "sylva/core/error.hpp"
#include "sylva/features/geometry.hpp"
#include "sylva/terrain/structure_features.hpp"

namespace sylva::terrain {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kUnitScale = 1e4;  // m^2 -> cm^2
constexpr double kLog2Pi = 1.8378770664093453;

std::mutex& emMutex() {
  static std::mutex m;
  return m;
}

struct Saliencies {
  features::EigenFeatureSet f;
  std::vector<std::uint8_t> usable;
};

Saliencies computeSaliencies(const PointCloud& cloud, float radius) {
  Saliencies s;
  s.usable = usablePoints(cloud);
  // Unusable points (Ouster / KITTI "no return" zeros) must not act as neighbours: compute on a
  // copy whose unusable points are marked invalid (organised) or moved to NaN (unorganised).
  PointCloud work = cloud;
  for (std::size_t i = 0; i < work.size(); ++i)
    if (!s.usable[i]) work.x[i] = work.y[i] = work.z[i] = std::numeric_limits<float>::quiet_NaN();
  if (work.grid.organised()) work.valid = s.usable;
  features::GeometryOptions go;
  go.withVectors = false;
  s.f = features::computeEigenFeatures(work, features::LalondeSupport{radius}, go);
  return s;
}

bool saliencyRow(const features::EigenFeatureSet& f, std::size_t i, Eigen::Vector3d& x) {
  x = Eigen::Vector3d(f.scatter[i], f.linear[i], f.surface[i]) * kUnitScale;
  return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
}

GaussianMixture3 fitMixture(const cv::Mat& samples, int maxComponents, std::uint64_t seed, const std::string& subject) {
  GaussianMixture3 best;
  double bestBic = std::numeric_limits<double>::infinity();
  const double n = samples.rows;
  for (int c = 1; c <= maxComponents && c <= samples.rows / 10; ++c) {
    cv::Ptr<cv::ml::EM> em = cv::ml::EM::create();
    em->setClustersNumber(c);
    em->setCovarianceMatrixType(cv::ml::EM::COV_MAT_GENERIC);
    em->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-4));
    cv::Mat logLik;
    bool ok = false;
    {
      std::lock_guard<std::mutex> lock(emMutex());
      cv::theRNG().state = seed + static_cast<std::uint64_t>(c);
      ok = em->trainEM(samples, logLik, cv::noArray(), cv::noArray());
    }
    if (!ok) continue;
    const double ll = cv::sum(logLik)[0];
    const double params = (c - 1) + 3.0 * c + 6.0 * c;
    const double bic = -2.0 * ll + params * std::log(n);
    if (!std::isfinite(bic) || bic >= bestBic) continue;
    GaussianMixture3 g;
    const cv::Mat w = em->getWeights(), mu = em->getMeans();
    std::vector<cv::Mat> covs;
    em->getCovs(covs);
    for (int k = 0; k < c; ++k) {
      g.weights.push_back(w.at<double>(0, k));
      g.means.emplace_back(mu.at<double>(k, 0), mu.at<double>(k, 1), mu.at<double>(k, 2));
      Eigen::Matrix3d s;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) s(a, b) = covs[static_cast<std::size_t>(k)].at<double>(a, b);
      g.covs.push_back(s);
    }
    try {
      g.prepare(subject);
    } catch (const Error&) {
      continue;
    }
    best = std::move(g);
    bestBic = bic;
  }
  if (best.weights.empty()) throw Error(subject, "EM failed for every component count");
  return best;
}

}  // namespace

const ParamTable<LalondeParams>& LalondeParams::table() {
  using P = LalondeParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("supportRadius", &P::supportRadius, Bounds::above(0), "support sphere of the saliencies (m)")
          .integer("maxComponents", &P::maxComponents, Bounds::between(1, 20), "largest GMM order tried per class (BIC picks)")
          .integer("maxSamplesPerClass", &P::maxSamplesPerClass, Bounds::atLeast(30), "training points per class")
          .flag("usePriors", &P::usePriors, "Bayes rule with the training class frequencies (else uniform)")
          .integer("seed", &P::seed, Bounds::any(), "training-sample draw and EM seed");
  return t;
}

void LalondeParams::validate() const {
  table().validate(*this, "lalonde");
}

void GaussianMixture3::prepare(const std::string& subject) {
  inverse_.clear();
  logNorm_.clear();
  if (weights.empty() || means.size() != weights.size() || covs.size() != weights.size())
    throw Error(subject, "mixture needs matching weights, means and covariances");
  for (std::size_t c = 0; c < weights.size(); ++c) {
    Eigen::LLT<Eigen::Matrix3d> llt(covs[c]);
    if (llt.info() != Eigen::Success || !(weights[c] > 0) || !std::isfinite(weights[c]))
      throw Error(subject, "mixture component is not positive definite or has a bad weight");
    const Eigen::Matrix3d l = llt.matrixL();
    const double logDet = 2.0 * (std::log(l(0, 0)) + std::log(l(1, 1)) + std::log(l(2, 2)));
    inverse_.push_back(llt.solve(Eigen::Matrix3d::Identity()));
    logNorm_.push_back(std::log(weights[c]) - 0.5 * (3.0 * kLog2Pi + logDet));
  }
}

double GaussianMixture3::logLikelihood(const Eigen::Vector3d& x) const {
  double best = -std::numeric_limits<double>::infinity();
  double terms[32];
  const std::size_t n = std::min<std::size_t>(logNorm_.size(), 32);
  for (std::size_t c = 0; c < n; ++c) {
    const Eigen::Vector3d d = x - means[c];
    terms[c] = logNorm_[c] - 0.5 * d.dot(inverse_[c] * d);
    best = std::max(best, terms[c]);
  }
  if (!std::isfinite(best)) return best;
  double s = 0;
  for (std::size_t c = 0; c < n; ++c) s += std::exp(terms[c] - best);
  return best + std::log(s);
}

LalondeClassifier::LalondeClassifier(LalondeParams params) : params_(params) { params_.validate(); }

void LalondeClassifier::train(const std::vector<PointCloud>& clouds, const LabelGrouping& grouping,
                              const ProgressFn& progress) {
  if (clouds.empty()) throw Error("lalonde classifier", "no training clouds");
  const int k = static_cast<int>(grouping.classes.size());
  std::vector<std::vector<Eigen::Vector3d>> pooled(static_cast<std::size_t>(k));
  std::vector<double> isolated(static_cast<std::size_t>(k), 0.0), total(static_cast<std::size_t>(k), 0.0);
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    const PointCloud& cloud = clouds[c];
    if (!cloud.hasLabels()) throw Error("cloud " + std::to_string(c), "training cloud has no labels");
    std::vector<int> cls = classesOfLabels(cloud.labels, grouping, "cloud " + std::to_string(c));
    const auto t0 = Clock::now();
    const Saliencies s = computeSaliencies(cloud, params_.supportRadius);
    Eigen::Vector3d x;
    for (std::size_t i = 0; i < cls.size(); ++i) {
      if (cls[i] < 0 || !s.usable[i]) {
        cls[i] = -1;
        continue;
      }
      total[static_cast<std::size_t>(cls[i])] += 1;
      if (!saliencyRow(s.f, i, x)) {
        isolated[static_cast<std::size_t>(cls[i])] += 1;
        cls[i] = -1;
      }
    }
    for (int r : drawTrainingRows(cls, k, params_.maxSamplesPerClass, params_.seed + c)) {
      saliencyRow(s.f, static_cast<std::size_t>(r), x);
      pooled[static_cast<std::size_t>(cls[static_cast<std::size_t>(r)])].push_back(x);
    }
    if (progress) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "saliencies of cloud %zu/%zu: %zu points, %.1f s", c + 1, clouds.size(),
                    cloud.size(), std::chrono::duration<double>(Clock::now() - t0).count());
      progress(buf);
    }
  }
  std::vector<GaussianMixture3> mixtures;
  double sumTotal = 0;
  for (double t : total) sumTotal += t;
  logPriors_.assign(static_cast<std::size_t>(k), 0.0);
  for (int c = 0; c < k; ++c) {
    auto& samples = pooled[static_cast<std::size_t>(c)];
    const std::string subject = "lalonde class '" + grouping.classes[static_cast<std::size_t>(c)].name + "'";
    if (samples.size() < 30) throw Error(subject, "needs at least 30 training points with saliencies");
    // Cap the pooled draw again (each cloud contributed up to the cap).
    std::vector<int> all(samples.size(), 0);
    const std::vector<int> keep = drawTrainingRows(all, 1, params_.maxSamplesPerClass, params_.seed);
    cv::Mat m(static_cast<int>(keep.size()), 3, CV_64F);
    for (std::size_t r = 0; r < keep.size(); ++r)
      for (int d = 0; d < 3; ++d) m.at<double>(static_cast<int>(r), d) = samples[static_cast<std::size_t>(keep[r])][d];
    mixtures.push_back(fitMixture(m, params_.maxComponents, params_.seed, subject));
    if (params_.usePriors) logPriors_[static_cast<std::size_t>(c)] = std::log(std::max(1.0, total[static_cast<std::size_t>(c)]) / sumTotal);
    if (progress)
      progress(subject + ": " + std::to_string(mixtures.back().weights.size()) + " Gaussians (BIC) on " +
               std::to_string(keep.size()) + " samples");
  }
  int iso = 0;
  for (int c = 1; c < k; ++c)
    if (isolated[static_cast<std::size_t>(c)] > isolated[static_cast<std::size_t>(iso)]) iso = c;
  mixtures_ = std::move(mixtures);
  isolatedClass_ = iso;
  grouping_ = grouping;
}

CloudClassification LalondeClassifier::classify(const PointCloud& cloud) const {
  if (!trained()) throw Error("lalonde classifier", "not trained");
  CloudClassification out;
  auto t0 = Clock::now();
  const Saliencies s = computeSaliencies(cloud, params_.supportRadius);
  out.timings.record("saliencies", millisecondsSince(t0));
  t0 = Clock::now();
  out.classOfPoint.assign(cloud.size(), kUnclassified);
  const int k = static_cast<int>(mixtures_.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(cloud.size())), [&](const cv::Range& rg) {
    Eigen::Vector3d x;
    for (int i = rg.start; i < rg.end; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      if (!s.usable[u]) continue;
      if (!saliencyRow(s.f, u, x)) {
        out.classOfPoint[u] = isolatedClass_;
        continue;
      }
      int best = 0;
      double bestScore = -std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const double v = mixtures_[static_cast<std::size_t>(c)].logLikelihood(x) + logPriors_[static_cast<std::size_t>(c)];
        if (v > bestScore) {
          bestScore = v;
          best = c;
        }
      }
      out.classOfPoint[u] = best;
    }
  });
  out.timings.record("classify", millisecondsSince(t0));
  for (const auto& c : grouping_.classes) {
    out.classNames.push_back(c.name);
    out.classColors.push_back(c.colorBgr);
  }
  return out;
}

ModelFiles LalondeClassifier::toModelFiles(const std::string& /*documentName: no companions*/) const {
  if (!trained()) throw Error("lalonde classifier", "not trained");
  nlohmann::json mix = nlohmann::json::array();
  for (const auto& g : mixtures_) {
    nlohmann::json comps = nlohmann::json::array();
    for (std::size_t c = 0; c < g.weights.size(); ++c) {
      std::vector<double> cov(g.covs[c].data(), g.covs[c].data() + 9);
      comps.push_back({{"weight", g.weights[c]},
                       {"mean", {g.means[c][0], g.means[c][1], g.means[c][2]}},
                       {"cov", cov}});
    }
    mix.push_back(comps);
  }
  nlohmann::json j = {{"format", kCloudModelFormat},
                      {"version", 1},
                      {"method", "lalonde"},
                      {"support_radius", params_.supportRadius},
                      {"max_components", params_.maxComponents},
                      {"max_samples_per_class", params_.maxSamplesPerClass},
                      {"use_priors", params_.usePriors},
                      {"seed", params_.seed},
                      {"saliency_unit", "cm^2"},
                      {"log_priors", logPriors_},
                      {"isolated_class", isolatedClass_},
                      {"mixtures", mix},
                      {"grouping", grouping_.toJson()}};
  return ModelFiles{std::move(j), {}};
}

LalondeClassifier LalondeClassifier::fromModelFiles(const nlohmann::json& j, const std::string& subject) {
  checkCloudModelDocument(j, "lalonde", subject);
  LalondeParams p;
  LalondeClassifier lc;
  try {
    p.supportRadius = j.at("support_radius").get<float>();
    p.maxComponents = j.at("max_components").get<int>();
    p.maxSamplesPerClass = j.at("max_samples_per_class").get<std::size_t>();
    p.usePriors = j.at("use_priors").get<bool>();
    p.seed = j.at("seed").get<std::uint64_t>();
    p.validate();
    lc = LalondeClassifier(p);
    lc.grouping_ = readModelGrouping(j, subject);
    lc.logPriors_ = j.at("log_priors").get<std::vector<double>>();
    lc.isolatedClass_ = j.at("isolated_class").get<int>();
    for (const auto& comps : j.at("mixtures")) {
      GaussianMixture3 g;
      for (const auto& comp : comps) {
        g.weights.push_back(comp.at("weight").get<double>());
        const auto mu = comp.at("mean").get<std::vector<double>>();
        const auto cov = comp.at("cov").get<std::vector<double>>();
        if (mu.size() != 3 || cov.size() != 9) throw Error(subject, "mixture component needs 3 means and 9 covariances");
        g.means.emplace_back(mu[0], mu[1], mu[2]);
        g.covs.push_back(Eigen::Map<const Eigen::Matrix3d>(cov.data()));
      }
      g.prepare(subject);
      if (g.weights.size() > 32) throw Error(subject, "at most 32 components per class");
      lc.mixtures_.push_back(std::move(g));
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(subject, std::string("malformed lalonde model: ") + e.what());
  }
  const std::size_t k = lc.grouping_.classes.size();
  if (lc.mixtures_.size() != k || lc.logPriors_.size() != k)
    throw Error(subject, "need one mixture and one prior per grouping class");
  if (lc.isolatedClass_ < 0 || lc.isolatedClass_ >= static_cast<int>(k)) throw Error(subject, "isolated_class out of range");
  return lc;
}

}  // namespace sylva::terrain
