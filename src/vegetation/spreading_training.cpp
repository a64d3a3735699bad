// Learning w1, w2 of eq. 6.17 from the parent-rule constraint of §6.4, and the thresholds of steps
// 1 and 5 by a grid search on a training set. Contract: include/sylva/vegetation/spreading_training.hpp.
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/detail/spreading_graph.hpp"
#include "sylva/vegetation/spreading_training.hpp"

namespace sylva::vegetation {
namespace {

// A training sample with a truth mask of its image's size, or Error(id, ...).
LabelledImage loadTrainingSample(const LabelledImages& samples, std::size_t i) {
  LabelledImage s = samples.load(i);
  if (s.truth.empty()) throw Error(s.id, "has no truth mask; learning needs one");
  if (s.truth.type() != CV_8UC1 || s.truth.size() != s.image.size())
    throw Error(s.id, "the truth mask must be 8-bit, one channel, of the image's size");
  return s;
}

// One constraint: the texture and colour parts of D_ij and D_ip (colourScale applied).
struct Triple {
  float tij, cij, tip, cip;
  bool positive;  // j is vegetation: D_ij <= D_ip must hold
};

// Truth label per graph node: majority of the node's truth pixels (pixel nodes: the pixel).
std::vector<unsigned char> nodeTruth(const SpreadingInputs& in, const cv::Mat& truth, bool pixelUnit) {
  const cv::Mat& labels = in.superpixels.labels;
  if (pixelUnit) {
    std::vector<unsigned char> out(static_cast<std::size_t>(labels.total()));
    for (int y = 0; y < labels.rows; ++y) {
      const unsigned char* t = truth.ptr<unsigned char>(y);
      for (int x = 0; x < labels.cols; ++x) out[static_cast<std::size_t>(y * labels.cols + x)] = t[x] ? 1 : 0;
    }
    return out;
  }
  std::vector<int> veg(static_cast<std::size_t>(in.superpixels.count), 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const unsigned char* t = truth.ptr<unsigned char>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (l[x] >= 0 && t[x]) ++veg[static_cast<std::size_t>(l[x])];
  }
  std::vector<unsigned char> out(veg.size());
  for (std::size_t r = 0; r < veg.size(); ++r) out[r] = 2 * veg[r] > in.superpixels.size[r];
  return out;
}

}  // namespace

WeightLearningResult learnSpreadingWeights(const LabelledImages& samples,
                                           const SpreadingParams& params,
                                           const WeightLearningOptions& options) {
  if (samples.empty()) throw Error("dataset", "no items to learn the spreading weights from");
  if (!(options.step > 0.0 && options.step <= 1.0)) throw Error("step", "must be in (0, 1]");
  const SpreadingDetector det(params);
  const bool pixelUnit = params.spreadUnit == SpreadUnit::Pixel;
  // Pixel graphs have millions of triples per image; every 16th pixel as i is plenty.
  const int stride = pixelUnit ? 16 : 1;
  std::vector<Triple> triples;
  SpreadingParams texOnly = params, colOnly = params;
  texOnly.w1 = 1.0, texOnly.w2 = 0.0;
  colOnly.w1 = 0.0, colOnly.w2 = 1.0;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const LabelledImage sample = loadTrainingSample(samples, s);
    const SpreadingInputs in = det.prepare(sample.image);
    const detail::SpreadingGraph g = detail::buildSpreadingGraph(in, params);
    const std::vector<unsigned char> veg = nodeTruth(in, sample.truth, pixelUnit);
    for (int i = 0; i < g.nodes; i += stride) {
      if (!veg[static_cast<std::size_t>(i)]) continue;
      const int b = g.offset[static_cast<std::size_t>(i)], e = g.offset[static_cast<std::size_t>(i) + 1];
      for (int pe = b; pe < e; ++pe) {
        const int par = g.adj[static_cast<std::size_t>(pe)];
        if (!veg[static_cast<std::size_t>(par)]) continue;  // the parent is in sVeg: vegetation
        const float tip = static_cast<float>(g.dissimilarity(i, par, texOnly));
        const float cip = static_cast<float>(g.dissimilarity(i, par, colOnly));
        for (int je = b; je < e; ++je) {
          const int j = g.adj[static_cast<std::size_t>(je)];
          if (j == par) continue;
          triples.push_back({static_cast<float>(g.dissimilarity(i, j, texOnly)),
                             static_cast<float>(g.dissimilarity(i, j, colOnly)), tip, cip,
                             veg[static_cast<std::size_t>(j)] != 0});
        }
      }
    }
  }
  WeightLearningResult r;
  for (const Triple& t : triples) (t.positive ? r.positives : r.negatives)++;
  if (r.positives == 0 || r.negatives == 0)
    throw Error("dataset", "needs both vegetation-vegetation and vegetation-background neighbours");
  const int steps = static_cast<int>(std::lround(1.0 / options.step));
  double best = -1.0;
  for (int s = 0; s <= steps; ++s) {
    const double w1 = std::min(1.0, s * options.step), w2 = 1.0 - w1;
    std::size_t okPos = 0, okNeg = 0;
    for (const Triple& t : triples) {
      const double dij = w1 * t.tij + w2 * t.cij, dip = w1 * t.tip + w2 * t.cip;
      if (t.positive)
        okPos += dij <= dip;
      else
        okNeg += dij > dip;
    }
    const double score = 0.5 * (static_cast<double>(okPos) / static_cast<double>(r.positives) +
                                static_cast<double>(okNeg) / static_cast<double>(r.negatives));
    r.curve.emplace_back(w1, score);
    if (score > best) {
      best = score;
      r.w1 = w1;
      r.w2 = w2;
      r.score = score;
    }
  }
  return r;
}

namespace {

// Pixel counts of one candidate on one item.
struct Counts {
  std::int64_t tp = 0, fp = 0, fn = 0, tn = 0;
};

std::vector<ThresholdCandidate> thresholdCandidates(const ThresholdLearningOptions& o) {
  if (o.tauUp.empty()) throw Error("tauUp", "the threshold grid has no tau_up values");
  if (o.tauLow.empty()) throw Error("tauLow", "the threshold grid has no tau_low values");
  if (o.tryMndvi && (o.etaUp.empty() || o.etaLow.empty()))
    throw Error("etaUp", "the threshold grid has no eta values (or set tryMndvi = false)");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<ThresholdCandidate> out;
  for (double tu : o.tauUp)
    for (double tl : o.tauLow)
      if (tl < tu) out.push_back({tu, tl, nan, nan, false, 0, 0, 0, 0});
  if (out.empty()) throw Error("tauLow", "no grid pair with tau_low < tau_up");
  if (o.tryMndvi) {
    std::vector<ThresholdCandidate> withMndvi;
    for (double tu : o.tauUp)
      for (double tl : o.tauLow)
        for (double eu : o.etaUp)
          for (double el : o.etaLow)
            if (tl < tu && el < eu) withMndvi.push_back({tu, tl, eu, el, true, 0, 0, 0, 0});
    if (withMndvi.empty()) throw Error("etaLow", "no grid pair with eta_low < eta_up");
    out.insert(out.end(), withMndvi.begin(), withMndvi.end());
  }
  return out;
}

}  // namespace

void applyThresholds(SpreadingParams& params, const ThresholdCandidate& candidate, bool rgbOnly) {
  if (rgbOnly) {
    params.rgbThreshold = RgbThreshold::Fixed;
    params.rgbTauUp = candidate.tauUp;
    params.rgbTauLow = candidate.tauLow;
  } else {
    params.tauUp = candidate.tauUp;
    params.tauLow = candidate.tauLow;
  }
  params.useMndvi = candidate.useMndvi;
  if (candidate.useMndvi) {
    params.etaUp = candidate.etaUp;
    params.etaLow = candidate.etaLow;
  }
}

namespace {

// One threshold pair cannot serve NDVI and an RGB index at once: a training set is one kind.
void requireSameKind(bool rgbOnly, bool firstRgbOnly, const std::string& id) {
  if (rgbOnly != firstRgbOnly)
    throw Error(id, std::string("is ") + (rgbOnly ? "RGB-only" : "red + nir") + " but the first item is " +
                        (firstRgbOnly ? "RGB-only" : "red + nir") + ": learn thresholds on one kind of image");
}

// Steps 3–7 of every candidate on one prepared item, scored against its truth.
std::vector<Counts> evaluateCandidates(const SpreadingInputs& prepared, const cv::Mat& truth,
                                       const SpreadingParams& params,
                                       const std::vector<ThresholdCandidate>& cands, const std::string& id) {
  if (truth.size() != prepared.superpixels.labels.size() || truth.type() != CV_8UC1)
    throw Error(id, "truth mask differs in size or type from the image");
  std::vector<Counts> out(cands.size());
  SpreadingInputs in = prepared;
  const cv::Mat mndvi = prepared.seedIndex2;
  for (std::size_t c = 0; c < cands.size(); ++c) {
    const ThresholdCandidate& k = cands[c];
    SpreadingParams p = params;
    // RGB-only: the same search on the RGB index (τ_up / τ_low = the thresholds of steps 1 / 5).
    if (prepared.rgbOnly && k.useMndvi)
      throw Error(id, "is RGB-only: MNDVI candidates need NIR (learn without MNDVI)");
    if (k.useMndvi && mndvi.empty())
      throw Error(id, "prepared inputs lack the MNDVI map the MNDVI candidates need");
    applyThresholds(p, k, prepared.rgbOnly);
    in.tUp = k.tauUp;
    in.tLow = k.tauLow;
    in.eUp = p.etaUp;
    in.eLow = p.etaLow;
    in.seedIndex2 = k.useMndvi ? mndvi : cv::Mat();
    const SpreadingResult r = SpreadingDetector(p).spread(in);
    Counts& n = out[c];
    for (int y = 0; y < truth.rows; ++y) {
      const unsigned char* t = truth.ptr<unsigned char>(y);
      const unsigned char* m = r.mask.ptr<unsigned char>(y);
      for (int x = 0; x < truth.cols; ++x) {
        const bool tv = t[x] != 0, pv = m[x] != 0;
        n.tp += tv && pv;
        n.fp += !tv && pv;
        n.fn += tv && !pv;
        n.tn += !tv && !pv;
      }
    }
  }
  return out;
}

ThresholdLearningResult pickBest(std::vector<ThresholdCandidate> cands, const std::vector<std::vector<Counts>>& perItem,
                                 ThresholdCriterion criterion) {
  ThresholdLearningResult res;
  double best = -1.0;
  for (std::size_t c = 0; c < cands.size(); ++c) {
    Counts pooled;
    double iouSum = 0.0;
    std::size_t iouN = 0;
    for (const std::vector<Counts>& item : perItem) {  // item order: thread-count independent
      const Counts& n = item[c];
      pooled.tp += n.tp, pooled.fp += n.fp, pooled.fn += n.fn, pooled.tn += n.tn;
      const std::int64_t uni = n.tp + n.fp + n.fn;
      if (uni > 0) {
        iouSum += static_cast<double>(n.tp) / static_cast<double>(uni);
        ++iouN;
      }
    }
    ThresholdCandidate& k = cands[c];
    k.meanIou = iouN ? iouSum / static_cast<double>(iouN) : 0.0;
    const std::int64_t pos = pooled.tp + pooled.fn, neg = pooled.tn + pooled.fp;
    k.tpRate = pos ? static_cast<double>(pooled.tp) / static_cast<double>(pos) : 0.0;
    k.tnRate = neg ? static_cast<double>(pooled.tn) / static_cast<double>(neg) : 0.0;
    k.score = criterion == ThresholdCriterion::MeanIou ? k.meanIou : 0.5 * (k.tpRate + k.tnRate);
    if (k.score > best) {
      best = k.score;
      res.best = k;
    }
  }
  res.candidates = std::move(cands);
  return res;
}

}  // namespace

ThresholdLearningResult learnSpreadingThresholds(const std::vector<SpreadingInputs>& inputs,
                                                 const std::vector<cv::Mat>& truths,
                                                 const SpreadingParams& params,
                                                 const ThresholdLearningOptions& options) {
  if (inputs.empty()) throw Error("dataset", "no items to learn the spreading thresholds from");
  if (inputs.size() != truths.size()) throw Error("dataset", "needs one truth mask per prepared input");
  params.validate();
  std::vector<ThresholdCandidate> cands = thresholdCandidates(options);
  std::vector<std::vector<Counts>> perItem(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string id = "item " + std::to_string(i);
    requireSameKind(inputs[i].rgbOnly, inputs.front().rgbOnly, id);
    perItem[i] = evaluateCandidates(inputs[i], truths[i], params, cands, id);
  }
  ThresholdLearningResult res = pickBest(std::move(cands), perItem, options.criterion);
  res.rgbOnly = inputs.front().rgbOnly;
  for (const SpreadingInputs& in : inputs) res.lighting.push_back(in.lighting);
  return res;
}

ThresholdLearningResult learnSpreadingThresholds(const LabelledImages& samples,
                                                 const SpreadingParams& params,
                                                 const ThresholdLearningOptions& options) {
  if (samples.empty()) throw Error("dataset", "no items to learn the spreading thresholds from");
  params.validate();
  std::vector<ThresholdCandidate> cands = thresholdCandidates(options);
  SpreadingParams prep = params;
  prep.useMndvi = options.tryMndvi;  // prepare() computes MNDVI only when asked
  const SpreadingDetector det(prep);
  std::vector<std::vector<Counts>> perItem(samples.size());
  std::vector<Lighting> lighting(samples.size(), Lighting::Good);
  std::vector<unsigned char> rgbOnly(samples.size(), 0);
  std::vector<std::exception_ptr> failure(samples.size());
  // Items stream through (load, prepare, every candidate, discard): memory stays at one item per
  // thread; each item writes only its own slots.
  cv::parallel_for_(cv::Range(0, static_cast<int>(samples.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      try {
        const LabelledImage sample = loadTrainingSample(samples, static_cast<std::size_t>(i));
        const SpreadingInputs in = det.prepare(sample.image);
        lighting[static_cast<std::size_t>(i)] = in.lighting;
        rgbOnly[static_cast<std::size_t>(i)] = in.rgbOnly ? 1 : 0;
        perItem[static_cast<std::size_t>(i)] = evaluateCandidates(in, sample.truth, params, cands, sample.id);
      } catch (...) {
        failure[static_cast<std::size_t>(i)] = std::current_exception();
      }
    }
  });
  for (const std::exception_ptr& e : failure)
    if (e) std::rethrow_exception(e);
  for (std::size_t i = 0; i < samples.size(); ++i) requireSameKind(rgbOnly[i] != 0, rgbOnly.front() != 0, samples.ids[i]);
  ThresholdLearningResult res = pickBest(std::move(cands), perItem, options.criterion);
  res.rgbOnly = rgbOnly.front() != 0;
  res.lighting = std::move(lighting);
  return res;
}

}  // namespace sylva::vegetation
