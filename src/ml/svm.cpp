#include "sylva/ml/svm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <numeric>

#include <nlohmann/json.hpp>

#include "svm_impl.hpp"
#include "sylva/core/error.hpp"

namespace sylva::ml {

using nlohmann::json;
using detail::SvmMachine;

namespace {

void silent(const char*) {}

void silenceLibsvm() {
  static std::once_flag once;
  std::call_once(once, [] { svm_set_print_string_function(&silent); });
}

// rand() is process-global: every srand + svm_train pair that draws from it runs under this lock.
std::mutex& randMutex() {
  static std::mutex m;
  return m;
}

// A libsvm problem over selected rows of a scaled matrix, every feature present (index 1..D).
struct Problem {
  std::vector<svm_node> nodes;
  std::vector<svm_node*> x;
  std::vector<double> y;
  svm_problem prob{};

  Problem(const cv::Mat& scaled, const std::vector<int>& rows, const std::vector<double>& targets) {
    const auto D = static_cast<std::size_t>(scaled.cols);
    nodes.resize(rows.size() * (D + 1));
    x.resize(rows.size());
    y = targets;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double* src = scaled.ptr<double>(rows[i]);
      svm_node* n = &nodes[i * (D + 1)];
      for (std::size_t d = 0; d < D; ++d) n[d] = svm_node{static_cast<int>(d + 1), src[d]};
      n[D] = svm_node{-1, 0.0};
      x[i] = n;
    }
    prob.l = static_cast<int>(rows.size());
    prob.y = y.data();
    prob.x = x.data();
  }
};

SvmMachine trainMachine(const Problem& p, svm_parameter param, int dims, std::uint32_t seed) {
  silenceLibsvm();
  if (const char* err = svm_check_parameter(&p.prob, &param)) throw Error("svm", err);
  svm_model* model = nullptr;
  if (param.probability) {
    std::lock_guard<std::mutex> lock(randMutex());
    std::srand(seed);
    model = svm_train(&p.prob, &param);
  } else {
    model = svm_train(&p.prob, &param);  // no rand() without probability estimates
  }
  if (!model) throw Error("svm", "libsvm failed to train");
  // Deep copy, then free libsvm's model (it points into p's nodes, which die with p).
  SvmMachine m = SvmMachine::fromLibsvm(*model, dims);
  svm_free_and_destroy_model(&model);
  return m;
}

svm_parameter baseParam(const SvmParams& params, double gamma) {
  svm_parameter p{};
  p.svm_type = C_SVC;
  p.kernel_type = params.kernel == SvmKernel::Linear ? LINEAR : RBF;
  p.gamma = gamma;
  p.cache_size = params.cacheSizeMb;
  p.eps = params.eps;
  p.C = params.C;
  p.shrinking = params.shrinking ? 1 : 0;
  p.probability = params.probability ? 1 : 0;
  p.nr_weight = 0;
  return p;
}

std::string strategyName(MultiClassStrategy s) { return toString(s); }

}  // namespace

const char* toString(SvmKernel k) noexcept { return k == SvmKernel::Linear ? "linear" : "rbf"; }
const char* toString(MultiClassStrategy s) noexcept {
  return s == MultiClassStrategy::OneVsAll ? "one_vs_all" : "one_vs_one";
}

void SvmParams::validate(int classCount) const {
  if (!std::isfinite(C) || C <= 0) throw Error("svm.C", "must be finite and > 0");
  if (!std::isfinite(gamma)) throw Error("svm.gamma", "must be finite (<= 0 means 1 / D)");
  if (!std::isfinite(eps) || eps <= 0) throw Error("svm.eps", "must be finite and > 0");
  if (!std::isfinite(cacheSizeMb) || cacheSizeMb <= 0) throw Error("svm.cacheSizeMb", "must be > 0");
  for (double w : classWeights)
    if (!std::isfinite(w) || w <= 0) throw Error("svm.classWeights", "entries must be finite and > 0");
  if (classCount >= 0 && !classWeights.empty() &&
      classWeights.size() != static_cast<std::size_t>(classCount))
    throw Error("svm.classWeights", "expected " + std::to_string(classCount) + " entries, found " +
                                        std::to_string(classWeights.size()));
}

// ---- detail::SvmModel ---------------------------------------------------------------------

detail::SvmModel detail::SvmModel::train(const cv::Mat& scaled, const std::vector<int>& labels,
                                               int classCount, const SvmParams& params) {
  params.validate(classCount);
  const int D = scaled.cols;
  detail::SvmModel impl;
  impl.classCount = classCount;
  impl.gamma = params.gamma > 0 ? params.gamma : 1.0 / D;
  impl.probability = params.probability;
  impl.strategy = classCount == 2 ? MultiClassStrategy::OneVsOne : params.strategy;
  const auto n = labels.size();
  if (impl.strategy == MultiClassStrategy::OneVsOne) {
    // Rows stably sorted by class: libsvm orders its class slots by first appearance, so this
    // makes slot k = class k and its first-max vote rule = our lowest-index tie rule.
    std::vector<int> rows(n);
    std::iota(rows.begin(), rows.end(), 0);
    std::stable_sort(rows.begin(), rows.end(), [&](int a, int b) {
      return labels[static_cast<std::size_t>(a)] < labels[static_cast<std::size_t>(b)];
    });
    std::vector<double> y(n);
    for (std::size_t i = 0; i < n; ++i) y[i] = labels[static_cast<std::size_t>(rows[i])];
    const Problem prob(scaled, rows, y);
    svm_parameter p = baseParam(params, impl.gamma);
    std::vector<int> wl;
    std::vector<double> w = params.classWeights;
    if (!w.empty()) {
      wl.resize(w.size());
      std::iota(wl.begin(), wl.end(), 0);
      p.nr_weight = static_cast<int>(w.size());
      p.weight_label = wl.data();
      p.weight = w.data();
    }
    impl.machines.push_back(trainMachine(prob, p, D, params.seed));
  } else {
    for (int k = 0; k < classCount; ++k) {
      // Positive rows first so libsvm's slot 0 is "+1 = class k".
      std::vector<int> rows;
      rows.reserve(n);
      for (std::size_t i = 0; i < n; ++i)
        if (labels[i] == k) rows.push_back(static_cast<int>(i));
      const std::size_t positives = rows.size();
      for (std::size_t i = 0; i < n; ++i)
        if (labels[i] != k) rows.push_back(static_cast<int>(i));
      std::vector<double> y(n, -1.0);
      std::fill(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(positives), 1.0);
      const Problem prob(scaled, rows, y);
      svm_parameter p = baseParam(params, impl.gamma);
      int wl[1] = {1};
      double w[1] = {params.classWeights.empty() ? 1.0 : params.classWeights[static_cast<std::size_t>(k)]};
      if (!params.classWeights.empty()) {
        p.nr_weight = 1;
        p.weight_label = wl;
        p.weight = w;
      }
      impl.machines.push_back(trainMachine(prob, p, D, params.seed + static_cast<std::uint32_t>(k)));
    }
  }
  return impl;
}

ScoreKind detail::SvmModel::scoreKind() const noexcept {
  if (probability) return ScoreKind::Probability;
  if (strategy == MultiClassStrategy::OneVsAll || classCount == 2) return ScoreKind::DecisionValue;
  return ScoreKind::VoteFraction;
}

cv::Mat detail::SvmModel::scores(const cv::Mat& scaled) const {
  const int K = classCount;
  cv::Mat out(scaled.rows, K, CV_32F);
  int maxL = 0, maxP = 1;
  for (const auto& m : machines) {
    maxL = std::max(maxL, m.l);
    maxP = std::max(maxP, m.pairs());
  }
  // Rows are independent: any split across threads gives identical results.
  cv::parallel_for_(cv::Range(0, scaled.rows), [&](const cv::Range& range) {
    std::vector<double> kbuf(static_cast<std::size_t>(maxL)), dec(static_cast<std::size_t>(maxP));
    std::vector<double> prob(static_cast<std::size_t>(std::max(K, 2)));
    std::vector<int> votes(static_cast<std::size_t>(K));
    std::vector<svm_node> nodes;
    for (int r = range.start; r < range.end; ++r) {
      const double* x = scaled.ptr<double>(r);
      float* o = out.ptr<float>(r);
      if (strategy == MultiClassStrategy::OneVsOne) {
        const SvmMachine& m = machines[0];
        if (probability) {
          m.probabilities(x, nodes, prob.data());
          for (int s = 0; s < m.nrClass; ++s)
            o[m.label[static_cast<std::size_t>(s)]] = static_cast<float>(prob[static_cast<std::size_t>(s)]);
          continue;
        }
        m.decisionValues(x, kbuf.data(), dec.data());
        if (K == 2) {
          o[m.label[0]] = static_cast<float>(dec[0]);
          o[m.label[1]] = static_cast<float>(-dec[0]);
          continue;
        }
        std::fill(votes.begin(), votes.end(), 0);
        std::size_t p = 0;
        for (int i = 0; i < m.nrClass; ++i)
          for (int j = i + 1; j < m.nrClass; ++j, ++p)
            ++votes[static_cast<std::size_t>(dec[p] > 0 ? m.label[static_cast<std::size_t>(i)]
                                                        : m.label[static_cast<std::size_t>(j)])];
        for (int k = 0; k < K; ++k)
          o[k] = static_cast<float>(votes[static_cast<std::size_t>(k)]) / static_cast<float>(K - 1);
      } else {
        double sum = 0;
        for (int k = 0; k < K; ++k) {
          const SvmMachine& m = machines[static_cast<std::size_t>(k)];
          const std::size_t pos = m.label[0] == 1 ? 0 : 1;
          if (probability) {
            m.probabilities(x, nodes, prob.data());
            o[k] = static_cast<float>(prob[pos]);
            sum += prob[pos];
          } else {
            m.decisionValues(x, kbuf.data(), dec.data());
            o[k] = static_cast<float>(pos == 0 ? dec[0] : -dec[0]);
          }
        }
        if (probability)
          for (int k = 0; k < K; ++k)
            o[k] = sum > 0 ? static_cast<float>(o[k] / sum) : 1.0f / static_cast<float>(K);
      }
    }
  });
  return out;
}

// ---- SvmClassifier ------------------------------------------------------------------------

SvmClassifier::SvmClassifier(SvmParams params) : params_(std::move(params)) {
  params_.validate();
  nanPolicy_ = params_.nanPolicy;
}

SvmClassifier::~SvmClassifier() = default;

double SvmClassifier::effectiveGamma() const noexcept { return impl_ ? impl_->gamma : params_.gamma; }

int SvmClassifier::supportVectorCount() const noexcept {
  int n = 0;
  if (impl_)
    for (const auto& m : impl_->machines) n += m.l;
  return n;
}

ScoreKind SvmClassifier::scoreKind() const {
  if (impl_) return impl_->scoreKind();
  if (params_.probability) return ScoreKind::Probability;
  return params_.strategy == MultiClassStrategy::OneVsAll ? ScoreKind::DecisionValue
                                                          : ScoreKind::VoteFraction;
}

void SvmClassifier::fit(const cv::Mat& scaled, const std::vector<int>& labels, int classCount) {
  impl_ = std::make_unique<detail::SvmModel>(detail::SvmModel::train(scaled, labels, classCount, params_));
}

cv::Mat SvmClassifier::scores(const cv::Mat& scaled) const {
  if (!impl_) throw Error("svm", "not trained");
  return impl_->scores(scaled);
}

std::string SvmClassifier::modelBytes() const {
  if (!impl_) throw Error("svm", "not trained");
  std::string out;
  for (const auto& m : impl_->machines) out += m.toText();
  return out;
}

json SvmClassifier::paramsJson() const {
  json sections = json::array();
  if (impl_)
    for (const auto& m : impl_->machines) sections.push_back(m.toText().size());
  return {{"kernel", toString(params_.kernel)},
          {"strategy", strategyName(impl_ ? impl_->strategy : params_.strategy)},
          {"C", params_.C},
          {"gamma", effectiveGamma()},
          {"eps", params_.eps},
          {"shrinking", params_.shrinking},
          {"probability", params_.probability},
          {"class_weights", params_.classWeights},
          {"seed", params_.seed},
          {"cache_size_mb", params_.cacheSizeMb},
          {"machine_bytes", sections}};
}

void SvmClassifier::restore(const json& j, const std::string& bytes, const std::string& subject) {
  SvmParams p;
  const auto kernel = j.at("kernel").get<std::string>();
  if (kernel == "linear")
    p.kernel = SvmKernel::Linear;
  else if (kernel == "rbf")
    p.kernel = SvmKernel::Rbf;
  else
    throw Error(subject, "params.kernel must be \"linear\" or \"rbf\"");
  const auto strategy = j.at("strategy").get<std::string>();
  if (strategy == "one_vs_one")
    p.strategy = MultiClassStrategy::OneVsOne;
  else if (strategy == "one_vs_all")
    p.strategy = MultiClassStrategy::OneVsAll;
  else
    throw Error(subject, "params.strategy must be \"one_vs_one\" or \"one_vs_all\"");
  p.C = j.at("C").get<double>();
  p.gamma = j.at("gamma").get<double>();
  p.eps = j.at("eps").get<double>();
  p.shrinking = j.at("shrinking").get<bool>();
  p.probability = j.at("probability").get<bool>();
  p.classWeights = j.at("class_weights").get<std::vector<double>>();
  p.seed = j.at("seed").get<std::uint32_t>();
  p.cacheSizeMb = j.at("cache_size_mb").get<double>();
  p.nanPolicy = scaler().nanPolicy();
  try {
    p.validate(classCount());
  } catch (const Error& e) {
    throw Error(subject, std::string("sidecar ") + e.what());
  }
  const int K = classCount();
  const auto sections = j.at("machine_bytes").get<std::vector<std::size_t>>();
  const std::size_t expected =
      (K == 2 || p.strategy == MultiClassStrategy::OneVsOne) ? 1 : static_cast<std::size_t>(K);
  if (sections.size() != expected)
    throw Error(subject, "sidecar lists " + std::to_string(sections.size()) + " SVM sections, expected " +
                             std::to_string(expected));
  auto impl = std::make_unique<detail::SvmModel>();
  impl->classCount = K;
  impl->strategy = expected == 1 ? MultiClassStrategy::OneVsOne : MultiClassStrategy::OneVsAll;
  impl->probability = p.probability;
  std::size_t offset = 0;
  for (std::size_t s = 0; s < sections.size(); ++s) {
    if (sections[s] > bytes.size() - offset)
      throw Error(subject, "model file is shorter than the sections the sidecar lists");
    SvmMachine m = SvmMachine::parse(bytes.substr(offset, sections[s]), dims(), subject);
    offset += sections[s];
    const int wantKernel = p.kernel == SvmKernel::Linear ? LINEAR : RBF;
    if (m.kernel != wantKernel) throw Error(subject, "model kernel differs from the sidecar");
    if (m.kernel == RBF && m.gamma != p.gamma) throw Error(subject, "model gamma differs from the sidecar");
    if (m.hasProbability() != p.probability)
      throw Error(subject, "model probability information differs from the sidecar");
    if (expected == 1) {
      if (m.nrClass != K) throw Error(subject, "model nr_class differs from the sidecar's classes");
      std::vector<int> sorted = m.label;
      std::sort(sorted.begin(), sorted.end());
      for (int k = 0; k < K; ++k)
        if (sorted[static_cast<std::size_t>(k)] != k)
          throw Error(subject, "model labels must be the class indices 0.." + std::to_string(K - 1));
    } else {
      std::vector<int> sorted = m.label;
      std::sort(sorted.begin(), sorted.end());
      if (m.nrClass != 2 || sorted[0] != -1 || sorted[1] != 1)
        throw Error(subject, "one-vs-all sections must be binary with labels +1 / -1");
    }
    impl->machines.push_back(std::move(m));
  }
  if (offset != bytes.size()) throw Error(subject, "model file has data after the listed sections");
  impl->gamma = p.gamma;
  params_ = std::move(p);
  impl_ = std::move(impl);
}

}  // namespace sylva::ml
