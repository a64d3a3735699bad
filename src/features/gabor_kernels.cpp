// Gabor bank parameters, the 2D kernels (eq. 6.6) and the direct 2D filtering reference.
// Contract: include/sylva/features/texture.hpp.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"

namespace sylva::features {

// ---- parameters ------------------------------------------------------------------------------
const ParamTable<GaborBankParams>& GaborBankParams::table() {
  using P = GaborBankParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .integer("kernelSize", &P::kernelSize, Bounds::atLeast(3), "kernel side (pixels, odd)")
          .real("lambda", &P::lambda, Bounds::above(0), "envelope exp(-(x^2+y^2)/lambda^2) (pixels)")
          .real("psiDegrees", &P::psiDegrees, Bounds::any(), "phase offset psi (degrees)")
          .real("omega0", &P::omega0, Bounds::above(0), "base frequency (cycles/pixel)")
          .integer("scales", &P::scales, Bounds::between(1, 16), "scales M of eq. 6.8")
          .integer("orientations", &P::orientations, Bounds::between(2, 64), "orientations N of eq. 6.9")
          .choice("scaleLaw", &P::scaleLaw, {{"linear", GaborScaleLaw::Linear}, {"geometric", GaborScaleLaw::Geometric}},
                  "scale k's frequency: 2k omega0 (linear) or 2^k omega0 (geometric)")
          .flag("zeroMean", &P::zeroMean, "subtract the envelope so each kernel sums to 0 (false = eq. 6.5 literally)")
          .rule("kernelSize", [](const P& p) { return p.kernelSize % 2 == 1; }, "must be odd")
          .rule("omega0", [](const P& p) { return p.omega(p.scales) < 0.5; },
                "the highest scale must stay below Nyquist (0.5 cycles/pixel)");
  return t;
}

void GaborBankParams::validate() const { table().validate(*this, "gabor"); }

double GaborBankParams::omega(int k) const {
  return scaleLaw == GaborScaleLaw::Linear ? omega0 * 2.0 * k : omega0 * std::ldexp(1.0, k);
}

double GaborBankParams::orientationRadians(int n) const {
  return std::numbers::pi * static_cast<double>(n) / static_cast<double>(orientations);
}

std::vector<GaborKernel> makeGaborKernels(const GaborBankParams& p) {
  p.validate();
  const int r = p.kernelSize / 2;
  const double psi = p.psiDegrees * std::numbers::pi / 180.0;
  std::vector<GaborKernel> out;
  for (int k = 1; k <= p.scales; ++k) {
    for (int n = 0; n < p.orientations; ++n) {
      GaborKernel g;
      g.omega = p.omega(k);
      g.phi = p.orientationRadians(n);
      g.re.create(p.kernelSize, p.kernelSize, CV_32F);
      g.im.create(p.kernelSize, p.kernelSize, CV_32F);
      double sumRe = 0, sumIm = 0, sumEnv = 0;
      for (int pass = 0; pass < 2; ++pass) {
        // pass 0 sums the kernel, pass 1 writes it minus c·envelope (c = 0 unless zeroMean).
        const double cRe = pass == 1 && p.zeroMean ? sumRe / sumEnv : 0.0;
        const double cIm = pass == 1 && p.zeroMean ? sumIm / sumEnv : 0.0;
        for (int y = -r; y <= r; ++y) {
          for (int x = -r; x <= r; ++x) {
            const double env = std::exp(-(x * x + y * y) / (p.lambda * p.lambda));
            const double arg =
                2.0 * std::numbers::pi * g.omega * (x * std::cos(g.phi) + y * std::sin(g.phi)) +
                psi;
            if (pass == 0) {
              sumRe += env * std::cos(arg);
              sumIm += env * std::sin(arg);
              sumEnv += env;
              continue;
            }
            g.re.at<float>(y + r, x + r) = static_cast<float>(env * std::cos(arg) - cRe * env);
            g.im.at<float>(y + r, x + r) = static_cast<float>(env * std::sin(arg) - cIm * env);
          }
        }
      }
      out.push_back(std::move(g));
    }
  }
  return out;
}

GaborEnergy directGaborEnergy(const cv::Mat& gray, const GaborBankParams& params) {
  const auto kernels = makeGaborKernels(params);
  if (gray.empty() || gray.channels() != 1) throw Error("gabor.input", "expected a 1-channel image");
  cv::Mat f;
  gray.convertTo(f, CV_32F);
  const int N = params.orientations;
  std::vector<cv::Mat> e(static_cast<std::size_t>(N));
  for (auto& m : e) m = cv::Mat::zeros(f.size(), CV_32F);
  cv::Mat re, im;
  for (std::size_t i = 0; i < kernels.size(); ++i) {
    cv::filter2D(f, re, CV_32F, kernels[i].re, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::filter2D(f, im, CV_32F, kernels[i].im, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::Mat& acc = e[i % static_cast<std::size_t>(N)];
    cv::accumulateSquare(re, acc);
    cv::accumulateSquare(im, acc);
  }
  GaborEnergy out;
  cv::Mat sum = cv::Mat::zeros(f.size(), CV_32F);
  for (auto& m : e) {
    m *= 1.0 / params.scales;
    sum += m;
  }
  cv::merge(e, out.energy);
  out.intensity = sum * (1.0 / N);
  out.dominant.create(f.size(), CV_8UC1);
  for (int y = 0; y < f.rows; ++y) {
    const float* v = out.energy.ptr<float>(y);
    unsigned char* d = out.dominant.ptr<unsigned char>(y);
    for (int x = 0; x < f.cols; ++x)
      d[x] = static_cast<unsigned char>(std::max_element(v + x * N, v + x * N + N) - (v + x * N));
  }
  return out;
}

}  // namespace sylva::features
