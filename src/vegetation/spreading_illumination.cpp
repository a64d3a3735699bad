// Local shadow compensation of the spectral tests (spreading_illumination.hpp).
#include "sylva/vegetation/spreading_illumination.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sylva/core/error.hpp"

namespace sylva::vegetation {
namespace {

// The q-quantile of v (v reordered; v non-empty).
float quantileOf(std::vector<float>& v, double q) {
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

ShadowCompensation shadowCompensation(const MultispectralImage& image, const cv::Mat& exclude,
                                      const ShadowCompensationParams& p) {
  if (!image.has(Band::Red) || !image.has(Band::Nir)) throw Error("image", "shadow compensation needs red and nir");
  const int rows = image.rows(), cols = image.cols();
  const int side = std::max(8, static_cast<int>(std::lround(p.block * cols)));
  const int bx = (cols + side - 1) / side, by = (rows + side - 1) / side;
  const cv::Mat& red = image.band(Band::Red);
  const cv::Mat& nir = image.band(Band::Nir);
  const cv::Mat& valid = image.validMask();

  // Statistics over every second pixel of every second row, per block and over the frame.
  std::vector<std::vector<float>> blockBright(static_cast<std::size_t>(bx * by)), blockRatio(blockBright.size());
  std::vector<float> allBright, allRatio;
  for (int y = 0; y < rows; y += 2) {
    const float* r = red.ptr<float>(y);
    const float* n = nir.ptr<float>(y);
    const unsigned char* ok = valid.empty() ? nullptr : valid.ptr<unsigned char>(y);
    const unsigned char* ex = exclude.empty() ? nullptr : exclude.ptr<unsigned char>(y);
    for (int x = 0; x < cols; x += 2) {
      if ((ok && !ok[x]) || (ex && ex[x]) || !std::isfinite(r[x]) || !std::isfinite(n[x])) continue;
      const std::size_t b = static_cast<std::size_t>((y / side) * bx + x / side);
      const float bright = 0.5f * (r[x] + n[x]);
      blockBright[b].push_back(bright);
      allBright.push_back(bright);
      if (r[x] > 0.0f && n[x] > 0.0f) {
        const float lr = std::log(n[x] / r[x]);
        blockRatio[b].push_back(lr);
        allRatio.push_back(lr);
      }
    }
  }
  ShadowCompensation out;
  out.nirFactor = cv::Mat(image.size(), CV_32F, cv::Scalar(1.0));
  out.redFactor = cv::Mat(image.size(), CV_32F, cv::Scalar(1.0));
  if (allBright.empty() || allRatio.empty()) return out;
  const float b0 = quantileOf(allBright, 0.5);
  const float q0 = quantileOf(allRatio, p.soilQuantile);
  if (!(b0 > 0.0f)) return out;

  // Block values (a block with too few samples takes the frame's: no correction there).
  constexpr std::size_t kMinSamples = 16;
  cv::Mat relBright(by, bx, CV_32F), shift(by, bx, CV_32F);
  for (int j = 0; j < by; ++j)
    for (int i = 0; i < bx; ++i) {
      std::vector<float>& bb = blockBright[static_cast<std::size_t>(j * bx + i)];
      std::vector<float>& br = blockRatio[static_cast<std::size_t>(j * bx + i)];
      const bool enough = bb.size() >= kMinSamples && br.size() >= kMinSamples;
      relBright.at<float>(j, i) = enough ? quantileOf(bb, 0.5) / b0 : 1.0f;
      shift.at<float>(j, i) = enough ? quantileOf(br, p.soilQuantile) - q0 : 0.0f;
    }
  // Bilinear between block centres: resizing the grid to bx·side × by·side puts each block's value
  // on its centre; then crop to the frame.
  cv::Mat relFull, shiftFull;
  cv::resize(relBright, relFull, cv::Size(bx * side, by * side), 0, 0, cv::INTER_LINEAR);
  cv::resize(shift, shiftFull, cv::Size(bx * side, by * side), 0, 0, cv::INTER_LINEAR);
  const cv::Rect frame(0, 0, cols, rows);
  relFull = relFull(frame);
  shiftFull = shiftFull(frame);

  const float level = static_cast<float>(p.shadowLevel);
  const float ramp = 1.0f / (1.0f - level);
  const float logRamp = 1.0f / std::log(1.0f / level);
  constexpr float kDarkest = 0.01f;  // the gain never exceeds 100
  std::size_t shadowed = 0;
  for (int y = 0; y < rows; ++y) {
    const float* rb = relFull.ptr<float>(y);
    const float* d = shiftFull.ptr<float>(y);
    float* nf = out.nirFactor.ptr<float>(y);
    float* rf = out.redFactor.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const float lb = std::log(std::max(rb[x], kDarkest));
      // Brightness: both ways, in proportion to |ln r| up to ln(1/shadowLevel).
      const float gain = std::exp(-lb * std::min(1.0f, std::abs(lb) * logRamp));
      // NIR/red shift: only in darker neighbourhoods (a shadow), in proportion to the darkening.
      const float w = std::clamp((1.0f - rb[x]) * ramp, 0.0f, 1.0f);
      shadowed += w > 0.0f;
      rf[x] = gain;
      nf[x] = gain * std::exp(-w * std::max(d[x], 0.0f));
    }
  }
  out.shadowShare = static_cast<double>(shadowed) / static_cast<double>(image.size().area());
  return out;
}

MultispectralImage applyShadowCompensation(const MultispectralImage& image, const ShadowCompensation& c) {
  MultispectralImage out = image;  // shares the other planes
  out.setBand(Band::Red, image.band(Band::Red).mul(c.redFactor));
  out.setBand(Band::Nir, image.band(Band::Nir).mul(c.nirFactor));
  return out;
}

}  // namespace sylva::vegetation
