// Learning w1, w2 of eq. 6.17 from the parent-rule constraint of §6.4 (see spreading_detector.hpp).
#include <cmath>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::vegetation {
namespace {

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

WeightLearningResult learnSpreadingWeights(const std::vector<io::DatasetItem>& items,
                                           const SpreadingParams& params,
                                           const WeightLearningOptions& options) {
  if (items.empty()) throw Error("dataset", "no items to learn the spreading weights from");
  if (!(options.step > 0.0 && options.step <= 1.0)) throw Error("step", "must be in (0, 1]");
  const SpreadingDetector det(params);
  const bool pixelUnit = params.spreadUnit == SpreadUnit::Pixel;
  // Pixel graphs have millions of triples per image; every 16th pixel as i is plenty.
  const int stride = pixelUnit ? 16 : 1;
  std::vector<Triple> triples;
  SpreadingParams texOnly = params, colOnly = params;
  texOnly.w1 = 1.0, texOnly.w2 = 0.0;
  colOnly.w1 = 0.0, colOnly.w2 = 1.0;
  for (const io::DatasetItem& item : items) {
    if (item.truth.empty()) throw Error(item.id, "has no truth mask; learning needs one");
    const MultispectralImage img = io::loadItemImage(item);
    const cv::Mat truth = io::loadItemTruth(item, img.size());
    const SpreadingInputs in = det.prepare(img);
    const SpreadingGraph g = buildSpreadingGraph(in, params);
    const std::vector<unsigned char> veg = nodeTruth(in, truth, pixelUnit);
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

}  // namespace sylva::vegetation
