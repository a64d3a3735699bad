#include "sylva/segmentation/graph_segmentation.hpp"

#include <opencv2/core/hal/hal.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <numeric>
#include <string>

#include "sylva/core/error.hpp"

namespace sylva::segmentation {

namespace {

constexpr std::uint32_t kNoEdge = 0xFFFFFFFFu;  // key marking "no edge in this slot"
constexpr int kMaxPixels = 1 << 28;        // edge ids are pixel << 3 | code in 32 bits

// Edge codes stored in the low 3 bits of a grid edge id. 0..3 are the ordinary directions; 4..6
// are the azimuth wrap-around variants of 0, 2 and 3 (only for range images with wrapColumns).
enum : unsigned { kRight = 0, kDown = 1, kDownRight = 2, kDownLeft = 3, kWrapRight = 4,
                  kWrapDownRight = 5, kWrapDownLeft = 6 };

// The three image entry points share one path; only range images may wrap columns.
struct GridParams : ImageParams {
  bool wrapColumns = false;
};

// Union-find with the paper's per-component threshold thr(C) = Int(C) + k/|C|, path halving and
// union by size. The parent array that every find walks stays a compact 4-byte array; a root's
// size and threshold sit together (one cache line for the test and the update). Measured faster
// here than either three separate arrays or packing the parent in too. The partition does not
// depend on which root survives a union, only on the edge order.
class DisjointSets {
 public:
  void reset(int n, float k) {
    parent_.resize(static_cast<std::size_t>(n));
    std::iota(parent_.begin(), parent_.end(), 0);
    root_.assign(static_cast<std::size_t>(n), Root{1, k});
    k_ = k;
  }
  void prefetch(int x) const { __builtin_prefetch(parent_.data() + x); }
  void prefetchParentRoot(int x) const {
    const int p = parent_[static_cast<std::size_t>(x)];
    __builtin_prefetch(parent_.data() + p);
    __builtin_prefetch(root_.data() + p);
  }
  int find(int x) {
    int* p = parent_.data();
    while (p[x] != x) {
      p[x] = p[p[x]];
      x = p[x];
    }
    return x;
  }
  void joinWithThreshold(int a, int b, float w) {
    const int r = join(a, b);
    Root& rr = root_[static_cast<std::size_t>(r)];
    rr.thr = w + k_ / static_cast<float>(rr.size);
  }
  int join(int a, int b) {
    Root* rt = root_.data();
    if (rt[a].size < rt[b].size) std::swap(a, b);
    parent_[static_cast<std::size_t>(b)] = a;
    rt[a].size += rt[b].size;
    return a;
  }
  bool accepts(int a, int b, float w) const {
    return w <= root_[static_cast<std::size_t>(a)].thr && w <= root_[static_cast<std::size_t>(b)].thr;
  }
  int size(int root) const { return root_[static_cast<std::size_t>(root)].size; }
 private:
  struct Root { int size; float thr; };
  std::vector<int> parent_;
  std::vector<Root> root_;
  float k_ = 0.0f;
};

using DigitHistograms = std::array<std::array<std::uint32_t, 2048>, 3>;

struct KeyedEdge {
  std::uint32_t key;  // fixed-point weight
  std::uint32_t id;   // first pixel << 3 | direction code
};

}  // namespace

struct detail::WorkspaceBuffers {
  std::vector<cv::Mat> input;     // unsmoothed float planes, full size (for the region means)
  cv::Mat inputValid;             // full-size validity (CV_8U 0/1), empty = all valid
  std::vector<cv::Mat> reduced;   // pyramid-reduced (unsmoothed) planes; = input without pyramid
  std::vector<cv::Mat> planes;    // smoothed planes at the segmented level
  cv::Mat valid;                  // validity at the segmented level, empty = all valid
  std::array<std::vector<std::uint32_t>, 4> key;  // fixed-point weight per direction slot
  DigitHistograms hist;  // radix digit counts, then positions
  std::vector<KeyedEdge> edgesA, edgesB;          // radix sort ping-pong buffers
  std::vector<std::uint32_t> pending;  // edges rejected by the threshold test (min-size pass)
  std::vector<int> rootLabel;
  std::vector<int> remap;
  DisjointSets sets;
  cv::Mat scratch;
  std::vector<cv::Mat> split;
};

Workspace::Workspace() : buffers_(std::make_unique<detail::WorkspaceBuffers>()) {}
Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;

void GraphParams::validate() const {
  if (!std::isfinite(k) || k < 0.0)
    throw Error("segmentation.k", "must be finite and >= 0, got " + std::to_string(k));
  if (minSize < 0)
    throw Error("segmentation.minSize", "must be >= 0, got " + std::to_string(minSize));
}

const ParamTable<ImageParams>& ImageParams::table() {
  using P = ImageParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("sigma", &P::sigma, Bounds::between(0, 50), "Gaussian pre-smoothing (pixels, 0 = none)")
          .real("k", &P::k, Bounds::atLeast(0), "merge constant: tau(C) = k / size(C) (full-resolution pixels)")
          .integer("minSize", &P::minSize, Bounds::atLeast(0), "smallest segment (full-resolution pixels)")
          .integer("connectivity", &P::connectivity, Bounds::between(4, 8), "pixel neighbours: 4 or 8")
          .integer("pyramidLevels", &P::pyramidLevels, Bounds::between(0, 8), "Gaussian pyramid levels (0 = full size)")
          .real("weightStep", &P::weightStep, Bounds::atLeast(0),
                "fixed-point step of the edge weight (0 = automatic k / (8 N))")
          .rule("connectivity", [](const P& p) { return p.connectivity == 4 || p.connectivity == 8; }, "must be 4 or 8");
  return t;
}

void ImageParams::validate() const { table().validate(*this, "segmentation"); }

// ---- generic graphs ---------------------------------------------------------------------------

GraphLabels segmentGraph(int vertexCount, const std::vector<Edge>& edges, const GraphParams& params,
                         const std::vector<unsigned char>& valid) {
  params.validate();
  if (vertexCount < 0) throw Error("vertexCount", "must be >= 0");
  if (!valid.empty() && valid.size() != static_cast<std::size_t>(vertexCount))
    throw Error("valid", "expected " + std::to_string(vertexCount) + " entries, found " +
                             std::to_string(valid.size()));
  std::vector<Edge> sorted;
  sorted.reserve(edges.size());
  for (const Edge& e : edges) {
    if (e.a < 0 || e.a >= vertexCount || e.b < 0 || e.b >= vertexCount)
      throw Error("edges", "edge endpoint out of range [0, " + std::to_string(vertexCount) + ")");
    if (!std::isfinite(e.w)) throw Error("edges", "edge weight is not finite");
    if (!valid.empty() && (!valid[static_cast<std::size_t>(e.a)] || !valid[static_cast<std::size_t>(e.b)]))
      continue;
    sorted.push_back(e);
  }
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Edge& x, const Edge& y) { return x.w < y.w; });

  DisjointSets sets;
  sets.reset(vertexCount, static_cast<float>(params.k));
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const int a = sets.find(sorted[i].a);
    const int b = sets.find(sorted[i].b);
    if (a == b) continue;
    if (sets.accepts(a, b, sorted[i].w))
      sets.joinWithThreshold(a, b, sorted[i].w);
    else
      pending.push_back(i);
  }
  // An edge internal to a component stays internal, so the post-merge only needs the edges the
  // threshold rejected — visited in the same weight order as the paper's full second pass.
  for (std::size_t i : pending) {
    const int a = sets.find(sorted[i].a);
    const int b = sets.find(sorted[i].b);
    if (a != b && (sets.size(a) < params.minSize || sets.size(b) < params.minSize)) sets.join(a, b);
  }

  GraphLabels out;
  out.labels.assign(static_cast<std::size_t>(vertexCount), -1);
  std::vector<int> rootLabel(static_cast<std::size_t>(vertexCount), -1);
  for (int v = 0; v < vertexCount; ++v) {
    if (!valid.empty() && !valid[static_cast<std::size_t>(v)]) continue;
    const int r = sets.find(v);
    int& lab = rootLabel[static_cast<std::size_t>(r)];
    if (lab < 0) {
      lab = out.count++;
      out.size.push_back(0);
    }
    out.labels[static_cast<std::size_t>(v)] = lab;
    ++out.size[static_cast<std::size_t>(lab)];
  }
  return out;
}

std::vector<Edge> buildGridEdges(const cv::Mat& image, int connectivity, const cv::Mat& valid,
                                 bool wrapColumns) {
  if (image.empty() || image.depth() != CV_32F || image.channels() > 4)
    throw Error("image", "expected a non-empty CV_32F image with 1..4 channels");
  if (connectivity != 4 && connectivity != 8)
    throw Error("connectivity", "must be 4 or 8, got " + std::to_string(connectivity));
  if (!valid.empty() && (valid.type() != CV_8UC1 || valid.size() != image.size()))
    throw Error("valid", "expected a CV_8UC1 mask of the image size");
  const int w = image.cols, h = image.rows, c = image.channels();
  auto ok = [&](int y, int x) { return valid.empty() || valid.at<unsigned char>(y, x) != 0; };
  auto dist = [&](int y0, int x0, int y1, int x1) {
    const float* p = image.ptr<float>(y0) + x0 * c;
    const float* q = image.ptr<float>(y1) + x1 * c;
    float s = 0.0f;
    for (int i = 0; i < c; ++i) s += (p[i] - q[i]) * (p[i] - q[i]);
    return std::sqrt(s);
  };
  std::vector<Edge> edges;
  auto add = [&](int y0, int x0, int y1, int x1) {
    if (ok(y0, x0) && ok(y1, x1)) edges.push_back({y0 * w + x0, y1 * w + x1, dist(y0, x0, y1, x1)});
  };
  // Same order as the fast path's tie-break: row, then direction, then column.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x + 1 < w; ++x) add(y, x, y, x + 1);
    if (wrapColumns && w > 2) add(y, w - 1, y, 0);
    if (y + 1 >= h) continue;
    for (int x = 0; x < w; ++x) add(y, x, y + 1, x);
    if (connectivity == 8) {
      for (int x = 0; x + 1 < w; ++x) add(y, x, y + 1, x + 1);
      if (wrapColumns && w > 2) add(y, w - 1, y + 1, 0);
      if (wrapColumns && w > 2) add(y, 0, y + 1, w - 1);
      for (int x = 1; x < w; ++x) add(y, x, y + 1, x - 1);
    }
  }
  return edges;
}

// ---- image grids ------------------------------------------------------------------------------

namespace {

// Gaussian smoothing of src into dst, normalised over valid pixels when a mask is given (src is
// 0 at invalid pixels, and so is dst), so no invalid value or NaN reaches the edge weights.
void smoothPlanes(const std::vector<cv::Mat>& src, std::vector<cv::Mat>& dst, const cv::Mat& valid,
                  double sigma, cv::Mat& weight) {
  dst.resize(src.size());
  if (sigma <= 0.0) {
    for (std::size_t i = 0; i < src.size(); ++i) dst[i] = src[i];
    return;
  }
  const int half = static_cast<int>(std::ceil(4.0 * sigma));
  const cv::Size ksize(2 * half + 1, 2 * half + 1);
  for (std::size_t i = 0; i < src.size(); ++i)
    cv::GaussianBlur(src[i], dst[i], ksize, sigma, sigma, cv::BORDER_REFLECT_101);
  if (valid.empty()) return;
  valid.convertTo(weight, CV_32F);
  cv::GaussianBlur(weight, weight, ksize, sigma, sigma, cv::BORDER_REFLECT_101);
  const cv::Mat invalid = valid == 0;
  for (cv::Mat& p : dst) {
    cv::divide(p, weight, p);
    p.setTo(0.0f, invalid);
  }
}

// One pyramid level down for planes + validity (normalised over valid pixels: a reduced pixel is
// valid when any valid pixel contributes to it, so every valid full-size pixel maps to a valid
// reduced pixel).
void reducePlanes(std::vector<cv::Mat>& planes, cv::Mat& valid) {
  if (valid.empty()) {
    for (cv::Mat& p : planes) cv::pyrDown(p, p);
    return;
  }
  cv::Mat w;
  valid.convertTo(w, CV_32F);
  cv::Mat wSmall;
  cv::pyrDown(w, wSmall);
  for (cv::Mat& p : planes) {  // p is 0 at invalid pixels already
    cv::Mat s;
    cv::pyrDown(p, s);
    cv::divide(s, wSmall, p);  // division by 0 gives 0 in OpenCV
  }
  valid = wSmall > 1e-6f;
  valid /= 255;
  for (cv::Mat& p : planes) p.setTo(0.0f, valid == 0);
}

// Upper bound of any edge weight: the Euclidean norm of the per-channel value ranges.
double maxWeightBound(const std::vector<cv::Mat>& planes, const cv::Mat& valid) {
  double s = 0.0;
  for (const cv::Mat& p : planes) {
    double lo = 0.0, hi = 0.0;
    if (valid.empty())
      cv::minMaxLoc(p, &lo, &hi);
    else
      cv::minMaxLoc(p, &lo, &hi, nullptr, nullptr, valid);
    s += (hi - lo) * (hi - lo);
  }
  return std::sqrt(s);
}

// Fixed-point weight keys of all edge slots of one row. Slot layout per direction plane: index =
// pixel of the edge's first end (y, x); unused slots hold kNoEdge.
struct KeyBuilder {
  const std::vector<cv::Mat>& planes;
  const cv::Mat& valid;
  std::array<std::vector<std::uint32_t>, 4>& key;
  int connectivity;
  bool wrap;
  float invStep;
  int maxKey;

  void row(int y, std::vector<float>& sq, DigitHistograms& hist) const {
    const int w = planes[0].cols, h = planes[0].rows;
    const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    const int dirs = connectivity == 8 ? 4 : 2;
    for (int d = 0; d < dirs; ++d) {
      std::uint32_t* out = key[static_cast<std::size_t>(d)].data() + base;
      if (d != kRight && y + 1 >= h) {
        std::fill(out, out + w, kNoEdge);
        continue;
      }
      // Pixel pairs (y, x) - (y2, x + dx) for x in [x0, x1).
      const int y2 = d == kRight ? y : y + 1;
      const int dx = d == kRight || d == kDownRight ? 1 : d == kDownLeft ? -1 : 0;
      const int x0 = dx < 0 ? 1 : 0;
      const int x1 = dx > 0 ? w - 1 : w;
      pairs(y, y2, dx, x0, x1, out, sq, hist);
      if (x0 > 0) out[0] = kNoEdge;
      if (x1 < w) out[w - 1] = kNoEdge;
      if (wrap && w > 2) {
        // Wrap-around slots: right at x = w-1 -> (y, 0); down-right at w-1 -> (y+1, 0);
        // down-left at x = 0 -> (y+1, w-1).
        if (d == kRight) pairs(y, y, -(w - 1), w - 1, w, out, sq, hist);
        if (d == kDownRight) pairs(y, y2, -(w - 1), w - 1, w, out, sq, hist);
        if (d == kDownLeft) pairs(y, y2, w - 1, 0, 1, out, sq, hist);
      }
    }
  }

  void pairs(int y, int y2, int dx, int x0, int x1, std::uint32_t* out, std::vector<float>& sq,
             DigitHistograms& hist) const {
    const int n = x1 - x0;
    if (n <= 0) return;
    float* s = sq.data();
    std::fill(s, s + n, 0.0f);
    for (const cv::Mat& p : planes) {
      const float* a = p.ptr<float>(y) + x0;
      const float* b = p.ptr<float>(y2) + x0 + dx;
      for (int i = 0; i < n; ++i) {
        const float diff = a[i] - b[i];
        s[i] += diff * diff;
      }
    }
    cv::hal::sqrt32f(s, s, n);
    std::uint32_t* o = out + x0;
    // Clamp in float before converting: a weight that overflowed to inf (float inputs near
    // FLT_MAX) must not reach the int conversion.
    const float top = static_cast<float>(maxKey);
    for (int i = 0; i < n; ++i) {
      const float t = s[i] * invStep + 0.5f;
      o[i] = static_cast<std::uint32_t>(static_cast<int>(t < top ? t : top));
    }
    if (!valid.empty()) {
      const unsigned char* va = valid.ptr<unsigned char>(y) + x0;
      const unsigned char* vb = valid.ptr<unsigned char>(y2) + x0 + dx;
      for (int i = 0; i < n; ++i)
        if (!(va[i] & vb[i])) o[i] = kNoEdge;
    }
    // Radix digit counts, gathered while the keys are still in L1.
    for (int i = 0; i < n; ++i) {
      const std::uint32_t v = o[i];
      if (v == kNoEdge) continue;
      ++hist[0][v & 2047u];
      ++hist[1][(v >> 11) & 2047u];
      ++hist[2][v >> 22];
    }
  }
};

constexpr int kDigitBits = 11;  // 2048 buckets per radix pass: the counters stay in L1
constexpr std::uint32_t kDigitMask = (1u << kDigitBits) - 1u;

// Segments the working-level planes; writes dense raster-ordered labels (-1 invalid) into `labels`
// and returns the region count.
int segmentGrid(detail::WorkspaceBuffers& ws, const GridParams& gp, double k, int minSize, cv::Mat& labels) {
  const int w = ws.planes[0].cols, h = ws.planes[0].rows;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const int dirs = gp.connectivity == 8 ? 4 : 2;
  for (int d = 0; d < dirs; ++d) ws.key[static_cast<std::size_t>(d)].resize(n);

  // Fixed-point step: k / (8 N) unless given. No component can have τ(C) = k/|C| below k/N, so
  // rounding (error <= step/2 = τ_min/16) cannot break the chains of small weight increments by
  // which F&H components grow. Keys are capped at 2^30 (the step grows for extreme ranges).
  const double bound = maxWeightBound(ws.planes, ws.valid);
  double step = gp.weightStep > 0.0 ? gp.weightStep : k / (8.0 * static_cast<double>(n));
  if (!(step > 0.0)) step = bound > 0.0 ? bound / 1073741823.0 : 1.0;  // k = 0: finest keys
  if (bound / step > 1073741823.0) step = bound / 1073741823.0;
  const int maxKey = static_cast<int>(std::min(1073741823.0, std::ceil(bound / step)));
  const float invStep = static_cast<float>(1.0 / step);

  const KeyBuilder builder{ws.planes, ws.valid, ws.key, gp.connectivity, gp.wrapColumns, invStep,
                           maxKey};
  // Rows are independent and the digit counts are integer sums, so the parallel build gives the
  // same keys and histograms for any thread count.
  DigitHistograms& hist = ws.hist;
  for (auto& hp : hist) hp.fill(0u);
  std::mutex histMutex;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
    std::vector<float> sq(static_cast<std::size_t>(w));
    auto local = std::make_unique<DigitHistograms>();
    for (auto& hp : *local) hp.fill(0u);
    for (int y = r.start; y < r.end; ++y) builder.row(y, sq, *local);
    const std::lock_guard<std::mutex> lock(histMutex);
    for (std::size_t d = 0; d < hist.size(); ++d)
      for (std::size_t i = 0; i < hist[d].size(); ++i) hist[d][i] += (*local)[d][i];
  });

  // Stable LSD radix sort of (key, edge id), 11 bits per pass; the first pass gathers the slots in
  // (row, direction, column) order, which is therefore the tie order.
  int passes = 1;
  while (passes < 3 && (static_cast<std::uint32_t>(maxKey) >> (kDigitBits * passes)) != 0) ++passes;
  std::uint32_t total = 0;
  for (const std::uint32_t c : hist[0]) total += c;
  for (auto& hp : hist) {
    std::uint32_t sum = 0;
    for (std::uint32_t& c : hp) {
      const std::uint32_t t = c;
      c = sum;
      sum += t;
    }
  }
  ws.edgesA.resize(total);
  ws.edgesB.resize(total);
  {
    KeyedEdge* dst = ws.edgesA.data();
    std::uint32_t* pos = hist[0].data();
    for (int y = 0; y < h; ++y) {
      const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      for (int d = 0; d < dirs; ++d) {
        const std::uint32_t* q = ws.key[static_cast<std::size_t>(d)].data() + base;
        // With wrapColumns one end slot of the row carries a wrap-around edge (its own code).
        const bool wrapFirst = gp.wrapColumns && d == kDownLeft;
        const bool wrapLast = gp.wrapColumns && (d == kRight || d == kDownRight);
        const int xa = wrapFirst ? 1 : 0;
        const int xb = wrapLast ? w - 1 : w;
        auto put = [&](int x, unsigned code) {
          const std::uint32_t v = q[x];
          if (v == kNoEdge) return;
          dst[pos[v & kDigitMask]++] = {
              v, static_cast<std::uint32_t>((base + static_cast<std::size_t>(x)) << 3) | code};
        };
        if (wrapFirst) put(0, kWrapDownLeft);
        for (int x = xa; x < xb; ++x) put(x, static_cast<unsigned>(d));
        if (wrapLast && xb < w) put(w - 1, d == kRight ? kWrapRight : kWrapDownRight);
      }
    }
  }
  std::vector<KeyedEdge>* src = &ws.edgesA;
  std::vector<KeyedEdge>* dst = &ws.edgesB;
  for (int p = 1; p < passes; ++p) {
    std::uint32_t* pos = hist[static_cast<std::size_t>(p)].data();
    const int shift = kDigitBits * p;
    for (const KeyedEdge& e : *src) (*dst)[pos[(e.key >> shift) & kDigitMask]++] = e;
    std::swap(src, dst);
  }

  const std::array<int, 8> offset = {1, w, w + 1, w - 1, -(w - 1), 1, 2 * w - 1, 0};
  DisjointSets& sets = ws.sets;
  sets.reset(static_cast<int>(n), static_cast<float>(k));
  ws.pending.clear();
  const float stepF = static_cast<float>(step);
  const KeyedEdge* edges = src->data();
  const std::size_t m = src->size();
  // The weight order is spatially random, so the loop is bound by memory latency. Two-stage
  // software prefetch: 16 edges ahead fetch both endpoints' parents, 8 ahead (those parents are in
  // cache by then) fetch the grandparents and the parents' root data — after path halving the
  // parent usually is the root. Measured ~10% faster for the whole segmentation here.
  constexpr std::size_t kAhead = 16;
  for (std::size_t i = 0; i < m; ++i) {
    if (i + kAhead < m) {
      const int f = static_cast<int>(edges[i + kAhead].id >> 3);
      sets.prefetch(f);
      sets.prefetch(f + offset[edges[i + kAhead].id & 7u]);
    }
    if (i + kAhead / 2 < m) {
      const int f = static_cast<int>(edges[i + kAhead / 2].id >> 3);
      sets.prefetchParentRoot(f);
      sets.prefetchParentRoot(f + offset[edges[i + kAhead / 2].id & 7u]);
    }
    const KeyedEdge& e = edges[i];
    const int pa = static_cast<int>(e.id >> 3);
    const int a = sets.find(pa);
    const int b = sets.find(pa + offset[e.id & 7u]);
    if (a == b) continue;
    const float wq = static_cast<float>(e.key) * stepF;
    if (sets.accepts(a, b, wq))
      sets.joinWithThreshold(a, b, wq);
    else
      ws.pending.push_back(e.id);
  }
  for (const std::uint32_t id : ws.pending) {
    const int pa = static_cast<int>(id >> 3);
    const int a = sets.find(pa);
    const int b = sets.find(pa + offset[id & 7u]);
    if (a != b && (sets.size(a) < minSize || sets.size(b) < minSize)) sets.join(a, b);
  }

  labels.create(h, w, CV_32SC1);
  ws.rootLabel.assign(n, -1);
  int count = 0;
  for (int y = 0; y < h; ++y) {
    int* out = labels.ptr<int>(y);
    const unsigned char* v = ws.valid.empty() ? nullptr : ws.valid.ptr<unsigned char>(y);
    const int base = y * w;
    for (int x = 0; x < w; ++x) {
      if (v && !v[x]) {
        out[x] = -1;
        continue;
      }
      int& lab = ws.rootLabel[static_cast<std::size_t>(sets.find(base + x))];
      if (lab < 0) lab = count++;
      out[x] = lab;
    }
  }
  return count;
}

// Renumbers labels densely in raster order of first appearance (-1 stays -1); returns the count.
int densify(cv::Mat& labels, std::vector<int>& remap, int maxLabel) {
  remap.assign(static_cast<std::size_t>(maxLabel) + 1, -1);
  int count = 0;
  for (int y = 0; y < labels.rows; ++y) {
    int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] < 0) continue;
      int& m = remap[static_cast<std::size_t>(l[x])];
      if (m < 0) m = count++;
      l[x] = m;
    }
  }
  return count;
}

// Size, bbox and mean of every region over the full-size unsmoothed input planes. Regions are
// large, so rows are walked run by run (one update per run of equal labels).
Segmentation finish(cv::Mat labels, int count, const std::vector<cv::Mat>& input) {
  struct Acc {
    int size = 0, x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
    std::array<double, 4> sum{0.0, 0.0, 0.0, 0.0};
  };
  std::vector<Acc> acc(static_cast<std::size_t>(count));
  const int c = static_cast<int>(input.size());
  const int w = labels.cols;
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::array<const float*, 4> row{};
    for (int i = 0; i < c; ++i) row[static_cast<std::size_t>(i)] = input[static_cast<std::size_t>(i)].ptr<float>(y);
    for (int x = 0; x < w;) {
      const int r = l[x];
      int e = x + 1;
      while (e < w && l[e] == r) ++e;
      if (r >= 0) {
        Acc& a = acc[static_cast<std::size_t>(r)];
        a.size += e - x;
        a.x0 = std::min(a.x0, x);
        a.x1 = std::max(a.x1, e - 1);
        a.y0 = std::min(a.y0, y);
        a.y1 = y;
        for (int i = 0; i < c; ++i) {
          const float* v = row[static_cast<std::size_t>(i)];
          double s = 0.0;
          for (int j = x; j < e; ++j) s += v[j];
          a.sum[static_cast<std::size_t>(i)] += s;
        }
      }
      x = e;
    }
  }
  Segmentation seg;
  seg.labels = std::move(labels);
  seg.count = count;
  seg.size.resize(static_cast<std::size_t>(count));
  seg.bbox.resize(static_cast<std::size_t>(count));
  seg.mean.resize(static_cast<std::size_t>(count));
  for (std::size_t r = 0; r < acc.size(); ++r) {
    const Acc& a = acc[r];
    seg.size[r] = a.size;
    seg.bbox[r] = cv::Rect(a.x0, a.y0, a.x1 - a.x0 + 1, a.y1 - a.y0 + 1);
    cv::Vec4f m(0.0f, 0.0f, 0.0f, 0.0f);
    for (int i = 0; i < c; ++i) m[i] = static_cast<float>(a.sum[static_cast<std::size_t>(i)] / a.size);
    seg.mean[r] = m;
  }
  return seg;
}

// The common path once ws.input / ws.inputValid hold the full-size planes.
Segmentation run(detail::WorkspaceBuffers& ws, const GridParams& gp) {
  const cv::Size full = ws.input[0].size();
  if (full.area() > kMaxPixels)
    throw Error("image", "too large for graph segmentation (" + std::to_string(full.area()) +
                             " pixels, limit " + std::to_string(kMaxPixels) + ")");
  // Reduced planes are new matrices (pyrDown allocates), so the input planes stay untouched.
  ws.reduced = ws.input;
  ws.valid = ws.inputValid;
  for (int l = 0; l < gp.pyramidLevels; ++l) reducePlanes(ws.reduced, ws.valid);
  smoothPlanes(ws.reduced, ws.planes, ws.valid, gp.sigma, ws.scratch);

  const double area = std::ldexp(1.0, 2 * gp.pyramidLevels);  // 4^L full pixels per level pixel
  const double k = gp.k / area;
  const int minSize = static_cast<int>(std::ceil(gp.minSize / area));
  cv::Mat labels;
  int count = segmentGrid(ws, gp, k, minSize, labels);
  if (gp.pyramidLevels == 0) return finish(std::move(labels), count, ws.input);

  cv::Mat fullLabels(full, CV_32SC1);
  const int sh = gp.pyramidLevels;
  for (int y = 0; y < full.height; ++y) {
    const int* src = labels.ptr<int>(y >> sh);
    int* dst = fullLabels.ptr<int>(y);
    const unsigned char* v = ws.inputValid.empty() ? nullptr : ws.inputValid.ptr<unsigned char>(y);
    for (int x = 0; x < full.width; ++x) dst[x] = (v && !v[x]) ? -1 : src[x >> sh];
  }
  count = densify(fullLabels, ws.remap, count);
  return finish(std::move(fullLabels), count, ws.input);
}

// Fills ws.input (float planes) and ws.inputValid from a Mat + optional mask; non-finite values
// become invalid.
void loadInput(detail::WorkspaceBuffers& ws, const cv::Mat& image, const cv::Mat& valid) {
  if (image.empty()) throw Error("image", "empty image");
  if (image.channels() < 1 || image.channels() > 4)
    throw Error("image", "expected 1..4 channels, found " + std::to_string(image.channels()));
  if (image.depth() != CV_8U && image.depth() != CV_16U && image.depth() != CV_32F)
    throw Error("image", "expected an 8-bit, 16-bit or float image");
  if (!valid.empty() && (valid.type() != CV_8UC1 || valid.size() != image.size()))
    throw Error("valid", "expected a CV_8UC1 mask of the image size");
  ws.input.resize(static_cast<std::size_t>(image.channels()));
  if (image.channels() == 1) {
    image.convertTo(ws.input[0], CV_32F);
  } else {
    cv::split(image, ws.split);  // split at the source depth (less traffic than float first)
    for (std::size_t i = 0; i < ws.split.size(); ++i) ws.split[i].convertTo(ws.input[i], CV_32F);
  }
  cv::Mat ok;
  if (image.depth() == CV_32F) {
    // x == x is false for NaN; infinities are caught by the range check.
    for (const cv::Mat& p : ws.input) {
      cv::Mat finite = (p == p) & (p < FLT_MAX) & (p > -FLT_MAX);
      ok = ok.empty() ? finite : (ok & finite);
    }
    if (static_cast<std::size_t>(cv::countNonZero(ok)) == ok.total()) ok.release();
  }
  if (!valid.empty()) ok = ok.empty() ? (valid != 0) : (ok & (valid != 0));
  if (ok.empty()) {
    ws.inputValid.release();
  } else {
    ws.inputValid = ok / 255;
    for (cv::Mat& p : ws.input) p.setTo(0.0f, ws.inputValid == 0);
  }
}

Segmentation runWith(Workspace* workspace, const GridParams& gp, const cv::Mat& image,
                     const cv::Mat& valid) {
  Workspace local;
  detail::WorkspaceBuffers& ws = workspace ? workspace->buffers() : local.buffers();
  loadInput(ws, image, valid);
  return run(ws, gp);
}

GridParams gridParams(const ImageParams& p, bool wrapColumns = false) {
  GridParams g;
  static_cast<ImageParams&>(g) = p;
  g.wrapColumns = wrapColumns;
  return g;
}

}  // namespace

Segmentation segmentImage(const cv::Mat& image, const ImageParams& params, const cv::Mat& valid,
                          Workspace* workspace) {
  params.validate();
  return runWith(workspace, gridParams(params), image, valid);
}

Segmentation segmentImage(const MultispectralImage& image, const std::vector<Band>& bands,
                          const ImageParams& params, Workspace* workspace) {
  params.validate();
  if (image.empty()) throw Error("image", "empty image");
  if (bands.empty() || bands.size() > 4)
    throw Error("bands", "expected 1..4 bands, found " + std::to_string(bands.size()));
  std::vector<cv::Mat> planes;
  for (Band b : bands) planes.push_back(image.band(b));
  cv::Mat merged;
  cv::merge(planes, merged);
  return runWith(workspace, gridParams(params), merged, image.validMask());
}

Segmentation segmentDepth(const cv::Mat& depth, const cv::Mat& valid, const ImageParams& params,
                          Workspace* workspace) {
  params.validate();
  if (depth.empty() || depth.channels() != 1)
    throw Error("depth", "expected a non-empty single-band image");
  return runWith(workspace, gridParams(params), depth, valid);
}

Segmentation segmentRangeImage(const cv::Mat& range, const cv::Mat& valid,
                               const RangeImageParams& params, Workspace* workspace) {
  params.validate();
  if (range.empty() || range.channels() != 1)
    throw Error("range", "expected a non-empty single-band range image");
  if (!valid.empty() && (valid.type() != CV_8UC1 || valid.size() != range.size()))
    throw Error("valid", "expected a CV_8UC1 mask of the range image size");
  cv::Mat r;
  range.convertTo(r, CV_32F);
  cv::Mat ok = r > 0.0f;  // NaN compares false, so NaN cells are invalid too
  if (!valid.empty()) ok &= (valid != 0);
  return runWith(workspace, gridParams(params, params.wrapColumns), r, ok);
}

}  // namespace sylva::segmentation
