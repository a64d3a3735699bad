// The per-query inner loop of the radius features: squared distances to one cell's candidate
// block, ring classification (r[s-1] < d <= r[s]) with a compacted index list per ring, then the
// moment sums of every ring from the candidates' (dx, dy, dz, 1) records. Two versions with the
// same arithmetic on the distances (mul, add; no FMA, so both give the same neighbour sets as the
// contract's float dx*dx + dy*dy + dz*dz): an AVX2 one (8 candidates per step, compaction through
// a 256-entry permutation table, moment sums as 4-double FMAs) used when the CPU supports it, and
// a portable scalar one. The choice is made once per process, never per thread, so results do not
// depend on the thread count.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

#include "geometry_detail.hpp"

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define SYLVA_GEOMETRY_AVX2 1
#endif

namespace sylva::features::detail {
namespace {

inline bool spanReachable(const BlockSpan& s, float qy, float qz, float r2) {
  const float gy = std::max({0.0f, s.ylo - qy, qy - s.yhi});
  const float gz = std::max({0.0f, s.zlo - qz, qz - s.zhi});
  return gy * gy + gz * gz <= r2;
}

// ---- portable --------------------------------------------------------------------------------
void sumRingPortable(const double* rec, const std::uint32_t* list, std::uint32_t count, double* a) {
  double sx = 0, sy = 0, sz = 0, n = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  for (std::uint32_t h = 0; h < count; ++h) {
    const double* r = rec + 4 * static_cast<std::size_t>(list[h]);
    const double x = r[0], y = r[1], z = r[2];
    sx += x;
    sy += y;
    sz += z;
    n += r[3];
    sxx += x * x;
    sxy += x * y;
    sxz += x * z;
    syy += y * y;
    syz += y * z;
    szz += z * z;
  }
  const double v[kAccDoubles] = {sx, sy, sz, n, sxx, sxy, sxz, sx, sxy, syy, syz, sy, sxz, syz, szz, sz};
  for (int k = 0; k < kAccDoubles; ++k) a[k] += v[k];
}

void queryPortable(const BlockView& b, float qx, float qy, float qz, std::int32_t qseg, bool filter,
                   const float* r2, int scales, QueryScratch& scratch, double* acc) {
  std::uint32_t count[16] = {};
  std::uint32_t* lists = scratch.lists.data();
  const std::uint32_t cap = scratch.cap;
  const float r2max = r2[scales - 1];
  for (int k = 0; k < b.spanCount; ++k) {
    const BlockSpan& sp = b.spans[k];
    if (!spanReachable(sp, qy, qz, r2max)) continue;
    for (std::uint32_t j = sp.begin; j < sp.end; ++j) {
      const float dx = b.x[j] - qx, dy = b.y[j] - qy, dz = b.z[j] - qz;
      const float d2 = dx * dx + dy * dy + dz * dz;
      if (!(d2 <= r2max) || (filter && b.seg[j] != qseg)) continue;
      int s = 0;
      while (d2 > r2[s]) ++s;
      lists[static_cast<std::size_t>(s) * cap + count[s]++] = j;
    }
  }
  for (int s = 0; s < scales; ++s)
    sumRingPortable(b.rec, lists + static_cast<std::size_t>(s) * cap, count[s], acc + s * kAccDoubles);
}

#ifdef SYLVA_GEOMETRY_AVX2
// Byte k of entry m = the position of the k-th set bit of m (for left-packing 8 lanes).
struct PackTable {
  std::uint64_t entry[256];
  constexpr PackTable() : entry{} {
    for (int m = 0; m < 256; ++m) {
      std::uint64_t e = 0;
      int k = 0;
      for (int bit = 0; bit < 8; ++bit)
        if (m & (1 << bit)) e |= static_cast<std::uint64_t>(bit) << (8 * k++);
      entry[m] = e;
    }
  }
};
constexpr PackTable kPack{};

#pragma GCC push_options
#pragma GCC target("avx2,fma,popcnt")

void sumRingAvx2(const double* rec, const std::uint32_t* list, std::uint32_t count, double* a) {
  // Two interleaved accumulator sets hide the add latency; combined in a fixed order.
  __m256d s0 = _mm256_setzero_pd(), x0 = s0, y0 = s0, z0 = s0;
  __m256d s1 = s0, x1 = s0, y1 = s0, z1 = s0;
  std::uint32_t h = 0;
  for (; h + 1 < count; h += 2) {
    const double* ra = rec + 4 * static_cast<std::size_t>(list[h]);
    const double* rb = rec + 4 * static_cast<std::size_t>(list[h + 1]);
    const __m256d va = _mm256_loadu_pd(ra), vb = _mm256_loadu_pd(rb);
    s0 = _mm256_add_pd(s0, va);
    x0 = _mm256_fmadd_pd(va, _mm256_broadcast_sd(ra), x0);
    y0 = _mm256_fmadd_pd(va, _mm256_broadcast_sd(ra + 1), y0);
    z0 = _mm256_fmadd_pd(va, _mm256_broadcast_sd(ra + 2), z0);
    s1 = _mm256_add_pd(s1, vb);
    x1 = _mm256_fmadd_pd(vb, _mm256_broadcast_sd(rb), x1);
    y1 = _mm256_fmadd_pd(vb, _mm256_broadcast_sd(rb + 1), y1);
    z1 = _mm256_fmadd_pd(vb, _mm256_broadcast_sd(rb + 2), z1);
  }
  if (h < count) {
    const double* ra = rec + 4 * static_cast<std::size_t>(list[h]);
    const __m256d va = _mm256_loadu_pd(ra);
    s0 = _mm256_add_pd(s0, va);
    x0 = _mm256_fmadd_pd(va, _mm256_broadcast_sd(ra), x0);
    y0 = _mm256_fmadd_pd(va, _mm256_broadcast_sd(ra + 1), y0);
    z0 = _mm256_fmadd_pd(va, _mm256_broadcast_sd(ra + 2), z0);
  }
  _mm256_storeu_pd(a, _mm256_add_pd(_mm256_loadu_pd(a), _mm256_add_pd(s0, s1)));
  _mm256_storeu_pd(a + 4, _mm256_add_pd(_mm256_loadu_pd(a + 4), _mm256_add_pd(x0, x1)));
  _mm256_storeu_pd(a + 8, _mm256_add_pd(_mm256_loadu_pd(a + 8), _mm256_add_pd(y0, y1)));
  _mm256_storeu_pd(a + 12, _mm256_add_pd(_mm256_loadu_pd(a + 12), _mm256_add_pd(z0, z1)));
}

void queryAvx2(const BlockView& b, float qx, float qy, float qz, std::int32_t qseg, bool filter,
               const float* r2, int scales, QueryScratch& scratch, double* acc) {
  std::uint32_t count[16] = {};
  std::uint32_t* lists = scratch.lists.data();
  const std::uint32_t cap = scratch.cap;
  const float r2max = r2[scales - 1];
  __m256 vr2[16];
  for (int s = 0; s < scales; ++s) vr2[s] = _mm256_set1_ps(r2[s]);
  const __m256 vqx = _mm256_set1_ps(qx), vqy = _mm256_set1_ps(qy), vqz = _mm256_set1_ps(qz);
  const __m256i vseg = _mm256_set1_epi32(qseg);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (int k = 0; k < b.spanCount; ++k) {
    const BlockSpan& sp = b.spans[k];
    if (!spanReachable(sp, qy, qz, r2max)) continue;
    for (std::uint32_t j = sp.begin; j < sp.end; j += 8) {
      const __m256 dx = _mm256_sub_ps(_mm256_loadu_ps(b.x + j), vqx);
      const __m256 dy = _mm256_sub_ps(_mm256_loadu_ps(b.y + j), vqy);
      const __m256 dz = _mm256_sub_ps(_mm256_loadu_ps(b.z + j), vqz);
      // (dx*dx + dy*dy) + dz*dz, rounded like the scalar contract (no fused multiply-add).
      const __m256 d2 =
          _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz));
      const std::uint32_t left = sp.end - j;
      unsigned valid = left >= 8 ? 0xFFu : ((1u << left) - 1u);
      if (filter) {
        const __m256i same = _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.seg + j)), vseg);
        valid &= static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(same)));
      }
      unsigned inside = static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(d2, vr2[scales - 1], _CMP_LE_OQ))) & valid;
      if (!inside) continue;
      const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(j)), lane);
      // From the largest sphere inwards: ring s = inside sphere s but not sphere s-1.
      for (int s = scales - 1; s >= 0 && inside; --s) {
        const unsigned smaller =
            s > 0 ? static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(d2, vr2[s - 1], _CMP_LE_OQ))) & inside : 0u;
        const unsigned ring = inside & ~smaller;
        if (ring) {
          const __m256i perm = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(kPack.entry[ring])));
          std::uint32_t* dst = lists + static_cast<std::size_t>(s) * cap + count[s];
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), _mm256_permutevar8x32_epi32(idx, perm));
          count[s] += static_cast<std::uint32_t>(__builtin_popcount(ring));
        }
        inside = smaller;
      }
    }
  }
  for (int s = 0; s < scales; ++s)
    sumRingAvx2(b.rec, lists + static_cast<std::size_t>(s) * cap, count[s], acc + s * kAccDoubles);
}

#pragma GCC pop_options
#endif

}  // namespace

QueryKernel portableQueryKernel() { return &queryPortable; }

QueryKernel queryKernel() {
#ifdef SYLVA_GEOMETRY_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx2) return &queryAvx2;
#endif
  return &queryPortable;
}

}  // namespace sylva::features::detail
