// Learned linear colour index of the RGB-only spreading mode (spreading_colour_index.hpp).
#include "sylva/vegetation/spreading_colour_index.hpp"

#include <cmath>
#include <limits>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/detail/spreading_graph.hpp"
#include "sylva/vegetation/spreading_exposure.hpp"

namespace sylva::vegetation {

const ParamTable<ColourIndexWeights>& ColourIndexWeights::table() {
  using W = ColourIndexWeights;
  static const ParamTable<W> t = ParamTable<W>()
                                     .real("r", &W::r, Bounds::any(), "learned colour index: weight of r = R / S")
                                     .real("g", &W::g, Bounds::any(), "learned colour index: weight of g = G / S")
                                     .real("brightness", &W::brightness, Bounds::any(),
                                           "learned colour index: weight of ln(S / S_med)")
                                     .real("bias", &W::bias, Bounds::any(), "learned colour index: subtracted offset");
  return t;
}

namespace {

constexpr int kDims = 3;

// (r, g, ln(S / S_med)) of one pixel; false when S <= 0.
bool features(float red, float green, float blue, double logMedian, double f[kDims]) {
  const double s = static_cast<double>(red) + green + blue;
  if (!(s > 0.0)) return false;
  f[0] = red / s;
  f[1] = green / s;
  f[2] = std::log(s) - logMedian;
  return true;
}

// ln of the frame's median S (source units): 3 · sourceMax · exposureStatistic.
double logMedianSum(const MultispectralImage& img) {
  const double s = 3.0 * img.sourceMax() * exposureStatistic(img);
  return s > 0.0 ? std::log(s) : 0.0;
}

}  // namespace

cv::Mat colourIndex(const MultispectralImage& image, const ColourIndexWeights& w) {
  if (!image.hasRgb()) throw Error("image", "the colour index needs red, green and blue");
  const double logMed = logMedianSum(image);
  cv::Mat out(image.size(), CV_32F);
  const cv::Mat& valid = image.validMask();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < image.rows(); ++y) {
    const float* r = image.band(Band::Red).ptr<float>(y);
    const float* g = image.band(Band::Green).ptr<float>(y);
    const float* b = image.band(Band::Blue).ptr<float>(y);
    const unsigned char* v = valid.empty() ? nullptr : valid.ptr<unsigned char>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < image.cols(); ++x) {
      double f[kDims];
      if ((v && !v[x]) || !features(r[x], g[x], b[x], logMed, f)) {
        o[x] = nan;
        continue;
      }
      o[x] = static_cast<float>(w.r * f[0] + w.g * f[1] + w.brightness * f[2] - w.bias);
    }
  }
  return out;
}

ColourIndexLearningResult learnColourIndex(const LabelledImages& samples, int stride) {
  if (samples.empty()) throw Error("dataset", "no items to learn the colour index from");
  if (stride < 1) throw Error("stride", "must be >= 1");
  // Sums per class for the means and the within-class scatter, in item order (deterministic).
  double n[2] = {0, 0}, sum[2][kDims] = {}, sq[2][kDims][kDims] = {};
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const LabelledImage sample = samples.load(s);
    if (sample.truth.empty()) throw Error("dataset", "item " + sample.id + " has no truth mask");
    const MultispectralImage& img = sample.image;
    if (!img.hasRgb()) throw Error(sample.id, "the colour index needs red, green and blue");
    const cv::Mat& truth = sample.truth;
    if (truth.type() != CV_8UC1 || truth.size() != img.size())
      throw Error(sample.id, "the truth mask must be 8-bit, one channel, of the image's size");
    const double logMed = logMedianSum(img);
    for (int y = 0; y < img.rows(); y += stride) {
      const float* r = img.band(Band::Red).ptr<float>(y);
      const float* g = img.band(Band::Green).ptr<float>(y);
      const float* b = img.band(Band::Blue).ptr<float>(y);
      const unsigned char* t = truth.ptr<unsigned char>(y);
      for (int x = 0; x < img.cols(); x += stride) {
        double f[kDims];
        if (!features(r[x], g[x], b[x], logMed, f)) continue;
        const int c = t[x] ? 1 : 0;
        n[c] += 1;
        for (int i = 0; i < kDims; ++i) {
          sum[c][i] += f[i];
          for (int j = 0; j < kDims; ++j) sq[c][i][j] += f[i] * f[j];
        }
      }
    }
  }
  if (n[0] == 0 || n[1] == 0) throw Error("dataset", "the colour index needs plant and background pixels");
  cv::Matx33d within = cv::Matx33d::zeros();
  cv::Vec3d mean[2];
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < kDims; ++i) mean[c][i] = sum[c][i] / n[c];
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < kDims; ++i)
      for (int j = 0; j < kDims; ++j) within(i, j) += sq[c][i][j] / n[c] - mean[c][i] * mean[c][j];
  const cv::Vec3d w = within.inv(cv::DECOMP_SVD) * (mean[1] - mean[0]);
  ColourIndexLearningResult res;
  res.weights.r = w[0];
  res.weights.g = w[1];
  res.weights.brightness = w[2];
  res.weights.bias = 0.5 * (w.dot(mean[0]) + w.dot(mean[1]));
  res.plantSamples = static_cast<std::size_t>(n[1]);
  res.backgroundSamples = static_cast<std::size_t>(n[0]);
  return res;
}

}  // namespace sylva::vegetation
