// The separable Gabor plan: per scale, row and column factors per orientation group.
#include "gabor_plan.hpp"

#include <cmath>
#include <numbers>
#include <utility>

namespace sylva::features::detail {
namespace {

// Σ of a 1D factor as a complex number (double).
std::pair<double, double> tapSum(const std::vector<float>& re, const std::vector<float>& im) {
  double a = 0, b = 0;
  for (std::size_t i = 0; i < re.size(); ++i) {
    a += re[i];
    b += im[i];
  }
  return {a, b};
}

}  // namespace

GaborPlan makeGaborPlan(const GaborBankParams& p) {
  GaborPlan plan;
  plan.r = p.kernelSize / 2;
  plan.taps = p.kernelSize;
  plan.scales = p.scales;
  plan.orientations = p.orientations;
  const double psi = p.psiDegrees * std::numbers::pi / 180.0;
  plan.cosPsi = static_cast<float>(std::cos(psi));
  plan.sinPsi = static_cast<float>(std::sin(psi));
  plan.zeroMean = p.zeroMean;
  std::vector<double> env(static_cast<std::size_t>(plan.taps));
  for (int t = 0; t < plan.taps; ++t) {
    const double x = t - plan.r;
    env[static_cast<std::size_t>(t)] = std::exp(-x * x / (p.lambda * p.lambda));
    plan.gauss.push_back(static_cast<float>(env[static_cast<std::size_t>(t)]));
  }
  auto factor = [&](double freq, std::vector<float>& re, std::vector<float>& im) {
    for (int t = 0; t < plan.taps; ++t) {
      const double x = t - plan.r;
      re.push_back(static_cast<float>(env[static_cast<std::size_t>(t)] *
                                      std::cos(2.0 * std::numbers::pi * freq * x)));
      im.push_back(static_cast<float>(env[static_cast<std::size_t>(t)] *
                                      std::sin(2.0 * std::numbers::pi * freq * x)));
    }
  };
  const int N = p.orientations;
  for (int k = 1; k <= p.scales; ++k) {
    const double w = p.omega(k);
    std::vector<Group> gs;
    Group g0;
    g0.kind = GroupKind::Row0;
    g0.n = 0;
    factor(w, g0.hxRe, g0.hxIm);
    gs.push_back(std::move(g0));
    for (int n = 1; 2 * n < N; ++n) {
      Group g;
      g.kind = GroupKind::Pair;
      g.n = n;
      g.m = N - n;
      const double phi = p.orientationRadians(n);
      factor(w * std::cos(phi), g.hxRe, g.hxIm);
      factor(w * std::sin(phi), g.hyRe, g.hyIm);
      gs.push_back(std::move(g));
    }
    if (N % 2 == 0) {
      Group g;
      g.kind = GroupKind::Col90;
      g.n = N / 2;
      factor(w, g.hyRe, g.hyIm);
      gs.push_back(std::move(g));
    }
    if (p.zeroMean) {
      double envSum = 0;
      for (double e : env) envSum += e;
      const std::vector<float> zero(env.size(), 0.f);
      for (Group& g : gs) {
        const auto [xr, xi] = g.kind == GroupKind::Col90 ? tapSum(plan.gauss, zero)
                                                         : tapSum(g.hxRe, g.hxIm);
        const auto [yr, yi] = g.kind == GroupKind::Row0 ? tapSum(plan.gauss, zero)
                                                        : tapSum(g.hyRe, g.hyIm);
        g.cRe = static_cast<float>((xr * yr - xi * yi) / (envSum * envSum));
        g.cIm = static_cast<float>((xr * yi + xi * yr) / (envSum * envSum));
      }
    }
    plan.groups.push_back(std::move(gs));
  }
  return plan;
}

}  // namespace sylva::features::detail
