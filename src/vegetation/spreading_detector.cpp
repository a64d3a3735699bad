// SpreadingDetector: steps 1–7 of §6.4 (see spreading_detector.hpp and docs/methods.md).
#include "sylva/vegetation/spreading_detector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <utility>

#include "sylva/core/error.hpp"
#include "sylva/features/color.hpp"
#include "sylva/spectral/threshold.hpp"
#include "sylva/vegetation/spreading_exposure.hpp"

namespace sylva::vegetation {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Helmert contrasts of n planes: h_k = (Σ_{m<k} b_m − k·b_k) / √(k(k+1)), k = 1..n−1 — an
// orthonormal basis of the plane orthogonal to (1, …, 1), so an equal shift of every plane leaves
// every h_k unchanged (Property 4). For (R, G, B) these are −O1 and O2 of eq. 6.2. One plane: the
// plane itself (no chromatic axis exists).
std::vector<cv::Mat> helmert(const std::vector<cv::Mat>& planes) {
  const int n = static_cast<int>(planes.size());
  if (n == 1) return {planes[0].clone()};
  std::vector<cv::Mat> out;
  for (int k = 1; k < n; ++k) {
    const float norm = static_cast<float>(1.0 / std::sqrt(static_cast<double>(k) * (k + 1)));
    cv::Mat h(planes[0].size(), CV_32F);
    for (int y = 0; y < h.rows; ++y) {
      float* o = h.ptr<float>(y);
      const float* bk = planes[static_cast<std::size_t>(k)].ptr<float>(y);
      for (int x = 0; x < h.cols; ++x) o[x] = -static_cast<float>(k) * bk[x];
      for (int m = 0; m < k; ++m) {
        const float* bm = planes[static_cast<std::size_t>(m)].ptr<float>(y);
        for (int x = 0; x < h.cols; ++x) o[x] += bm[x];
      }
      for (int x = 0; x < h.cols; ++x) o[x] *= norm;
    }
    out.push_back(std::move(h));
  }
  return out;
}

// Every pixel's value replaced by the mean of the finite values of its superpixel (NaN pixels
// and pixels without a superpixel stay NaN; a region without a finite value gives NaN).
cv::Mat regionMean(const cv::Mat& values, const Segmentation& seg) {
  std::vector<double> sum(static_cast<std::size_t>(seg.count), 0.0);
  std::vector<std::size_t> n(static_cast<std::size_t>(seg.count), 0);
  for (int y = 0; y < values.rows; ++y) {
    const float* v = values.ptr<float>(y);
    const int* l = seg.labels.ptr<int>(y);
    for (int x = 0; x < values.cols; ++x)
      if (l[x] >= 0 && std::isfinite(v[x])) {
        sum[static_cast<std::size_t>(l[x])] += v[x];
        ++n[static_cast<std::size_t>(l[x])];
      }
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(values.size(), CV_32F);
  for (int y = 0; y < values.rows; ++y) {
    const float* v = values.ptr<float>(y);
    const int* l = seg.labels.ptr<int>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < values.cols; ++x) {
      const std::size_t r = static_cast<std::size_t>(l[x]);
      o[x] = (l[x] < 0 || !std::isfinite(v[x]) || n[r] == 0) ? nan : static_cast<float>(sum[r] / static_cast<double>(n[r]));
    }
  }
  return out;
}

}  // namespace

std::vector<cv::Mat> spreadingChroma(const MultispectralImage& img, const SpreadingParams& p) {
  ColourSpace cs = p.colourSpace;
  if (cs == ColourSpace::Auto) cs = img.hasRgb() ? ColourSpace::Opponent : ColourSpace::VisibleAndNir;
  if (cs == ColourSpace::Opponent) {
    if (!img.hasRgb())
      throw Error("spreading.colourSpace", "opponent colour (eq. 6.2) needs red, green and blue");
    const features::OpponentImage o = features::opponentSpreading(img);
    return {o.o1, o.o2};
  }
  std::vector<cv::Mat> planes;
  for (Band b : {Band::Red, Band::Green, Band::Blue, Band::Nir})
    if (img.has(b)) planes.push_back(img.normalised(b));
  if (planes.empty()) throw Error("image", "has no bands");
  return helmert(planes);
}

namespace {

}  // namespace

// ---- lighting check ---------------------------------------------------------------------------
Lighting checkLighting(const MultispectralImage& image, const SpreadingParams& p) {
  std::vector<cv::Mat> vis;
  for (Band b : {Band::Red, Band::Green, Band::Blue})
    if (image.has(b)) vis.push_back(image.normalised(b));
  if (vis.empty()) return Lighting::Good;
  const float sat = static_cast<float>(p.saturatedLevel), dark = static_cast<float>(p.darkLevel);
  const float inv = 1.0f / static_cast<float>(vis.size());
  std::size_t nSat = 0, nDark = 0, n = 0;
  const cv::Mat& valid = image.validMask();
  for (int y = 0; y < image.rows(); ++y) {
    const unsigned char* v = valid.empty() ? nullptr : valid.ptr<unsigned char>(y);
    for (int x = 0; x < image.cols(); ++x) {
      if (v && !v[x]) continue;
      float mx = -1.0f, sum = 0.0f;
      for (const cv::Mat& m : vis) {
        const float q = m.ptr<float>(y)[x];
        mx = std::max(mx, q);
        sum += q;
      }
      ++n;
      nSat += mx >= sat;
      nDark += sum * inv <= dark;
    }
  }
  if (n == 0) return Lighting::Good;
  const double s = static_cast<double>(nSat) / static_cast<double>(n);
  const double d = static_cast<double>(nDark) / static_cast<double>(n);
  return (s > p.saturatedShare || d > p.darkShare) ? Lighting::Harsh : Lighting::Good;
}

// ---- graph ------------------------------------------------------------------------------------
double SpreadingGraph::dissimilarity(int i, int j, const SpreadingParams& p) const {
  double t = static_cast<double>(texture[static_cast<std::size_t>(i)]) -
             static_cast<double>(texture[static_cast<std::size_t>(j)]);
  if (p.textureSign == TextureSign::Absolute) t = std::abs(t);
  const float* a = colour.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(dims);
  const float* b = colour.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(dims);
  double c2 = 0.0;
  for (int k = 0; k < dims; ++k) {
    const double d = static_cast<double>(a[k]) - static_cast<double>(b[k]);
    c2 += d * d;
  }
  return p.w1 * t + p.w2 * p.colourScale * std::sqrt(c2);
}

SpreadingGraph buildSpreadingGraph(const SpreadingInputs& in, const SpreadingParams& p) {
  SpreadingGraph g;
  const cv::Mat& labels = in.superpixels.labels;
  const int rows = labels.rows, cols = labels.cols;
  g.dims = static_cast<int>(in.chroma.size());
  const std::size_t dims = static_cast<std::size_t>(g.dims);
  if (p.spreadUnit == SpreadUnit::Pixel) {
    g.nodes = rows * cols;
    g.colour.resize(static_cast<std::size_t>(g.nodes) * dims);
    g.texture.resize(static_cast<std::size_t>(g.nodes));
    for (int y = 0; y < rows; ++y) {
      const int* l = labels.ptr<int>(y);
      for (int x = 0; x < cols; ++x) {
        const std::size_t n = static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(x);
        for (std::size_t k = 0; k < dims; ++k) g.colour[n * dims + k] = in.chroma[k].ptr<float>(y)[x];
        g.texture[n] = l[x] >= 0 ? in.regionTexture[static_cast<std::size_t>(l[x])] : 0.0f;
      }
    }
    // CSR of the grid: pixels with label -1 (invalid) get no edges.
    static const int dx8[8] = {-1, 0, 1, -1, 1, -1, 0, 1}, dy8[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
    static const int dx4[4] = {0, -1, 1, 0}, dy4[4] = {-1, 0, 0, 1};
    const int nb = p.connectivity == 8 ? 8 : 4;
    const int* dxs = nb == 8 ? dx8 : dx4;
    const int* dys = nb == 8 ? dy8 : dy4;
    g.offset.assign(static_cast<std::size_t>(g.nodes) + 1, 0);
    g.adj.reserve(static_cast<std::size_t>(g.nodes) * static_cast<std::size_t>(nb));
    for (int y = 0; y < rows; ++y) {
      const int* l = labels.ptr<int>(y);
      for (int x = 0; x < cols; ++x) {
        const int n = y * cols + x;
        if (l[x] >= 0) {
          for (int k = 0; k < nb; ++k) {
            const int yy = y + dys[k], xx = x + dxs[k];
            if (yy < 0 || yy >= rows || xx < 0 || xx >= cols) continue;
            if (labels.ptr<int>(yy)[xx] < 0) continue;
            g.adj.push_back(yy * cols + xx);
          }
        }
        g.offset[static_cast<std::size_t>(n) + 1] = static_cast<int>(g.adj.size());
      }
    }
    return g;
  }

  // Superpixel graph: node = region, colour = region mean of the chromatic planes (double sums in
  // raster order), adjacency = regions that touch through a 4- (or 8-) neighbour pixel pair.
  const int count = in.superpixels.count;
  g.nodes = count;
  std::vector<double> sums(static_cast<std::size_t>(count) * dims, 0.0);
  std::vector<std::size_t> npix(static_cast<std::size_t>(count), 0);
  std::vector<std::uint64_t> pairs;
  auto addPair = [&pairs](int a, int b) {
    if (a > b) std::swap(a, b);
    const std::uint64_t key = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
    if (pairs.empty() || pairs.back() != key) pairs.push_back(key);
  };
  for (int y = 0; y < rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* ln = y + 1 < rows ? labels.ptr<int>(y + 1) : nullptr;
    for (int x = 0; x < cols; ++x) {
      const int a = l[x];
      if (a < 0) continue;
      const std::size_t ai = static_cast<std::size_t>(a);
      ++npix[ai];
      for (std::size_t k = 0; k < dims; ++k) sums[ai * dims + k] += in.chroma[k].ptr<float>(y)[x];
      if (x + 1 < cols && l[x + 1] >= 0 && l[x + 1] != a) addPair(a, l[x + 1]);
      if (ln) {
        if (ln[x] >= 0 && ln[x] != a) addPair(a, ln[x]);
        if (p.connectivity == 8) {
          if (x + 1 < cols && ln[x + 1] >= 0 && ln[x + 1] != a) addPair(a, ln[x + 1]);
          if (x > 0 && ln[x - 1] >= 0 && ln[x - 1] != a) addPair(a, ln[x - 1]);
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  g.colour.resize(static_cast<std::size_t>(count) * dims);
  for (std::size_t r = 0; r < static_cast<std::size_t>(count); ++r)
    for (std::size_t k = 0; k < dims; ++k)
      g.colour[r * dims + k] = npix[r] ? static_cast<float>(sums[r * dims + k] / static_cast<double>(npix[r])) : 0.0f;
  g.texture.assign(in.regionTexture.begin(), in.regionTexture.end());
  g.texture.resize(static_cast<std::size_t>(count), 0.0f);
  std::vector<int> degree(static_cast<std::size_t>(count), 0);
  for (std::uint64_t k : pairs) {
    ++degree[static_cast<std::size_t>(k >> 32)];
    ++degree[static_cast<std::size_t>(k & 0xffffffffu)];
  }
  g.offset.assign(static_cast<std::size_t>(count) + 1, 0);
  for (std::size_t r = 0; r < static_cast<std::size_t>(count); ++r) g.offset[r + 1] = g.offset[r] + degree[r];
  g.adj.resize(static_cast<std::size_t>(g.offset.back()));
  std::vector<int> fill(g.offset.begin(), g.offset.end() - 1);
  // Pairs are sorted by (a, b), so every node's list ends up in ascending neighbour order.
  for (std::uint64_t k : pairs) {
    const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
    g.adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(a)]++)] = b;
  }
  for (std::uint64_t k : pairs) {
    const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
    g.adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(b)]++)] = a;
  }
  for (std::size_t r = 0; r < static_cast<std::size_t>(count); ++r)
    std::sort(g.adj.begin() + g.offset[r], g.adj.begin() + g.offset[r + 1]);
  return g;
}

// ---- steps 3–4 ----------------------------------------------------------------------------------
std::vector<unsigned char> visionSpread(const SpreadingGraph& g, const std::vector<unsigned char>& tree,
                                        const SpreadingParams& p, double spreadScale) {
  if (static_cast<int>(tree.size()) != g.nodes) throw Error("tree", "size differs from the graph's node count");
  std::vector<unsigned char> in(tree.size());
  std::vector<int> queue;
  queue.reserve(tree.size());
  // D_ip of each node; NaN marks a root (no parent), whose D_ip = 1/ζ at the time it is visited.
  std::vector<double> dParent(tree.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t n = 0; n < tree.size(); ++n) {
    in[n] = tree[n] ? 1 : 0;
    if (in[n]) queue.push_back(static_cast<int>(n));
  }
  double zeta = static_cast<double>(queue.size());
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int i = queue[head];
    const double di = std::isnan(dParent[static_cast<std::size_t>(i)]) ? 1.0 / zeta : dParent[static_cast<std::size_t>(i)];
    for (int e = g.offset[static_cast<std::size_t>(i)]; e < g.offset[static_cast<std::size_t>(i) + 1]; ++e) {
      const int j = g.adj[static_cast<std::size_t>(e)];
      if (in[static_cast<std::size_t>(j)]) continue;
      const double dij = g.dissimilarity(i, j, p);
      if (dij <= di) {
        in[static_cast<std::size_t>(j)] = 1;
        dParent[static_cast<std::size_t>(j)] = dij + spreadScale / zeta;
        zeta += 1.0;
        queue.push_back(j);
      }
    }
  }
  return in;
}

// ---- detector -----------------------------------------------------------------------------------
SpreadingDetector::SpreadingDetector(SpreadingParams params) : params_(std::move(params)) { params_.validate(); }

SpreadingInputs SpreadingDetector::prepare(const MultispectralImage& source, SpreadingTimings* ms) const {
  const SpreadingParams& p = params_;
  if (source.empty()) throw Error("image", "is empty");
  SpreadingInputs in;
  SpreadingTimings local;
  SpreadingTimings& t = ms ? *ms : local;

  // Step 1: exposure normalisation, the index maps and thresholds. Every stage below reads the
  // normalised frame; the ratio indices are the same on it as on the source.
  auto t0 = Clock::now();
  SeedSource src = p.seedSource;
  if (src == SeedSource::Auto)
    src = (source.has(Band::Red) && source.has(Band::Nir)) ? SeedSource::NdviMndvi : SeedSource::RgbIndex;
  if (src == SeedSource::RgbIndex && !source.hasRgb())
    throw Error("image", "the spreading detector needs red + nir, or red + green + blue for the RGB-only mode");
  const ExposureNormalised exposure = normaliseExposure(source, p, src == SeedSource::RgbIndex);
  const MultispectralImage& image = exposure.image;
  in.exposureGain = exposure.gain;
  in.undecided = exposure.undecided;
  if (src == SeedSource::NdviMndvi) {
    in.seedIndex = spectral::computeIndex(spectral::IndexKind::Ndvi, image, p.indexParams);
    if (p.useMndvi) in.seedIndex2 = spectral::computeIndex(spectral::IndexKind::Mndvi, image, p.indexParams);
    in.tUp = p.tauUp;
    in.tLow = p.tauLow;
    in.eUp = p.etaUp;
    in.eLow = p.etaLow;
  } else {
    in.rgbOnly = true;
    in.seedIndex = p.rgbColourIndex ? colourIndex(image, p.colourIndex)
                                    : spectral::computeIndex(p.rgbIndex, image, p.indexParams);
  }
  // Undecided (clipped) pixels have no index value: they neither seed nor enter the thresholds.
  if (!in.undecided.empty()) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    in.seedIndex.setTo(nan, in.undecided);
    if (!in.seedIndex2.empty()) in.seedIndex2.setTo(nan, in.undecided);
  }
  in.lighting = checkLighting(image, p);
  in.chroma = spreadingChroma(image, p);
  t.seeds += msSince(t0);

  // Step 2: superpixels of the colour bands and the Gabor bank, which does not depend on the
  // superpixels, run as two concurrent tasks (on one thread they run one after the other; each
  // task's arithmetic is the same either way, so the results do not depend on the thread count).
  // Then the region part of the texture (T_d against each superpixel's orientation, T_R).
  std::vector<Band> segBands;
  if (image.hasRgb())
    segBands = {Band::Red, Band::Green, Band::Blue};
  else
    segBands = image.bands();
  TextureBand tb = p.textureBand;
  if (tb == TextureBand::Auto) tb = image.hasRgb() || !image.has(Band::Nir) ? TextureBand::VisibleGrey : TextureBand::Nir;
  if (tb == TextureBand::Nir && !image.has(Band::Nir))
    throw Error("spreading.textureBand", "nir texture needs the nir band, which the image lacks");
  const cv::Mat gray = tb == TextureBand::Nir ? features::textureGray(image, Band::Nir) : features::textureGray(image);
  const features::GaborBank bank(p.texture.bank);
  features::GaborEnergy energy;
  std::exception_ptr failure[2];
  double taskMs[2] = {0.0, 0.0};
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& range) {
    for (int task = range.start; task < range.end; ++task) {
      const auto start = Clock::now();
      try {
        if (task == 0) {
          segmentation::Workspace ws;
          in.superpixels = segmentation::segmentImage(image, segBands, p.segmentation, &ws);
        } else {
          bank.energy(gray, energy);
        }
      } catch (...) {
        failure[task] = std::current_exception();
      }
      taskMs[task] = msSince(start);
    }
  }, 2);
  for (const std::exception_ptr& e : failure)
    if (e) std::rethrow_exception(e);
  t.segmentation += taskMs[0];
  t0 = Clock::now();
  const features::UnstructuredTextureEstimator est(p.texture);
  features::UnstructuredTexture tex = est.fromEnergy(std::move(energy), in.superpixels);
  in.regionTexture = std::move(tex.confidence);
  in.textureConfidence = tex.confidenceMap;
  t.texture += taskMs[1] + msSince(t0);
  if (in.rgbOnly) {
    t0 = Clock::now();
    if (p.regionMeanIndex) in.seedIndex = regionMean(in.seedIndex, in.superpixels);
    if (p.rgbThreshold == RgbThreshold::Fixed) {
      in.tUp = p.rgbTauUp;
      in.tLow = p.rgbTauLow;
    } else {
      // Otsu splits plant from background; a second Otsu over the plant side picks the confident
      // (the "chlorophyll-rich") part as seeds.
      in.tLow = spectral::otsuThreshold(in.seedIndex);
      cv::Mat upper;
      cv::compare(in.seedIndex, in.tLow, upper, cv::CMP_GE);
      try {
        in.tUp = spectral::otsuThreshold(in.seedIndex, upper);
      } catch (const Error&) {
        in.tUp = in.tLow;  // fewer than two distinct values above t_low
      }
    }
    in.eUp = in.eLow = std::numeric_limits<double>::quiet_NaN();
    t.seeds += msSince(t0);
  }
  return in;
}

SpreadingResult SpreadingDetector::spread(const SpreadingInputs& in, SpreadingTimings* ms) const {
  const SpreadingParams& p = params_;
  SpreadingResult r;
  SpreadingTimings local;
  SpreadingTimings& t = ms ? *ms : local;
  r.rgbOnly = in.rgbOnly;
  r.lighting = in.lighting;
  r.exposureGain = in.exposureGain;
  r.undecidedPixels = in.undecided.empty() ? 0 : cv::countNonZero(in.undecided);
  r.superpixels = in.superpixels;
  r.textureConfidence = in.textureConfidence;
  r.spreadScaleUsed = (p.autoSpreadScale && in.lighting == Lighting::Harsh) ? p.spreadScaleHarsh : p.spreadScale;
  const cv::Mat& labels = in.superpixels.labels;
  const bool pixelUnit = p.spreadUnit == SpreadUnit::Pixel;
  const int rows = labels.rows, cols = labels.cols;
  const std::size_t npix = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  const int rounds = p.maxIterations;

  // Step 5's thresholds of every round, τ_k = (τ_{k−1} + τ_low)/2 (k = 1..rounds), and for every
  // pixel the first round whose SRbS holds it (0 = seed, rounds + 1 = never). Both sequences only
  // decrease, so SRbS_k = {enter <= k} and every round's SRbS test is one comparison.
  auto t0 = Clock::now();
  std::vector<float> tauK(static_cast<std::size_t>(rounds) + 1), etaK(static_cast<std::size_t>(rounds) + 1);
  {
    double tau = in.tUp, eta = in.eUp;
    tauK[0] = static_cast<float>(tau);
    etaK[0] = static_cast<float>(eta);
    for (int k = 1; k <= rounds; ++k) {
      tau = 0.5 * (tau + in.tLow);
      eta = 0.5 * (eta + in.eLow);
      tauK[static_cast<std::size_t>(k)] = static_cast<float>(tau);
      etaK[static_cast<std::size_t>(k)] = static_cast<float>(eta);
    }
  }
  const bool two = !in.seedIndex2.empty();
  std::vector<std::uint16_t> enter(npix);
  std::vector<std::size_t> enterCount(static_cast<std::size_t>(rounds) + 2, 0);
  for (int y = 0; y < rows; ++y) {
    const float* a = in.seedIndex.ptr<float>(y);
    const float* b = two ? in.seedIndex2.ptr<float>(y) : nullptr;
    const unsigned char* und = in.undecided.empty() ? nullptr : in.undecided.ptr<unsigned char>(y);
    std::uint16_t* e = enter.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(cols);
    for (int x = 0; x < cols; ++x) {
      const float va = a[x], vb = b ? b[x] : 0.0f;
      auto passes = [&](int k) {
        return va >= tauK[static_cast<std::size_t>(k)] && (!b || vb >= etaK[static_cast<std::size_t>(k)]);
      };
      int k = rounds + 1;
      if (passes(rounds)) {  // binary search for the first passing round (monotone in k)
        int lo = 0, hi = rounds;
        while (lo < hi) {
          const int mid = (lo + hi) / 2;
          if (passes(mid)) hi = mid; else lo = mid + 1;
        }
        k = lo;
      }
      if (und && und[x]) k = p.clippedFollowVision ? 1 : rounds + 1;
      e[x] = static_cast<std::uint16_t>(k);
      ++enterCount[static_cast<std::size_t>(k)];
    }
  }
  r.seedMask.create(labels.size(), CV_8U);
  std::vector<unsigned char> inVegPix(npix, 0);
  // Round at which each pixel joined sVeg (0 = seed); rounds + 1 = never. Gives the score map.
  std::vector<std::uint16_t> joined(npix, static_cast<std::uint16_t>(rounds + 1));
  std::size_t vegCount = 0;
  for (int y = 0; y < rows; ++y) {
    unsigned char* o = r.seedMask.ptr<unsigned char>(y);
    const std::uint16_t* e = enter.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(cols);
    unsigned char* v = inVegPix.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(cols);
    for (int x = 0; x < cols; ++x) {
      o[x] = e[x] == 0 ? 255 : 0;
      v[x] = e[x] == 0;
      vegCount += e[x] == 0;
      if (e[x] == 0) joined[static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(x)] = 0;
    }
  }
  t.seeds += msSince(t0);

  // The graph and, per node, its pixels (CSR by node id, raster order) and its sVeg count.
  t0 = Clock::now();
  const SpreadingGraph g = buildSpreadingGraph(in, p);
  std::vector<int> pixStart, pixList;
  std::vector<std::size_t> nodeVeg(static_cast<std::size_t>(g.nodes), 0);
  if (!pixelUnit) {
    pixStart.assign(static_cast<std::size_t>(g.nodes) + 1, 0);
    for (int y = 0; y < rows; ++y) {
      const int* l = labels.ptr<int>(y);
      for (int x = 0; x < cols; ++x)
        if (l[x] >= 0) ++pixStart[static_cast<std::size_t>(l[x]) + 1];
    }
    for (std::size_t n = 0; n < static_cast<std::size_t>(g.nodes); ++n) pixStart[n + 1] += pixStart[n];
    pixList.resize(static_cast<std::size_t>(pixStart.back()));
    std::vector<int> fill(pixStart.begin(), pixStart.end() - 1);
    for (int y = 0; y < rows; ++y) {
      const int* l = labels.ptr<int>(y);
      for (int x = 0; x < cols; ++x) {
        if (l[x] < 0) continue;
        const int pix = y * cols + x;
        pixList[static_cast<std::size_t>(fill[static_cast<std::size_t>(l[x])]++)] = pix;
        nodeVeg[static_cast<std::size_t>(l[x])] += inVegPix[static_cast<std::size_t>(pix)];
      }
    }
  } else {
    for (std::size_t n = 0; n < npix; ++n) nodeVeg[n] = inVegPix[n];
  }
  t.visionSpreading += msSince(t0);

  auto nodeOf = [&](std::size_t pix) {
    if (pixelUnit) return static_cast<int>(pix);
    const std::size_t c = static_cast<std::size_t>(cols);
    return labels.ptr<int>(static_cast<int>(pix / c))[pix % c];
  };
  std::vector<unsigned char> vbs;
  std::size_t srbsCount = enterCount[0];  // |SRbS_k|, cumulative
  for (int it = 1; it <= rounds; ++it) {
    // Steps 3–4: tree nodes from sVeg, vision-based spreading.
    t0 = Clock::now();
    std::vector<unsigned char> tree(static_cast<std::size_t>(g.nodes), 0);
    for (std::size_t n = 0; n < tree.size(); ++n) {
      const double size = pixelUnit ? 1.0 : static_cast<double>(pixStart[n + 1] - pixStart[n]);
      tree[n] = nodeVeg[n] > 0 && static_cast<double>(nodeVeg[n]) >= p.treeShare * size;
    }
    vbs = visionSpread(g, tree, p, r.spreadScaleUsed);
    t.visionSpreading += msSince(t0);

    // Steps 5–7 on the pixels of the VbS nodes: added = VbS ∩ SRbS_it outside sVeg. sVeg ⊂ SRbS
    // always (seeds pass every round's thresholds, added pixels passed an earlier, stricter one),
    // so |SRbS \ sVeg| = |SRbS| − |sVeg|.
    t0 = Clock::now();
    srbsCount += enterCount[static_cast<std::size_t>(it)];
    std::size_t vbsOut = 0, vbsSrbsOut = 0;
    std::vector<std::size_t> addedPix;
    auto visit = [&](std::size_t pix) {
      if (inVegPix[pix]) return;
      ++vbsOut;
      if (enter[pix] <= it) {
        ++vbsSrbsOut;
        addedPix.push_back(pix);
      }
    };
    for (std::size_t n = 0; n < vbs.size(); ++n) {
      if (!vbs[n]) continue;
      if (pixelUnit) {
        visit(n);
      } else {
        for (int k = pixStart[n]; k < pixStart[n + 1]; ++k) visit(static_cast<std::size_t>(pixList[static_cast<std::size_t>(k)]));
      }
    }
    const std::size_t candidates = vbsOut + (srbsCount - vegCount) - vbsSrbsOut;
    for (std::size_t pix : addedPix) {
      inVegPix[pix] = 1;
      joined[pix] = static_cast<std::uint16_t>(it);
      ++nodeVeg[static_cast<std::size_t>(nodeOf(pix))];
    }
    vegCount += addedPix.size();
    t.spectralSpreading += msSince(t0);
    r.iterations = it;
    r.etaFinal = two ? static_cast<double>(etaK[static_cast<std::size_t>(it)]) : std::numeric_limits<double>::quiet_NaN();
    const double ratio = candidates ? static_cast<double>(addedPix.size()) / static_cast<double>(candidates) : 0.0;
    r.addedRatio.push_back(ratio);
    if (ratio <= p.tolerance) break;
  }
  // τ of the last round in double (tauK holds the float the comparisons used).
  {
    double tau = in.tUp;
    for (int k = 0; k < r.iterations; ++k) tau = 0.5 * (tau + in.tLow);
    r.tauFinal = tau;
  }

  // Output masks of the last round.
  t0 = Clock::now();
  r.mask.create(labels.size(), CV_8U);
  r.visionMask.create(labels.size(), CV_8U);
  r.spectralMask.create(labels.size(), CV_8U);
  r.score.create(labels.size(), CV_32F);
  std::vector<float> roundScore(static_cast<std::size_t>(rounds) + 2, 0.0f);
  for (int k = 0; k <= rounds; ++k) roundScore[static_cast<std::size_t>(k)] = std::ldexp(1.0f, -k);
  for (int y = 0; y < rows; ++y) {
    float* sc = r.score.ptr<float>(y);
    const int* l = labels.ptr<int>(y);
    unsigned char* m = r.mask.ptr<unsigned char>(y);
    unsigned char* v = r.visionMask.ptr<unsigned char>(y);
    unsigned char* s = r.spectralMask.ptr<unsigned char>(y);
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(cols);
    for (int x = 0; x < cols; ++x) {
      const std::size_t pix = row + static_cast<std::size_t>(x);
      m[x] = inVegPix[pix] ? 255 : 0;
      sc[x] = roundScore[joined[pix]];
      const std::size_t n = pixelUnit ? pix : static_cast<std::size_t>(l[x]);
      v[x] = (l[x] >= 0 && vbs[n]) ? 255 : 0;
      s[x] = enter[pix] <= r.iterations ? 255 : 0;
    }
  }
  t.spectralSpreading += msSince(t0);
  return r;
}

SpreadingResult SpreadingDetector::detect(const MultispectralImage& image) const {
  const auto start = Clock::now();
  SpreadingTimings t;
  const SpreadingInputs in = prepare(image, &t);
  SpreadingResult r = spread(in, &t);
  t.total = msSince(start);
  r.ms = t;
  return r;
}

}  // namespace sylva::vegetation
