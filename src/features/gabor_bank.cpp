// GaborBank: the separable SIMD path (row and column passes over tiles, fused energy sinks).
// Contract: include/sylva/features/texture.hpp.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "gabor_plan.hpp"
#include "texture_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"

namespace sylva::features {
namespace {

using detail::GaborPlan;
using detail::Group;
using detail::GroupKind;
using detail::kTileCols;
using detail::kTileRows;


// Hot loops. target_clones gives an AVX2+FMA build next to the baseline one, chosen at load time;
// each clone is deterministic on its own, and the thread count never changes which runs. Not under
// the sanitizers: the clone's resolver runs during relocation, before their runtime is set up,
// and its instrumented code crashes there (ThreadSanitizer: segfault before main).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__SANITIZE_THREAD__)
#define SYLVA_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SYLVA_SIMD_CLONES
#endif

#define SYLVA_INLINE [[gnu::always_inline]] inline

// 8-float vectors (GCC/Clang vector extension): one AVX register in the x86-64-v3 clone, two SSE
// registers in the baseline one. Loops keep several independent accumulators in registers over
// all taps (one load + FMAs per tap), instead of re-reading and re-writing a row per tap.
// The vector helpers are always inlined, so GCC's "AVX vector passed by value changes the ABI"
// note (-Wpsabi) does not apply; it is silenced for the kernel section only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
typedef float V8 __attribute__((vector_size(32)));
constexpr int kLanes = 8;
constexpr int kWidthMultiple = 32;  // buffers are padded to this; 4 vectors per row-pass step

SYLVA_INLINE V8 load8(const float* p) {
  V8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
SYLVA_INLINE void store8(float* p, V8 v) { std::memcpy(p, &v, sizeof v); }

SYLVA_INLINE void rowReal(const float* __restrict in, const float* __restrict h, int taps,
                          float* __restrict out, int w) {
  for (int x = 0; x < w; x += 4 * kLanes) {
    V8 a0 = {}, a1 = {}, a2 = {}, a3 = {};
    for (int t = 0; t < taps; ++t) {
      const float c = h[t];
      const float* s = in + x + t;
      a0 += c * load8(s);
      a1 += c * load8(s + kLanes);
      a2 += c * load8(s + 2 * kLanes);
      a3 += c * load8(s + 3 * kLanes);
    }
    store8(out + x, a0);
    store8(out + x + kLanes, a1);
    store8(out + x + 2 * kLanes, a2);
    store8(out + x + 3 * kLanes, a3);
  }
}

SYLVA_INLINE void rowComplex(const float* __restrict in, const float* __restrict hr,
                             const float* __restrict hi, int taps, float* __restrict outR,
                             float* __restrict outI, int w) {
  for (int x = 0; x < w; x += 4 * kLanes) {
    V8 r0 = {}, r1 = {}, r2 = {}, r3 = {}, i0 = {}, i1 = {}, i2 = {}, i3 = {};
    for (int t = 0; t < taps; ++t) {
      const float cr = hr[t], ci = hi[t];
      const float* s = in + x + t;
      const V8 v0 = load8(s), v1 = load8(s + kLanes), v2 = load8(s + 2 * kLanes),
               v3 = load8(s + 3 * kLanes);
      r0 += cr * v0;
      r1 += cr * v1;
      r2 += cr * v2;
      r3 += cr * v3;
      i0 += ci * v0;
      i1 += ci * v1;
      i2 += ci * v2;
      i3 += ci * v3;
    }
    store8(outR + x, r0);
    store8(outR + x + kLanes, r1);
    store8(outR + x + 2 * kLanes, r2);
    store8(outR + x + 3 * kLanes, r3);
    store8(outI + x, i0);
    store8(outI + x + kLanes, i1);
    store8(outI + x + 2 * kLanes, i2);
    store8(outI + x + 3 * kLanes, i3);
  }
}

// Two real column convolutions: oa = ha * a, ob = hb * b, over rows j..j+taps-1 (stride w).
// Used as (a, a, re, im) for a real input and complex taps, and as (re, im, g, g) for complex
// rows and real taps. Inputs are read only, so a == b is fine.
struct TwoAcc {
  V8 a0, a1, b0, b1;
};
// Σ_t ha[t]·a[t][x..x+15] and Σ_t hb[t]·b[t][x..x+15] (rows of stride w) in registers.
SYLVA_INLINE TwoAcc twoTaps(const float* a, const float* b, const float* __restrict ha,
                            const float* __restrict hb, int taps, int w, int x) {
  TwoAcc r = {};
  for (int t = 0; t < taps; ++t) {
    const float ca = ha[t], cb = hb[t];
    const float* sa = a + static_cast<std::ptrdiff_t>(t) * w + x;
    const float* sb = b + static_cast<std::ptrdiff_t>(t) * w + x;
    r.a0 += ca * load8(sa);
    r.a1 += ca * load8(sa + kLanes);
    r.b0 += cb * load8(sb);
    r.b1 += cb * load8(sb + kLanes);
  }
  return r;
}

SYLVA_INLINE void colTwo(const float* a, const float* b, const float* __restrict ha,
                         const float* __restrict hb, int taps, int w, float* __restrict oa,
                         float* __restrict ob) {
  for (int x = 0; x < w; x += 2 * kLanes) {
    const TwoAcc r = twoTaps(a, b, ha, hb, taps, w, x);
    store8(oa + x, r.a0);
    store8(oa + x + kLanes, r.a1);
    store8(ob + x, r.b0);
    store8(ob + x + kLanes, r.b1);
  }
}

// Column pass of a pair: P = hr*Ar, Q = hi*Ai, R = hi*Ar, S = hr*Ai; then
// G_n = (P - Q) + i(R + S) and G_m = (P + Q) + i(R - S), written to (p, r) and (q, s).
struct PairAcc {
  V8 p0, p1, q0, q1, r0, r1, s0, s1;
};
// P = hr*Ar, Q = hi*Ai, R = hi*Ar, S = hr*Ai for 16 columns from x, in registers.
SYLVA_INLINE PairAcc pairTaps(const float* __restrict ar, const float* __restrict ai,
                              const float* __restrict hr, const float* __restrict hi, int taps,
                              int w, int x) {
  PairAcc a = {};
  for (int t = 0; t < taps; ++t) {
    const float cr = hr[t], ci = hi[t];
    const float* sr = ar + static_cast<std::ptrdiff_t>(t) * w + x;
    const float* si = ai + static_cast<std::ptrdiff_t>(t) * w + x;
    const V8 vr0 = load8(sr), vr1 = load8(sr + kLanes), vi0 = load8(si), vi1 = load8(si + kLanes);
    a.p0 += cr * vr0;
    a.p1 += cr * vr1;
    a.q0 += ci * vi0;
    a.q1 += ci * vi1;
    a.r0 += ci * vr0;
    a.r1 += ci * vr1;
    a.s0 += cr * vi0;
    a.s1 += cr * vi1;
  }
  return a;
}

SYLVA_INLINE void colPair(const float* __restrict ar, const float* __restrict ai,
                          const float* __restrict hr, const float* __restrict hi, int taps, int w,
                          float* __restrict p, float* __restrict q, float* __restrict r,
                          float* __restrict s) {
  for (int x = 0; x < w; x += 2 * kLanes) {
    const PairAcc a = pairTaps(ar, ai, hr, hi, taps, w, x);
    store8(p + x, a.p0 - a.q0);  // Re G_n
    store8(p + x + kLanes, a.p1 - a.q1);
    store8(r + x, a.r0 + a.s0);  // Im G_n
    store8(r + x + kLanes, a.r1 + a.s1);
    store8(q + x, a.p0 + a.q0);  // Re G_m
    store8(q + x + kLanes, a.p1 + a.q1);
    store8(s + x, a.r0 - a.s0);  // Im G_m
    store8(s + x + kLanes, a.r1 - a.s1);
  }
}

// Fused column passes for the energy path: the zero-mean correction (G -= c·blur) and
// acc += |G|² are applied to the register accumulators, so G never goes through memory.
// c = cr + i·ci; for the partner m of a pair, c is conj(c_n).
SYLVA_INLINE void colTwoEnergy(const float* a, const float* b, const float* __restrict ha,
                               const float* __restrict hb, int taps, int w,
                               const float* __restrict blur, float cr, float ci,
                               float* __restrict acc) {
  for (int x = 0; x < w; x += 2 * kLanes) {
    const TwoAcc r = twoTaps(a, b, ha, hb, taps, w, x);
    const V8 bl0 = load8(blur + x), bl1 = load8(blur + x + kLanes);
    const V8 re0 = r.a0 - cr * bl0, re1 = r.a1 - cr * bl1, im0 = r.b0 - ci * bl0,
             im1 = r.b1 - ci * bl1;
    store8(acc + x, load8(acc + x) + re0 * re0 + im0 * im0);
    store8(acc + x + kLanes, load8(acc + x + kLanes) + re1 * re1 + im1 * im1);
  }
}

SYLVA_INLINE void colPairEnergy(const float* __restrict ar, const float* __restrict ai,
                                const float* __restrict hr, const float* __restrict hi, int taps,
                                int w, const float* __restrict blur, float cr, float ci,
                                float* __restrict accN, float* __restrict accM) {
  for (int x = 0; x < w; x += 2 * kLanes) {
    const PairAcc a = pairTaps(ar, ai, hr, hi, taps, w, x);
    const V8 bl0 = load8(blur + x), bl1 = load8(blur + x + kLanes);
    const V8 nRe0 = a.p0 - a.q0 - cr * bl0, nRe1 = a.p1 - a.q1 - cr * bl1;
    const V8 nIm0 = a.r0 + a.s0 - ci * bl0, nIm1 = a.r1 + a.s1 - ci * bl1;
    const V8 mRe0 = a.p0 + a.q0 - cr * bl0, mRe1 = a.p1 + a.q1 - cr * bl1;
    const V8 mIm0 = a.r0 - a.s0 + ci * bl0, mIm1 = a.r1 - a.s1 + ci * bl1;
    store8(accN + x, load8(accN + x) + nRe0 * nRe0 + nIm0 * nIm0);
    store8(accN + x + kLanes, load8(accN + x + kLanes) + nRe1 * nRe1 + nIm1 * nIm1);
    store8(accM + x, load8(accM + x) + mRe0 * mRe0 + mIm0 * mIm0);
    store8(accM + x + kLanes, load8(accM + x + kLanes) + mRe1 * mRe1 + mIm1 * mIm1);
  }
}

struct StripBuffers {
  std::vector<float> ag, ar, ai, blur, t0, t1, t2, t3;
  void resize(int rows, int w) {
    const auto n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(w);
    ag.resize(n);
    blur.resize(n);
    ar.resize(n);
    ai.resize(n);
    for (auto* v : {&t0, &t1, &t2, &t3}) v->resize(static_cast<std::size_t>(w));
  }
};

// Runs every kernel of the plan over the tile of output rows [y0, y1) and columns
// [x0, x0 + w) of the padded image (w a multiple of kWidthMultiple; buffer rows have stride w),
// calling sink(scaleIndex, orientation, localRow, re, im) with G before the phase e^{iψ}.

template <class Sink>
SYLVA_INLINE void runStrip(const GaborPlan& plan, const cv::Mat& pad, int x0, int w, int y0, int y1,
                           StripBuffers& b, Sink& sink) {
  const int taps = plan.taps;
  const int rows = (y1 - y0) + 2 * plan.r;
  auto inRow = [&](int i) { return pad.ptr<float>(y0 + i) + x0; };
  auto at = [w](std::vector<float>& v, int row) {
    return v.data() + static_cast<std::ptrdiff_t>(row) * w;
  };
  const bool needAg = plan.orientations % 2 == 0 || plan.zeroMean;
  if (needAg)
    for (int i = 0; i < rows; ++i) rowReal(inRow(i), plan.gauss.data(), taps, at(b.ag, i), w);
  const float* g = plan.gauss.data();
  if (plan.zeroMean)  // blur = I ⋆ envelope (2D Gaussian), shared by every kernel; with
                      // !zeroMean it stays all zeros (c = 0) for the fused passes
    for (int j = 0; j + 1 < y1 - y0; j += 2)
      colTwo(at(b.ag, j), at(b.ag, j + 1), g, g, taps, w, at(b.blur, j), at(b.blur, j + 1));
  if (plan.zeroMean && (y1 - y0) % 2 == 1) {
    const int j = y1 - y0 - 1;
    colTwo(at(b.ag, j), at(b.ag, j), g, g, taps, w, at(b.blur, j), b.t0.data());
  }
  // Applies the zero-mean correction, then hands the row to the sink.
  auto emit = [&](int k, int o, int j, float cr, float ci, float* re, float* im)
                  __attribute__((always_inline)) {
    if (plan.zeroMean) {
      const float* bl = at(b.blur, j);
      for (int x = 0; x < w; ++x) {
        re[x] -= cr * bl[x];
        im[x] -= ci * bl[x];
      }
    }
    sink(k, o, j, re, im);
  };
  for (int k = 0; k < plan.scales; ++k) {
    for (const Group& grp : plan.groups[static_cast<std::size_t>(k)]) {
      if (grp.kind != GroupKind::Col90)
        for (int i = 0; i < rows; ++i)
          rowComplex(inRow(i), grp.hxRe.data(), grp.hxIm.data(), taps, at(b.ar, i), at(b.ai, i), w);
      for (int j = 0; j < y1 - y0; ++j) {
        if constexpr (requires { sink.accRow(0, 0); }) {
          if (sink.fused()) {
            switch (grp.kind) {
              case GroupKind::Row0:
                colTwoEnergy(at(b.ar, j), at(b.ai, j), g, g, taps, w, at(b.blur, j), grp.cRe,
                             grp.cIm, sink.accRow(grp.n, j));
                break;
              case GroupKind::Col90:
                colTwoEnergy(at(b.ag, j), at(b.ag, j), grp.hyRe.data(), grp.hyIm.data(), taps, w,
                             at(b.blur, j), grp.cRe, grp.cIm, sink.accRow(grp.n, j));
                break;
              case GroupKind::Pair:
                colPairEnergy(at(b.ar, j), at(b.ai, j), grp.hyRe.data(), grp.hyIm.data(), taps, w,
                              at(b.blur, j), grp.cRe, grp.cIm, sink.accRow(grp.n, j),
                              sink.accRow(grp.m, j));
                break;
            }
            continue;
          }
        }
        switch (grp.kind) {
          case GroupKind::Row0:
            colTwo(at(b.ar, j), at(b.ai, j), g, g, taps, w, b.t0.data(), b.t1.data());
            emit(k, grp.n, j, grp.cRe, grp.cIm, b.t0.data(), b.t1.data());
            break;
          case GroupKind::Col90:
            colTwo(at(b.ag, j), at(b.ag, j), grp.hyRe.data(), grp.hyIm.data(), taps, w,
                   b.t0.data(), b.t1.data());
            emit(k, grp.n, j, grp.cRe, grp.cIm, b.t0.data(), b.t1.data());
            break;
          case GroupKind::Pair:
            colPair(at(b.ar, j), at(b.ai, j), grp.hyRe.data(), grp.hyIm.data(), taps, w,
                    b.t0.data(), b.t1.data(), b.t2.data(), b.t3.data());
            emit(k, grp.n, j, grp.cRe, grp.cIm, b.t0.data(), b.t2.data());
            emit(k, grp.m, j, grp.cRe, -grp.cIm, b.t1.data(), b.t3.data());
            break;
        }
      }
    }
  }
}

int paddedWidth(int w) { return (w + kWidthMultiple - 1) / kWidthMultiple * kWidthMultiple; }

// The grey image with an r-pixel BORDER_REFLECT_101 frame, plus zero columns on the right so
// every row pass can run over paddedWidth(w) outputs (those extra outputs are never used), written
// into the caller's `wide` (reallocated only when the size changes); `converted` holds a non-float
// input converted to CV_32F.
void padGray(const cv::Mat& gray, int r, const char* what, cv::Mat& wide, cv::Mat& converted) {
  if (gray.empty()) throw Error(what, "image is empty");
  if (gray.channels() != 1)
    throw Error(what, "expected 1 channel, found " + std::to_string(gray.channels()));
  const cv::Mat* f = &gray;
  if (gray.depth() != CV_32F) {
    gray.convertTo(converted, CV_32F);
    f = &converted;
  }
  const int w = gray.cols, h = gray.rows, wp = paddedWidth(w);
  wide.create(h + 2 * r, wp + 2 * r, CV_32F);
  cv::Mat core = wide(cv::Rect(0, 0, w + 2 * r, h + 2 * r));
  cv::copyMakeBorder(*f, core, r, r, r, r, cv::BORDER_REFLECT_101);
  if (wp > w) wide(cv::Rect(w + 2 * r, 0, wp - w, h + 2 * r)).setTo(0);
}

// The padded input of one call. Kept per calling thread and reused across calls (a fresh
// multi-megabyte allocation per frame costs more in page faults than the copy itself); it lives
// in the calling function, and the tiles only read it while that call runs.
struct PaddedInput {
  cv::Mat wide, converted;
};

// Accumulates |G|² per orientation (and per scale when asked) over the strip, then writes
// E (eq. 6.8), θ and the intensity view.
// Rows have stride `stride` (the padded width) so the fused passes can write whole vectors.
struct EnergySink {
  int w = 0, stride = 0, n = 0, s = 0;
  bool perScale = false;
  std::vector<float> acc;    // [orientation][row][x]
  std::vector<float> scale;  // [scale][row][x]
  int rows = 0;
  void reset(int stripRows) {
    rows = stripRows;
    acc.assign(static_cast<std::size_t>(n) * stripRows * stride, 0.f);
    if (perScale) scale.assign(static_cast<std::size_t>(s) * stripRows * stride, 0.f);
  }
  bool fused() const { return !perScale; }
  float* accRow(int o, int j) {
    return acc.data() + (static_cast<std::ptrdiff_t>(o) * rows + j) * stride;
  }
  SYLVA_INLINE void operator()(int k, int o, int j, const float* __restrict re,
                               const float* __restrict im) {
    float* __restrict a = accRow(o, j);
    for (int x = 0; x < w; ++x) a[x] += re[x] * re[x] + im[x] * im[x];
    if (perScale) {
      float* __restrict p = scale.data() + (static_cast<std::ptrdiff_t>(k) * rows + j) * stride;
      for (int x = 0; x < w; ++x) p[x] += re[x] * re[x] + im[x] * im[x];
    }
  }
};

SYLVA_SIMD_CLONES void runEnergyStrips(const GaborPlan& plan, const cv::Mat& pad, int x0, int w,
                                       int y0, int y1, StripBuffers& b, EnergySink& sink) {
  runStrip(plan, pad, x0, w, y0, y1, b, sink);
}
#pragma GCC diagnostic pop

// body(x0, x1, y0, y1) for every tile of a paddedWidth x height area.
template <class Body>
void forTiles(int paddedW, int height, const Body& body) {
  const int tx = (paddedW + kTileCols - 1) / kTileCols, ty = (height + kTileRows - 1) / kTileRows;
  cv::parallel_for_(cv::Range(0, tx * ty), [&](const cv::Range& range) {
    for (int t = range.start; t < range.end; ++t) {
      const int i = t % tx, j = t / tx;
      body(i * kTileCols, std::min(paddedW, (i + 1) * kTileCols), j * kTileRows,
           std::min(height, (j + 1) * kTileRows));
    }
  });
}

}  // namespace

GaborBank::GaborBank(GaborBankParams params)
    : params_((params.validate(), params)),
      plan_(std::make_shared<const GaborPlan>(detail::makeGaborPlan(params_))) {}

GaborEnergy GaborBank::energy(const cv::Mat& gray, bool withScaleEnergy) const {
  GaborEnergy out;
  energy(gray, out, withScaleEnergy);
  return out;
}

void GaborBank::energy(const cv::Mat& gray, GaborEnergy& out, bool withScaleEnergy) const {
  const GaborPlan& plan = *plan_;
  thread_local PaddedInput input;
  padGray(gray, plan.r, "gabor.input", input.wide, input.converted);
  const cv::Mat& pad = input.wide;
  const int w = gray.cols, h = gray.rows, N = plan.orientations, S = plan.scales;
  out.energy.create(h, w, CV_32FC(N));
  out.dominant.create(h, w, CV_8UC1);
  out.intensity.create(h, w, CV_32FC1);
  if (withScaleEnergy) out.scaleEnergy.create(h, w, CV_32FC(S));
  const float invS = 1.0f / static_cast<float>(S);
  const float invN = 1.0f / static_cast<float>(N);
  forTiles(paddedWidth(w), h, [&](int x0, int x1, int y0, int y1) {
    // Per-thread scratch, kept across tiles and calls: allocating ~0.5 MB per tile costs page
    // faults that are as expensive as the filtering. Contents never carry over (see reset()).
    thread_local StripBuffers buf;
    thread_local EnergySink sink;
    buf.resize(kTileRows + 2 * plan.r, kTileCols);
    if (!plan.zeroMean) std::fill(buf.blur.begin(), buf.blur.end(), 0.f);  // c = 0, blur unused
    sink.w = std::min(x1, w) - x0;  // valid columns of this tile
    sink.stride = x1 - x0;
    sink.n = N;
    sink.s = S;
    sink.perScale = withScaleEnergy;
    sink.reset(y1 - y0);
    runEnergyStrips(plan, pad, x0, x1 - x0, y0, y1, buf, sink);
    for (int j = 0; j < y1 - y0; ++j) {
      float* e = out.energy.ptr<float>(y0 + j) + static_cast<std::ptrdiff_t>(x0) * N;
      unsigned char* dom = out.dominant.ptr<unsigned char>(y0 + j) + x0;
      float* inten = out.intensity.ptr<float>(y0 + j) + x0;
      for (int x = 0; x < sink.w; ++x) {
        float best = -1.f, sum = 0.f;
        int arg = 0;
        for (int o = 0; o < N; ++o) {
          const float v = sink.accRow(o, j)[x] * invS;
          e[x * N + o] = v;
          sum += v;
          if (v > best) {
            best = v;
            arg = o;
          }
        }
        dom[x] = static_cast<unsigned char>(arg);
        inten[x] = sum * invN;
      }
      if (withScaleEnergy) {
        float* p = out.scaleEnergy.ptr<float>(y0 + j) + static_cast<std::ptrdiff_t>(x0) * S;
        for (int x = 0; x < sink.w; ++x)
          for (int k = 0; k < S; ++k)
            p[x * S + k] = sink.scale[(static_cast<std::size_t>(k) * (y1 - y0) + j) * sink.stride +
                                      static_cast<std::size_t>(x)];
      }
    }
  });
  if (!withScaleEnergy) out.scaleEnergy.release();
}

std::vector<std::pair<cv::Mat, cv::Mat>> GaborBank::responses(const cv::Mat& gray) const {
  const GaborPlan& plan = *plan_;
  thread_local PaddedInput input;
  padGray(gray, plan.r, "gabor.input", input.wide, input.converted);
  const cv::Mat& pad = input.wide;
  const int w = gray.cols, h = gray.rows, N = plan.orientations;
  std::vector<std::pair<cv::Mat, cv::Mat>> out(static_cast<std::size_t>(plan.scales * N));
  for (auto& [re, im] : out) {
    re.create(h, w, CV_32F);
    im.create(h, w, CV_32F);
  }
  forTiles(paddedWidth(w), h, [&](int x0, int x1, int y0, int y1) {
    thread_local StripBuffers buf;
    buf.resize(kTileRows + 2 * plan.r, kTileCols);
    const int valid = std::min(x1, w) - x0;
    auto sink = [&](int k, int o, int j, const float* re, const float* im) {
      auto& dst = out[static_cast<std::size_t>(k * N + o)];
      float* dr = dst.first.ptr<float>(y0 + j) + x0;
      float* di = dst.second.ptr<float>(y0 + j) + x0;
      for (int x = 0; x < valid; ++x) {  // multiply by e^{iψ}
        dr[x] = plan.cosPsi * re[x] - plan.sinPsi * im[x];
        di[x] = plan.sinPsi * re[x] + plan.cosPsi * im[x];
      }
    };
    runStrip(plan, pad, x0, x1 - x0, y0, y1, buf, sink);
  });
  return out;
}

}  // namespace sylva::features
