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
#include "sylva/spectral/threshold.hpp"
#include "sylva/vegetation/detail/spreading_graph.hpp"
#include "sylva/vegetation/spreading_exposure.hpp"

namespace sylva::vegetation {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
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

// The floor above which a lower-bound (NIR-clipped) pixel's NDVI says "not soil": halfway between
// the frame's median NDVI (the soil in a frame that is mostly soil; higher, so stricter, when
// plants cover most of it) and tauLow. A bound never exceeds the true NDVI, so a soil pixel's
// bound is at most its own NDVI, i.e. near the median.
double lowerBoundFloor(const cv::Mat& ndvi, double tauLow) {
  std::vector<float> v;
  v.reserve(ndvi.total() / 4 + 1);
  for (int y = 0; y < ndvi.rows; y += 2) {
    const float* a = ndvi.ptr<float>(y);
    for (int x = 0; x < ndvi.cols; x += 2)
      if (std::isfinite(a[x])) v.push_back(a[x]);
  }
  if (v.empty()) return tauLow;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return std::min(tauLow, 0.5 * (static_cast<double>(*mid) + tauLow));
}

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

// ---- detector -----------------------------------------------------------------------------------
StageTimings spreadingStageTimings() {
  StageTimings t;
  for (const char* stage : kSpreadingStages) t.declare(stage);
  return t;
}

SpreadingDetector::SpreadingDetector(SpreadingParams params) : params_(std::move(params)) { params_.validate(); }

SpreadingInputs SpreadingDetector::prepare(const MultispectralImage& source, StageTimings* ms) const {
  const SpreadingParams& p = params_;
  if (source.empty()) throw Error("image", "is empty");
  SpreadingInputs in;
  StageTimings local;
  StageTimings& t = ms ? *ms : local;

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
    // The spectral tests read the shadow-compensated bands (spreading_illumination.hpp); clipped
    // pixels stay out of its statistics.
    MultispectralImage spectralFrame = image;
    if (p.shadowCompensate) {
      cv::Mat clipped;
      if (!exposure.undecided.empty()) clipped = exposure.undecided.clone();
      if (!exposure.lowerBound.empty()) clipped = clipped.empty() ? exposure.lowerBound.clone() : (clipped | exposure.lowerBound);
      spectralFrame = applyShadowCompensation(image, shadowCompensation(image, clipped, p.shadow));
    }
    in.seedIndex = spectral::computeIndex(spectral::IndexKind::Ndvi, spectralFrame, p.indexParams);
    if (p.useMndvi) in.seedIndex2 = spectral::computeIndex(spectral::IndexKind::Mndvi, spectralFrame, p.indexParams);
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
  // NIR clipped, red not: the NDVI as measured is a lower bound of the true NDVI; the MNDVI gate
  // (a NIR-brightness test) passes, since no NIR is brighter than a clipped one.
  in.lowerBound = exposure.lowerBound;
  if (!in.lowerBound.empty() && !in.seedIndex2.empty()) in.seedIndex2.setTo(1.0f, in.lowerBound);
  if (!in.lowerBound.empty() && p.boundFollowVision) in.boundFloor = lowerBoundFloor(in.seedIndex, in.tLow);
  in.lighting = checkLighting(image, p);
  in.chroma = detail::spreadingChroma(image, p);
  t.add("seeds", msSince(t0));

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
  t.add("segmentation", taskMs[0]);
  t0 = Clock::now();
  const features::UnstructuredTextureEstimator est(p.texture);
  features::UnstructuredTexture tex = est.fromEnergy(std::move(energy), in.superpixels);
  in.regionTexture = std::move(tex.confidence);
  in.textureConfidence = tex.confidenceMap;
  t.add("texture", taskMs[1] + msSince(t0));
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
    t.add("seeds", msSince(t0));
  }
  return in;
}

// ---- steps 3–7 in stages -------------------------------------------------------------------------
namespace {

// Step 5's thresholds of every round, τ_k = (τ_{k−1} + τ_low)/2 (k = 1..rounds; k = 0: the seed
// thresholds), as the floats the comparisons use.
struct ThresholdSchedule {
  std::vector<float> tau, eta;
};
ThresholdSchedule thresholdSchedule(const SpreadingInputs& in, int rounds) {
  ThresholdSchedule s{std::vector<float>(static_cast<std::size_t>(rounds) + 1),
                      std::vector<float>(static_cast<std::size_t>(rounds) + 1)};
  double tau = in.tUp, eta = in.eUp;
  s.tau[0] = static_cast<float>(tau);
  s.eta[0] = static_cast<float>(eta);
  for (int k = 1; k <= rounds; ++k) {
    tau = 0.5 * (tau + in.tLow);
    eta = 0.5 * (eta + in.eLow);
    s.tau[static_cast<std::size_t>(k)] = static_cast<float>(tau);
    s.eta[static_cast<std::size_t>(k)] = static_cast<float>(eta);
  }
  return s;
}

// τ of the last round in double (the schedule holds the float the comparisons used).
double finalTau(const SpreadingInputs& in, int iterations) {
  double tau = in.tUp;
  for (int k = 0; k < iterations; ++k) tau = 0.5 * (tau + in.tLow);
  return tau;
}

// For every pixel the first round whose SRbS holds it (0 = seed, rounds + 1 = never). Both
// threshold sequences only decrease, so SRbS_k = {enter <= k} and every round's SRbS test is one
// comparison. Spectrally undecided (clipped) pixels enter at round 1 when they follow the vision
// step, else never.
struct EntryRounds {
  std::vector<std::uint16_t> enter;  // per pixel, raster order
  std::vector<std::size_t> count;    // pixels per entry round 0..rounds + 1
};
EntryRounds entryRounds(const SpreadingInputs& in, const ThresholdSchedule& s, int rounds, bool clippedFollowVision) {
  const float floor = static_cast<float>(in.boundFloor);
  const int rows = in.seedIndex.rows, cols = in.seedIndex.cols;
  EntryRounds e{std::vector<std::uint16_t>(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)),
                std::vector<std::size_t>(static_cast<std::size_t>(rounds) + 2, 0)};
  const bool two = !in.seedIndex2.empty();
  // Raw pointers held in locals: the 8-bit loads below may alias anything, so members would be
  // reloaded on every pixel.
  const float* tauK = s.tau.data();
  const float* etaK = s.eta.data();
  std::size_t* count = e.count.data();
  for (int y = 0; y < rows; ++y) {
    const float* a = in.seedIndex.ptr<float>(y);
    const float* b = two ? in.seedIndex2.ptr<float>(y) : nullptr;
    const unsigned char* und = in.undecided.empty() ? nullptr : in.undecided.ptr<unsigned char>(y);
    const unsigned char* lb = in.lowerBound.empty() ? nullptr : in.lowerBound.ptr<unsigned char>(y);
    std::uint16_t* out = e.enter.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(cols);
    for (int x = 0; x < cols; ++x) {
      const float va = a[x], vb = b ? b[x] : 0.0f;
      auto passes = [&](int k) {
        return va >= tauK[k] && (!b || vb >= etaK[k]);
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
      if (und && und[x]) k = clippedFollowVision ? 1 : rounds + 1;
      // A NIR-clipped pixel whose NDVI bound is above the soil's but below the round's threshold
      // is undecided for the spectral test: from round 1 on the vision step decides it.
      if (lb && lb[x] && k > 1 && va >= floor) k = 1;
      out[x] = static_cast<std::uint16_t>(k);
      ++count[k];
    }
  }
  return e;
}

// sVeg as it grows: membership per pixel, the round each pixel joined (0 = seed, rounds + 1 =
// never; gives the score map) and its size.
struct VegetationSet {
  std::vector<unsigned char> member;
  std::vector<std::uint16_t> joined;
  std::size_t count = 0;
};
// Step 1: sVeg = SEEDS = {enter == 0}; also writes the seed mask.
VegetationSet seedSet(const EntryRounds& e, int rounds, cv::Size size, cv::Mat& seedMask) {
  const std::size_t npix = e.enter.size(), cols = static_cast<std::size_t>(size.width);
  VegetationSet v{std::vector<unsigned char>(npix, 0), std::vector<std::uint16_t>(npix, static_cast<std::uint16_t>(rounds + 1)), 0};
  seedMask.create(size, CV_8U);
  std::size_t seeds = 0;
  for (int y = 0; y < size.height; ++y) {
    // Row pointers in locals (8-bit stores may alias the vectors' members).
    unsigned char* o = seedMask.ptr<unsigned char>(y);
    const std::size_t row = static_cast<std::size_t>(y) * cols;
    const std::uint16_t* enter = e.enter.data() + row;
    unsigned char* member = v.member.data() + row;
    std::uint16_t* joined = v.joined.data() + row;
    for (std::size_t x = 0; x < cols; ++x) {
      const bool seed = enter[x] == 0;
      o[x] = seed ? 255 : 0;
      member[x] = seed;
      seeds += seed;
      if (seed) joined[x] = 0;
    }
  }
  v.count = seeds;
  return v;
}

// The pixels of every spreading-graph node (CSR by node id, raster order; in pixel units node =
// pixel) and each node's count of sVeg pixels.
struct NodePixels {
  bool pixelUnit = false;
  cv::Mat labels;
  std::vector<int> start, list;
  std::vector<std::size_t> veg;

  double size(std::size_t n) const { return pixelUnit ? 1.0 : static_cast<double>(start[n + 1] - start[n]); }
  int nodeOf(std::size_t pix) const {
    if (pixelUnit) return static_cast<int>(pix);
    const std::size_t c = static_cast<std::size_t>(labels.cols);
    return labels.ptr<int>(static_cast<int>(pix / c))[pix % c];
  }
  template <class F>
  void forEachPixel(std::size_t n, F&& f) const {
    if (pixelUnit) {
      f(n);
      return;
    }
    for (int k = start[n]; k < start[n + 1]; ++k) f(static_cast<std::size_t>(list[static_cast<std::size_t>(k)]));
  }
};
NodePixels nodePixels(const cv::Mat& labels, int nodes, bool pixelUnit, const std::vector<unsigned char>& member) {
  NodePixels np;
  np.pixelUnit = pixelUnit;
  np.labels = labels;
  np.veg.assign(static_cast<std::size_t>(nodes), 0);
  if (pixelUnit) {
    for (std::size_t n = 0; n < member.size(); ++n) np.veg[n] = member[n];
    return np;
  }
  const int rows = labels.rows, cols = labels.cols;
  np.start.assign(static_cast<std::size_t>(nodes) + 1, 0);
  for (int y = 0; y < rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < cols; ++x)
      if (l[x] >= 0) ++np.start[static_cast<std::size_t>(l[x]) + 1];
  }
  for (std::size_t n = 0; n < static_cast<std::size_t>(nodes); ++n) np.start[n + 1] += np.start[n];
  np.list.resize(static_cast<std::size_t>(np.start.back()));
  std::vector<int> fill(np.start.begin(), np.start.end() - 1);
  for (int y = 0; y < rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < cols; ++x) {
      if (l[x] < 0) continue;
      const int pix = y * cols + x;
      np.list[static_cast<std::size_t>(fill[static_cast<std::size_t>(l[x])]++)] = pix;
      np.veg[static_cast<std::size_t>(l[x])] += member[static_cast<std::size_t>(pix)];
    }
  }
  return np;
}

// Step 3: a node is a tree node when it holds an sVeg pixel and at least treeShare of its pixels are.
std::vector<unsigned char> treeNodes(const NodePixels& np, double treeShare) {
  std::vector<unsigned char> tree(np.veg.size(), 0);
  for (std::size_t n = 0; n < tree.size(); ++n)
    tree[n] = np.veg[n] > 0 && static_cast<double>(np.veg[n]) >= treeShare * np.size(n);
  return tree;
}

// Steps 5–7 of round `it` on the pixels of the VbS nodes: added = VbS ∩ SRbS_it outside sVeg join
// sVeg. sVeg ⊂ SRbS always (seeds pass every round's thresholds, added pixels passed an earlier,
// stricter one), so |SRbS \ sVeg| = |SRbS| − |sVeg|. Returns the step-7 ratio
// |added| / |(VbS ∪ SRbS) \ sVeg|.
double admitRound(const std::vector<unsigned char>& vbs, const EntryRounds& e, int it, std::size_t srbsCount,
                  NodePixels& np, VegetationSet& veg) {
  std::size_t vbsOut = 0, vbsSrbsOut = 0;
  std::vector<std::size_t> added;
  for (std::size_t n = 0; n < vbs.size(); ++n) {
    if (!vbs[n]) continue;
    np.forEachPixel(n, [&](std::size_t pix) {
      if (veg.member[pix]) return;
      ++vbsOut;
      if (e.enter[pix] <= it) {
        ++vbsSrbsOut;
        added.push_back(pix);
      }
    });
  }
  const std::size_t candidates = vbsOut + (srbsCount - veg.count) - vbsSrbsOut;
  for (std::size_t pix : added) {
    veg.member[pix] = 1;
    veg.joined[pix] = static_cast<std::uint16_t>(it);
    ++np.veg[static_cast<std::size_t>(np.nodeOf(pix))];
  }
  veg.count += added.size();
  return candidates ? static_cast<double>(added.size()) / static_cast<double>(candidates) : 0.0;
}

// The output maps of the last round: mask, VbS, SRbS and the score 2^-k of the joining round.
void writeMasks(const cv::Mat& labels, const VegetationSet& veg, const EntryRounds& e,
                const std::vector<unsigned char>& vbs, bool pixelUnit, int rounds, SpreadingResult& r) {
  const int rows = labels.rows, cols = labels.cols;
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
      m[x] = veg.member[pix] ? 255 : 0;
      sc[x] = roundScore[veg.joined[pix]];
      const std::size_t n = pixelUnit ? pix : static_cast<std::size_t>(l[x]);
      v[x] = (l[x] >= 0 && vbs[n]) ? 255 : 0;
      s[x] = e.enter[pix] <= r.iterations ? 255 : 0;
    }
  }
}

}  // namespace

SpreadingResult SpreadingDetector::spread(const SpreadingInputs& in, StageTimings* ms) const {
  const SpreadingParams& p = params_;
  SpreadingResult r;
  StageTimings local;
  StageTimings& t = ms ? *ms : local;
  r.rgbOnly = in.rgbOnly;
  r.lighting = in.lighting;
  r.exposureGain = in.exposureGain;
  r.undecidedPixels = in.undecided.empty() ? 0 : cv::countNonZero(in.undecided);
  r.superpixels = in.superpixels;
  r.textureConfidence = in.textureConfidence;
  r.spreadScaleUsed = (p.autoSpreadScale && in.lighting == Lighting::Harsh) ? p.spreadScaleHarsh : p.spreadScale;
  const cv::Mat& labels = in.superpixels.labels;
  const bool pixelUnit = p.spreadUnit == SpreadUnit::Pixel;
  const int rounds = p.maxIterations;

  auto t0 = Clock::now();
  const ThresholdSchedule schedule = thresholdSchedule(in, rounds);
  const EntryRounds entry = entryRounds(in, schedule, rounds, p.clippedFollowVision);
  VegetationSet veg = seedSet(entry, rounds, labels.size(), r.seedMask);
  t.add("seeds", msSince(t0));

  t0 = Clock::now();
  const detail::SpreadingGraph g = detail::buildSpreadingGraph(in, p);
  NodePixels nodes = nodePixels(labels, g.nodes, pixelUnit, veg.member);
  t.add("vision_spreading", msSince(t0));

  std::vector<unsigned char> vbs;
  std::size_t srbsCount = entry.count[0];  // |SRbS_k|, cumulative
  for (int it = 1; it <= rounds; ++it) {
    t0 = Clock::now();
    vbs = detail::visionSpread(g, treeNodes(nodes, p.treeShare), p, r.spreadScaleUsed);  // steps 3–4
    t.add("vision_spreading", msSince(t0));

    t0 = Clock::now();
    srbsCount += entry.count[static_cast<std::size_t>(it)];
    const double ratio = admitRound(vbs, entry, it, srbsCount, nodes, veg);  // steps 5–7
    t.add("spectral_spreading", msSince(t0));
    r.iterations = it;
    r.etaFinal = in.seedIndex2.empty() ? std::numeric_limits<double>::quiet_NaN()
                                       : static_cast<double>(schedule.eta[static_cast<std::size_t>(it)]);
    r.addedRatio.push_back(ratio);
    if (ratio <= p.tolerance) break;
  }
  r.tauFinal = finalTau(in, r.iterations);

  t0 = Clock::now();
  writeMasks(labels, veg, entry, vbs, pixelUnit, rounds, r);
  t.add("spectral_spreading", msSince(t0));
  return r;
}

SpreadingResult SpreadingDetector::detect(const MultispectralImage& image) const {
  const auto start = Clock::now();
  StageTimings t = spreadingStageTimings();
  const SpreadingInputs in = prepare(image, &t);
  SpreadingResult r = spread(in, &t);
  t.setTotalMs(msSince(start));
  r.ms = std::move(t);
  return r;
}

}  // namespace sylva::vegetation
