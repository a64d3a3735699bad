// The spreading graph, the vision-based spreading on it (steps 3–4 of §6.4) and the chromatic
// planes of the colour term. Contract: include/sylva/vegetation/detail/spreading_graph.hpp.
#include "sylva/vegetation/detail/spreading_graph.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "sylva/core/error.hpp"
#include "sylva/features/color.hpp"

namespace sylva::vegetation::detail {
namespace {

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

}  // namespace sylva::vegetation::detail
