#include "sylva/features/texture.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "sylva/core/error.hpp"

namespace sylva::features {

// ---- parameters ------------------------------------------------------------------------------
void GaborBankParams::validate() const {
  if (kernelSize < 3 || kernelSize % 2 == 0)
    throw Error("gabor.kernelSize", "must be odd and >= 3, got " + std::to_string(kernelSize));
  if (!(lambda > 0.0) || !std::isfinite(lambda))
    throw Error("gabor.lambda", "must be a positive number");
  if (!std::isfinite(psiDegrees)) throw Error("gabor.psiDegrees", "must be finite");
  if (scales < 1 || scales > 16)
    throw Error("gabor.scales", "must be in 1..16, got " + std::to_string(scales));
  if (orientations < 2 || orientations > 64)
    throw Error("gabor.orientations", "must be in 2..64, got " + std::to_string(orientations));
  if (!(omega0 > 0.0) || !std::isfinite(omega0))
    throw Error("gabor.omega0", "must be a positive number (cycles per pixel)");
  if (omega(scales) >= 0.5)
    throw Error("gabor.omega0", "highest scale " + std::to_string(omega(scales)) +
                                    " cycles/pixel is not below Nyquist (0.5)");
}

double GaborBankParams::omega(int k) const {
  return scaleLaw == GaborScaleLaw::Linear ? omega0 * 2.0 * k : omega0 * std::ldexp(1.0, k);
}

double GaborBankParams::orientationRadians(int n) const {
  return std::numbers::pi * static_cast<double>(n) / static_cast<double>(orientations);
}

void UnstructuredTextureParams::validate() const {
  bank.validate();
  if (!(t0 >= 0.0) || !std::isfinite(t0)) throw Error("texture.t0", "must be a number >= 0");
}

void UnstructuredPercentageParams::validate() const {
  bank.validate();
  if (!(minMeanEnergy >= 0.0) || !std::isfinite(minMeanEnergy))
    throw Error("texture.minMeanEnergy", "must be a number >= 0");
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

// ---- the separable bank ----------------------------------------------------------------------
namespace {

// Fixed partitions: results never depend on the thread count. The bank works on tiles (the row
// passes recompute 2r halo rows per tile, so tall tiles; narrow enough that a tile's buffers
// stay in L2); per-pixel region steps use row strips.
constexpr int kStripRows = 16;
constexpr int kTileRows = 64;
constexpr int kTileCols = 128;  // a multiple of kWidthMultiple

// One orientation (or conjugate pair of orientations) at one scale.
//   kind Row0: φ = 0 — complex row factor, real (Gaussian) column factor.
//   kind Pair: φ_n and φ_m = 180° - φ_n — shared column factor, conjugate row factors.
//   kind Col90: φ = 90° — real (Gaussian) row factor (shared by all scales), complex column.
enum class GroupKind { Row0, Pair, Col90 };

struct Group {
  GroupKind kind = GroupKind::Pair;
  int n = 0, m = -1;
  std::vector<float> hxRe, hxIm, hyRe, hyIm;
  // Zero-mean correction (before e^{iψ}): G -= c·(I ⋆ envelope), c = Σg / Σenvelope; c of the
  // partner m is conj(c) of n.
  float cRe = 0.f, cIm = 0.f;
};

struct Plan {
  int r = 0, taps = 0, scales = 0, orientations = 0;
  std::vector<float> gauss;
  std::vector<std::vector<Group>> groups;  // [scale][group]
  float cosPsi = 0.f, sinPsi = 0.f;
  bool zeroMean = false;
};

// Σ of a 1D factor as a complex number (double).
std::pair<double, double> tapSum(const std::vector<float>& re, const std::vector<float>& im) {
  double a = 0, b = 0;
  for (std::size_t i = 0; i < re.size(); ++i) {
    a += re[i];
    b += im[i];
  }
  return {a, b};
}

Plan makePlan(const GaborBankParams& p) {
  Plan plan;
  plan.r = p.kernelSize / 2;
  plan.taps = p.kernelSize;
  plan.scales = p.scales;
  plan.orientations = p.orientations;
  const double psi = p.psiDegrees * std::numbers::pi / 180.0;
  plan.cosPsi = static_cast<float>(std::cos(psi));
  plan.sinPsi = static_cast<float>(std::sin(psi));
  plan.zeroMean = p.zeroMean;
  std::vector<double> env(static_cast<std::size_t>(plan.taps));
  for (int t = 0; t < plan.taps; ++t) {
    const double x = t - plan.r;
    env[static_cast<std::size_t>(t)] = std::exp(-x * x / (p.lambda * p.lambda));
    plan.gauss.push_back(static_cast<float>(env[static_cast<std::size_t>(t)]));
  }
  auto factor = [&](double freq, std::vector<float>& re, std::vector<float>& im) {
    for (int t = 0; t < plan.taps; ++t) {
      const double x = t - plan.r;
      re.push_back(static_cast<float>(env[static_cast<std::size_t>(t)] *
                                      std::cos(2.0 * std::numbers::pi * freq * x)));
      im.push_back(static_cast<float>(env[static_cast<std::size_t>(t)] *
                                      std::sin(2.0 * std::numbers::pi * freq * x)));
    }
  };
  const int N = p.orientations;
  for (int k = 1; k <= p.scales; ++k) {
    const double w = p.omega(k);
    std::vector<Group> gs;
    Group g0;
    g0.kind = GroupKind::Row0;
    g0.n = 0;
    factor(w, g0.hxRe, g0.hxIm);
    gs.push_back(std::move(g0));
    for (int n = 1; 2 * n < N; ++n) {
      Group g;
      g.kind = GroupKind::Pair;
      g.n = n;
      g.m = N - n;
      const double phi = p.orientationRadians(n);
      factor(w * std::cos(phi), g.hxRe, g.hxIm);
      factor(w * std::sin(phi), g.hyRe, g.hyIm);
      gs.push_back(std::move(g));
    }
    if (N % 2 == 0) {
      Group g;
      g.kind = GroupKind::Col90;
      g.n = N / 2;
      factor(w, g.hyRe, g.hyIm);
      gs.push_back(std::move(g));
    }
    if (p.zeroMean) {
      double envSum = 0;
      for (double e : env) envSum += e;
      const std::vector<float> zero(env.size(), 0.f);
      for (Group& g : gs) {
        const auto [xr, xi] = g.kind == GroupKind::Col90 ? tapSum(plan.gauss, zero)
                                                         : tapSum(g.hxRe, g.hxIm);
        const auto [yr, yi] = g.kind == GroupKind::Row0 ? tapSum(plan.gauss, zero)
                                                        : tapSum(g.hyRe, g.hyIm);
        g.cRe = static_cast<float>((xr * yr - xi * yi) / (envSum * envSum));
        g.cIm = static_cast<float>((xr * yi + xi * yr) / (envSum * envSum));
      }
    }
    plan.groups.push_back(std::move(gs));
  }
  return plan;
}

// Hot loops. target_clones gives an AVX2+FMA build next to the baseline one, chosen at load time;
// each clone is deterministic on its own, and the thread count never changes which runs.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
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
SYLVA_INLINE void runStrip(const Plan& plan, const cv::Mat& pad, int x0, int w, int y0, int y1,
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
// every row pass can run over paddedWidth(w) outputs (those extra outputs are never used).
// Written into a per-thread buffer that is reused across calls of the same size: a fresh
// multi-megabyte allocation per frame costs more in page faults than the copy itself. The
// returned header is valid until the calling thread's next call.
const cv::Mat& padGray(const cv::Mat& gray, int r, const char* what) {
  if (gray.empty()) throw Error(what, "image is empty");
  if (gray.channels() != 1)
    throw Error(what, "expected 1 channel, found " + std::to_string(gray.channels()));
  thread_local cv::Mat wide, converted;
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
  return wide;
}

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

SYLVA_SIMD_CLONES void runEnergyStrips(const Plan& plan, const cv::Mat& pad, int x0, int w,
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

template <class Sink>
void forStrips(int height, const Sink& body) {
  const int strips = (height + kStripRows - 1) / kStripRows;
  cv::parallel_for_(cv::Range(0, strips), [&](const cv::Range& range) {
    for (int s = range.start; s < range.end; ++s)
      body(s * kStripRows, std::min(height, (s + 1) * kStripRows));
  });
}

}  // namespace

GaborBank::GaborBank(GaborBankParams params) : params_(params) { params_.validate(); }

GaborEnergy GaborBank::energy(const cv::Mat& gray, bool withScaleEnergy) const {
  GaborEnergy out;
  energy(gray, out, withScaleEnergy);
  return out;
}

void GaborBank::energy(const cv::Mat& gray, GaborEnergy& out, bool withScaleEnergy) const {
  const Plan plan = makePlan(params_);
  const cv::Mat& pad = padGray(gray, plan.r, "gabor.input");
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
  const Plan plan = makePlan(params_);
  const cv::Mat& pad = padGray(gray, plan.r, "gabor.input");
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

cv::Mat textureGray(const MultispectralImage& image) {
  if (image.empty()) throw Error("image", "image is empty");
  cv::Mat sum = cv::Mat::zeros(image.size(), CV_32F);
  int n = 0;
  for (Band b : {Band::Red, Band::Green, Band::Blue}) {
    if (!image.has(b)) continue;
    sum += image.normalised(b);
    ++n;
  }
  if (n == 0) {
    if (!image.has(Band::Nir)) throw Error("image", "no band present for the texture grey image");
    return image.normalised(Band::Nir);
  }
  return sum / static_cast<double>(n);
}

cv::Mat textureGray(const MultispectralImage& image, Band band) {
  if (image.empty()) throw Error("image", "image is empty");
  return image.normalised(band);
}

// ---- regions -----------------------------------------------------------------------------------
int textureLevels(cv::Size size) {
  if (size.width <= 0 || size.height <= 0) throw Error("regions", "image size must be positive");
  return std::max(0, static_cast<int>(std::lround(std::log2(size.width / 640.0))));
}

Segmentation reduceRegions(const Segmentation& regions, int levels) {
  if (levels < 0 || levels > 8)
    throw Error("regions.levels", "must be in 0..8, got " + std::to_string(levels));
  if (regions.labels.type() != CV_32SC1 || regions.labels.empty())
    throw Error("regions", "labels must be a non-empty CV_32SC1 image");
  Segmentation out;
  out.count = regions.count;
  out.mean = regions.mean;
  if (levels == 0) {
    out.labels = regions.labels.clone();
    out.size = regions.size;
    out.bbox = regions.bbox;
    return out;
  }
  cv::Size reduced = regions.labels.size();
  for (int l = 0; l < levels; ++l) reduced = cv::Size((reduced.width + 1) / 2, (reduced.height + 1) / 2);
  out.labels.create(reduced, CV_32SC1);
  const auto count = static_cast<std::size_t>(std::max(regions.count, 0));
  out.size.assign(count, 0);
  std::vector<int> x0(count, reduced.width), y0(count, reduced.height), x1(count, -1), y1(count, -1);
  for (int y = 0; y < reduced.height; ++y) {
    const int* src = regions.labels.ptr<int>(std::min(y << levels, regions.labels.rows - 1));
    int* dst = out.labels.ptr<int>(y);
    for (int x = 0; x < reduced.width; ++x) {
      const int id = src[std::min(x << levels, regions.labels.cols - 1)];
      dst[x] = id;
      if (id < 0) continue;
      if (static_cast<std::size_t>(id) >= count)
        throw Error("regions", "label " + std::to_string(id) + " outside [-1, count)");
      const auto r = static_cast<std::size_t>(id);
      ++out.size[r];
      x0[r] = std::min(x0[r], x);
      x1[r] = std::max(x1[r], x);
      y0[r] = std::min(y0[r], y);
      y1[r] = std::max(y1[r], y);
    }
  }
  out.bbox.assign(count, cv::Rect());
  for (std::size_t r = 0; r < count; ++r)
    if (out.size[r] > 0) out.bbox[r] = cv::Rect(x0[r], y0[r], x1[r] - x0[r] + 1, y1[r] - y0[r] + 1);
  return out;
}

Segmentation blockSegmentation(cv::Size size, int cell) {
  if (size.width <= 0 || size.height <= 0) throw Error("regions", "image size must be positive");
  if (cell < 1) throw Error("regions.cell", "must be >= 1, got " + std::to_string(cell));
  const int bx = (size.width + cell - 1) / cell, by = (size.height + cell - 1) / cell;
  Segmentation seg;
  seg.labels.create(size, CV_32SC1);
  seg.count = bx * by;
  for (int y = 0; y < size.height; ++y) {
    int* l = seg.labels.ptr<int>(y);
    for (int x = 0; x < size.width; ++x) l[x] = (y / cell) * bx + x / cell;
  }
  for (int j = 0; j < by; ++j) {
    for (int i = 0; i < bx; ++i) {
      const cv::Rect r(i * cell, j * cell, std::min(cell, size.width - i * cell),
                       std::min(cell, size.height - j * cell));
      seg.bbox.push_back(r);
      seg.size.push_back(r.area());
      seg.mean.emplace_back(0.f, 0.f, 0.f, 0.f);
    }
  }
  return seg;
}

void checkRegions(const Segmentation& regions, cv::Size size) {
  if (regions.labels.type() != CV_32SC1)
    throw Error("regions", "labels must be CV_32SC1");
  if (regions.labels.size() != size)
    throw Error("regions", "label size " + std::to_string(regions.labels.cols) + "x" +
                               std::to_string(regions.labels.rows) + " differs from image size " +
                               std::to_string(size.width) + "x" + std::to_string(size.height));
  if (regions.count < 0) throw Error("regions", "negative region count");
}

namespace {

// Per-region sums of E in double, raster order (deterministic). Also checks label ranges. Runs of
// equal labels along a row are summed in float first (at most one row long), then flushed.
void regionEnergySums(const cv::Mat& energy, const Segmentation& regions, int N,
                      std::vector<double>& sums, std::vector<std::int64_t>& counts) {
  const int count = regions.count;
  sums.assign(static_cast<std::size_t>(count) * N, 0.0);
  counts.assign(static_cast<std::size_t>(count), 0);
  std::vector<float> run(static_cast<std::size_t>(N));
  for (int y = 0; y < energy.rows; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const float* e = energy.ptr<float>(y);
    int x = 0;
    while (x < energy.cols) {
      const int id = l[x];
      if (id < -1) throw Error("regions", "label " + std::to_string(id) + " is below -1");
      if (id >= count)
        throw Error("regions", "label " + std::to_string(id) + " is not below the region count " +
                                   std::to_string(count));
      int end = x + 1;
      while (end < energy.cols && l[end] == id) ++end;
      if (id >= 0) {
        std::fill(run.begin(), run.end(), 0.f);
        for (int i = x; i < end; ++i) {
          const float* v = e + static_cast<std::ptrdiff_t>(i) * N;
          for (int o = 0; o < N; ++o) run[static_cast<std::size_t>(o)] += v[o];
        }
        double* s = sums.data() + static_cast<std::size_t>(id) * N;
        for (int o = 0; o < N; ++o) s[o] += run[static_cast<std::size_t>(o)];
        counts[static_cast<std::size_t>(id)] += end - x;
      }
      x = end;
    }
  }
}

// Eq. 6.14 with d = (ξ - θ) mod N: substituting j = θ + i, the sum runs over
// (E_j - E_{j+d})² for all j (indices mod N), so no per-element modulo is needed.
inline float turbulenceShift(const float* e, int n, int d) {
  float sum = 0.f;
  for (int j = 0; j < n - d; ++j) {
    const float t = e[j] - e[j + d];
    sum += t * t;
  }
  for (int j = n - d; j < n; ++j) {
    const float t = e[j] - e[j + d - n];
    sum += t * t;
  }
  return std::sqrt(sum / static_cast<float>(n));
}

int argmaxD(const double* v, int n) {
  int arg = 0;
  for (int i = 1; i < n; ++i)
    if (v[i] > v[arg]) arg = i;
  return arg;
}

void regionMeans(const std::vector<double>& sums, const std::vector<std::int64_t>& counts, int N,
                 std::vector<float>& means, std::vector<int>& orientation) {
  const std::size_t count = counts.size();
  means.assign(count * static_cast<std::size_t>(N), 0.f);
  orientation.assign(count, 0);
  for (std::size_t r = 0; r < count; ++r) {
    if (counts[r] == 0) continue;
    orientation[r] = argmaxD(sums.data() + r * static_cast<std::size_t>(N), N);
    for (int o = 0; o < N; ++o)
      means[r * static_cast<std::size_t>(N) + static_cast<std::size_t>(o)] =
          static_cast<float>(sums[r * static_cast<std::size_t>(N) + static_cast<std::size_t>(o)] /
                             static_cast<double>(counts[r]));
  }
}

// Written where a pixel has no superpixel (label < 0): no texture value is defined there.
constexpr float kNoTexture = std::numeric_limits<float>::quiet_NaN();

}  // namespace

double turbulenceDistance(const float* e, int n, int theta, int xi) {
  if (n < 1 || theta < 0 || theta >= n || xi < 0 || xi >= n)
    throw Error("turbulenceDistance", "orientation index out of range");
  return turbulenceShift(e, n, (xi - theta + n) % n);
}

UnstructuredTextureEstimator::UnstructuredTextureEstimator(UnstructuredTextureParams params)
    : params_(params), bank_((params.validate(), params.bank)) {}

UnstructuredTexture UnstructuredTextureEstimator::compute(const cv::Mat& gray,
                                                          const Segmentation& regions) const {
  UnstructuredTexture out;
  compute(gray, regions, out);
  return out;
}

void UnstructuredTextureEstimator::compute(const cv::Mat& gray, const Segmentation& regions,
                                           UnstructuredTexture& out) const {
  checkRegions(regions, gray.size());
  bank_.energy(gray, out.gabor);
  regionPart(out, regions);
}

UnstructuredTexture UnstructuredTextureEstimator::fromEnergy(GaborEnergy gabor,
                                                             const Segmentation& regions) const {
  UnstructuredTexture out;
  out.gabor = std::move(gabor);
  regionPart(out, regions);
  return out;
}

void UnstructuredTextureEstimator::regionPart(UnstructuredTexture& out,
                                              const Segmentation& regions) const {
  const int N = params_.bank.orientations;
  const GaborEnergy& gabor = out.gabor;
  if (gabor.energy.channels() != N)
    throw Error("texture.energy", "expected " + std::to_string(N) + " orientations, found " +
                                      std::to_string(gabor.energy.channels()));
  checkRegions(regions, gabor.energy.size());
  std::vector<double> sums;
  std::vector<std::int64_t> counts;
  regionEnergySums(gabor.energy, regions, N, sums, counts);
  regionMeans(sums, counts, N, out.regionMeanEnergy, out.regionOrientation);

  const int w = gabor.energy.cols, h = gabor.energy.rows;
  out.turbulence.create(h, w, CV_32FC1);
  forStrips(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const int* l = regions.labels.ptr<int>(y);
      const float* e = gabor.energy.ptr<float>(y);
      const unsigned char* th = gabor.dominant.ptr<unsigned char>(y);
      float* td = out.turbulence.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        if (l[x] < 0) {
          td[x] = kNoTexture;
          continue;
        }
        const int xi = out.regionOrientation[static_cast<std::size_t>(l[x])];
        const int d = xi - th[x];  // (ξ - θ) mod N without a division
        td[x] = d == 0 ? 0.f
                       : turbulenceShift(e + static_cast<std::ptrdiff_t>(x) * N, N,
                                         d < 0 ? d + N : d);
      }
    }
  });
  std::vector<std::int64_t> turbulent(counts.size(), 0);
  const float t0 = static_cast<float>(params_.t0);
  for (int y = 0; y < h; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const float* td = out.turbulence.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      if (l[x] >= 0 && td[x] >= t0) ++turbulent[static_cast<std::size_t>(l[x])];
  }
  out.confidence.assign(counts.size(), 0.f);
  for (std::size_t r = 0; r < counts.size(); ++r)
    if (counts[r] > 0)
      out.confidence[r] =
          static_cast<float>(static_cast<double>(turbulent[r]) / static_cast<double>(counts[r]));
  out.confidenceMap.create(h, w, CV_32FC1);
  forStrips(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const int* l = regions.labels.ptr<int>(y);
      float* c = out.confidenceMap.ptr<float>(y);
      for (int x = 0; x < w; ++x)
        c[x] = l[x] < 0 ? kNoTexture : out.confidence[static_cast<std::size_t>(l[x])];
    }
  });
}

UnstructuredPercentageEstimator::UnstructuredPercentageEstimator(
    UnstructuredPercentageParams params)
    : params_(params), bank_((params.validate(), params.bank)) {}

UnstructuredPercentage UnstructuredPercentageEstimator::compute(const cv::Mat& gray,
                                                                const Segmentation& regions) const {
  checkRegions(regions, gray.size());
  const int N = params_.bank.orientations;
  UnstructuredPercentage out;
  out.gabor = bank_.energy(gray);
  std::vector<double> sums;
  std::vector<std::int64_t> counts;
  regionEnergySums(out.gabor.energy, regions, N, sums, counts);
  std::vector<float> means;
  regionMeans(sums, counts, N, means, out.regionOrientation);
  const std::size_t count = counts.size();
  out.smooth.assign(count, 0);
  for (std::size_t r = 0; r < count; ++r) {
    const float* m = means.data() + r * static_cast<std::size_t>(N);
    out.smooth[r] = counts[r] == 0 || *std::max_element(m, m + N) <
                                          static_cast<float>(params_.minMeanEnergy);
  }
  const int w = gray.cols, h = gray.rows;
  out.unstructured.create(h, w, CV_8UC1);
  std::vector<std::int64_t> counter(count, 0);
  std::vector<double> intensitySum(count, 0.0);
  for (int y = 0; y < h; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const unsigned char* th = out.gabor.dominant.ptr<unsigned char>(y);
    const float* in = out.gabor.intensity.ptr<float>(y);
    unsigned char* u = out.unstructured.ptr<unsigned char>(y);
    for (int x = 0; x < w; ++x) {
      u[x] = 0;
      if (l[x] < 0) continue;
      const auto r = static_cast<std::size_t>(l[x]);
      intensitySum[r] += in[x];
      if (out.smooth[r] || th[x] == out.regionOrientation[r]) continue;
      u[x] = 255;
      ++counter[r];
    }
  }
  out.percentage.assign(count, 0.f);
  out.regionTexture.assign(count, 0.f);
  for (std::size_t r = 0; r < count; ++r) {
    if (counts[r] == 0) continue;
    const double n = static_cast<double>(counts[r]);
    out.percentage[r] = static_cast<float>(static_cast<double>(counter[r]) / n);
    out.regionTexture[r] = static_cast<float>(out.percentage[r] * intensitySum[r] / n);
  }
  out.uTexf.create(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const float* in = out.gabor.intensity.ptr<float>(y);
    float* t = out.uTexf.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      t[x] = l[x] < 0 ? kNoTexture : in[x] * out.percentage[static_cast<std::size_t>(l[x])];
  }
  return out;
}

// ---- HWoGF -------------------------------------------------------------------------------------
std::vector<float> hwogfFromScaleEnergy(const cv::Mat& scaleEnergy, const Segmentation& regions) {
  if (scaleEnergy.empty() || scaleEnergy.depth() != CV_32F)
    throw Error("hwogf.scaleEnergy", "expected a non-empty CV_32F multi-channel image");
  checkRegions(regions, scaleEnergy.size());
  const int S = scaleEnergy.channels(), w = scaleEnergy.cols, h = scaleEnergy.rows;
  const std::size_t count = static_cast<std::size_t>(regions.count);
  std::vector<double> acc(count * 2 * static_cast<std::size_t>(S), 0.0);
  std::vector<std::int64_t> n(count, 0);
  for (int y = 0; y < h; ++y) {
    const int* l = regions.labels.ptr<int>(y);
    const float* r0 = scaleEnergy.ptr<float>(y);
    const float* r1 = scaleEnergy.ptr<float>(std::min(y + 1, h - 1));
    for (int x = 0; x < w; ++x) {
      const int id = l[x];
      if (id < 0) continue;
      if (id >= regions.count) throw Error("regions", "label not below the region count");
      const int x1 = std::min(x + 1, w - 1);
      double* a = acc.data() + static_cast<std::size_t>(id) * 2 * static_cast<std::size_t>(S);
      for (int k = 0; k < S; ++k) {
        const double p = r0[x * S + k], q = r0[x1 * S + k], r = r1[x * S + k], s = r1[x1 * S + k];
        const double ll = (p + q + r + s) / 2, lh = (p + q - r - s) / 2, hl = (p - q + r - s) / 2,
                     hh = (p - q - r + s) / 2;
        a[2 * k] += ll;
        a[2 * k + 1] += std::sqrt(lh * lh + hl * hl + hh * hh);
      }
      ++n[static_cast<std::size_t>(id)];
    }
  }
  std::vector<float> out(acc.size(), 0.f);
  for (std::size_t r = 0; r < count; ++r) {
    if (n[r] == 0) continue;
    double z = 0.0;
    for (int k = 0; k < S; ++k) z += acc[r * 2 * S + 2 * k];
    if (!(z > 0.0)) continue;
    for (int i = 0; i < 2 * S; ++i)
      out[r * 2 * S + static_cast<std::size_t>(i)] =
          static_cast<float>(acc[r * 2 * S + static_cast<std::size_t>(i)] / z);
  }
  return out;
}

std::vector<float> hwogf(const cv::Mat& gray, const Segmentation& regions,
                         const HwogfParams& params) {
  params.validate();
  checkRegions(regions, gray.size());
  const GaborBank bank(params.bank);
  return hwogfFromScaleEnergy(bank.energy(gray, true).scaleEnergy, regions);
}

}  // namespace sylva::features
