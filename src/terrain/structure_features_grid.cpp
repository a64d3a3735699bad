// Organised-grid mode of the structure features (neighbourhood = Grid). Contract:
// include/sylva/terrain/structure_features.hpp. The dissertation's features live on the depth
// image (§8.2.2, Fig. 8.4), so every neighbourhood here is a window of range-image pixels:
//
// - Window eigen-features, all scales in one pass: per scale, column sums over the window's rings
//   of the ten moments (n, Σd, Σdd^T of offsets from the cloud centroid, in double), updated ring
//   by ring (add the entering ring, subtract the leaving one), and per ring a window sliding along
//   the columns (azimuth wrap). So a point costs O(scales) whatever the window size. Every stage
//   writes its columns straight into the feature matrix (few temporaries: fresh memory is costly).
// - Conditional statistics: the window's pixels in the point's segment, scanned directly (sums
//   of offsets from the query point) — the set depends on the query.
// - Eigen-solve: closed-form eigenvalues of the 3x3 covariance (trigonometric solution) and the
//   z components of e0 and e2 from cross products of the rows of (C - lambda I); only what the
//   features need (no full eigenvector matrix). Each point is computed by one fixed sequence of
//   operations: results are identical for any thread count.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "structure_features_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/features/geometry_region.hpp"

namespace sylva::terrain {

const char* toString(StructureNeighbourhood n) noexcept {
  return n == StructureNeighbourhood::Grid ? "grid" : "radius";
}

StructureNeighbourhood parseStructureNeighbourhood(const std::string& text) {
  if (text == "radius") return StructureNeighbourhood::Radius;
  if (text == "grid") return StructureNeighbourhood::Grid;
  throw Error("features.neighbourhood", "expected radius or grid, got '" + text + "'");
}

namespace detail {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
using Clock = std::chrono::steady_clock;


std::string windowTag(const GridWindowSize& w) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "w%dx%d", 2 * w.halfRows + 1, 2 * w.halfCols + 1);
  return buf;
}

// Ten moments of offsets: n, Sx, Sy, Sz, Sxx, Sxy, Sxz, Syy, Syz, Szz.
constexpr int kM = 10;

struct Eigen5 {
  float lin, plan, scat, vert, dirz;
};
constexpr Eigen5 kNaN5{kNaN, kNaN, kNaN, kNaN, kNaN};

// |z| of the unit eigenvector of symmetric A for eigenvalue l: the largest cross product of two
// rows of (A - l I). Returns NaN when every cross product vanishes (l is a repeated eigenvalue,
// its direction is not defined).
inline double eigenvectorAbsZ(double a00, double a01, double a02, double a11, double a12, double a22, double l) {
  const double r0[3] = {a00 - l, a01, a02}, r1[3] = {a01, a11 - l, a12}, r2[3] = {a02, a12, a22 - l};
  const auto cross = [](const double* u, const double* v, double* w) {
    w[0] = u[1] * v[2] - u[2] * v[1];
    w[1] = u[2] * v[0] - u[0] * v[2];
    w[2] = u[0] * v[1] - u[1] * v[0];
  };
  double c[3][3];
  cross(r0, r1, c[0]);
  cross(r0, r2, c[1]);
  cross(r1, r2, c[2]);
  int best = 0;
  double bestN = -1;
  for (int k = 0; k < 3; ++k) {
    const double n2 = c[k][0] * c[k][0] + c[k][1] * c[k][1] + c[k][2] * c[k][2];
    if (n2 > bestN) {
      bestN = n2;
      best = k;
    }
  }
  const double scale = std::max({std::fabs(a00), std::fabs(a11), std::fabs(a22), std::fabs(a01), std::fabs(a02),
                                 std::fabs(a12)});
  if (!(bestN > 1e-24 * scale * scale * scale * scale)) return std::numeric_limits<double>::quiet_NaN();
  return std::fabs(c[best][2]) / std::sqrt(bestN);
}

// Features (linearity, planarity, scattering, 1 - |e2.z|, |e0.z|) of the moments m about any
// reference; NaN below 3 points or for lambda0 == 0 (features/geometry.hpp conventions,
// lambda0 >= lambda1 >= lambda2 raw).
Eigen5 featuresOfMoments(const double* m) {
  const double n = m[0];
  if (n < 3) return kNaN5;
  const double inv = 1.0 / n;
  const double mx = m[1] * inv, my = m[2] * inv, mz = m[3] * inv;
  const double a00 = m[4] * inv - mx * mx, a01 = m[5] * inv - mx * my, a02 = m[6] * inv - mx * mz;
  const double a11 = m[7] * inv - my * my, a12 = m[8] * inv - my * mz, a22 = m[9] * inv - mz * mz;
  const double q = (a00 + a11 + a22) / 3.0;
  const double p1 = a01 * a01 + a02 * a02 + a12 * a12;
  const double d0 = a00 - q, d1 = a11 - q, d2 = a22 - q;
  const double p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1;
  double l0, l1, l2;
  if (!(p2 > 0)) {
    l0 = l1 = l2 = q;
  } else {
    const double p = std::sqrt(p2 / 6.0), ip = 1.0 / p;
    const double b00 = d0 * ip, b11 = d1 * ip, b22 = d2 * ip, b01 = a01 * ip, b02 = a02 * ip, b12 = a12 * ip;
    const double det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
    const double r = std::clamp(det / 2.0, -1.0, 1.0);
    const double phi = std::acos(r) / 3.0;
    l0 = q + 2.0 * p * std::cos(phi);
    l2 = q + 2.0 * p * std::cos(phi + 2.0943951023931957);  // + 2 pi / 3
    l1 = 3.0 * q - l0 - l2;
  }
  l0 = std::max(l0, 0.0);
  l1 = std::clamp(l1, 0.0, l0);
  l2 = std::clamp(l2, 0.0, l1);
  if (!(l0 > 0)) return kNaN5;
  const double il0 = 1.0 / l0;
  Eigen5 f;
  f.lin = static_cast<float>((l0 - l1) * il0);
  f.plan = static_cast<float>((l1 - l2) * il0);
  f.scat = static_cast<float>(l2 * il0);
  f.vert = static_cast<float>(1.0 - eigenvectorAbsZ(a00, a01, a02, a11, a12, a22, l2));
  f.dirz = static_cast<float>(eigenvectorAbsZ(a00, a01, a02, a11, a12, a22, l0));
  return f;
}

// Column c wrapped into [0, cols) for c in (-cols, 2 cols) — windows are at most the scan wide
// (checked), so no division is needed in the inner loops.
inline int wrapColumn(int c, int cols) { return c < 0 ? c + cols : (c >= cols ? c - cols : c); }

inline void addPoint(double* m, double dx, double dy, double dz, double sign) {
  m[0] += sign;
  m[1] += sign * dx;
  m[2] += sign * dy;
  m[3] += sign * dz;
  m[4] += sign * dx * dx;
  m[5] += sign * dx * dy;
  m[6] += sign * dx * dz;
  m[7] += sign * dy * dy;
  m[8] += sign * dy * dz;
  m[9] += sign * dz * dz;
}

inline void storeEigen5(float* row, const Eigen5& f) {
  row[0] = f.lin;
  row[1] = f.plan;
  row[2] = f.scat;
  row[3] = f.vert;
  row[4] = f.dirz;
}

// All window scales in one pass (file comment), written into `matrix` columns 6 s .. 6 s + 5 of
// every usable pixel's row. Rings are processed in fixed chunks of kChunk: the first ring of a
// chunk sums its window's rings afresh, the next ones add the entering ring and subtract the
// leaving one, so every value depends on the chunk layout only, never on the thread count.
void windowFeatures(const PointCloud& c, const std::vector<std::uint8_t>& usable,
                    const std::vector<GridWindowSize>& windows, cv::Mat& matrix) {
  constexpr int kChunk = 8;
  const int rows = c.grid.rows, cols = c.grid.cols;
  const std::size_t cells = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  double ref[3] = {0, 0, 0}, cnt = 0;
  for (std::size_t i = 0; i < cells; ++i)
    if (usable[i]) {
      ref[0] += c.x[i];
      ref[1] += c.y[i];
      ref[2] += c.z[i];
      cnt += 1;
    }
  if (cnt > 0)
    for (double& v : ref) v /= cnt;
  const int chunks = (rows + kChunk - 1) / kChunk;
  tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 1), [&](const auto& range) {
    std::vector<double> colSum(windows.size() * static_cast<std::size_t>(cols) * kM);
    const auto addRing = [&](double* sums, int ring, double sign) {
      const std::size_t base = static_cast<std::size_t>(ring) * cols;
      for (int col = 0; col < cols; ++col)
        if (usable[base + col])
          addPoint(sums + static_cast<std::size_t>(col) * kM, c.x[base + col] - ref[0], c.y[base + col] - ref[1],
                   c.z[base + col] - ref[2], sign);
    };
    for (int chunk = range.begin(); chunk != range.end(); ++chunk) {
      const int rBegin = chunk * kChunk, rEnd = std::min(rows, rBegin + kChunk);
      for (int r = rBegin; r < rEnd; ++r) {
        for (std::size_t s = 0; s < windows.size(); ++s) {
          const GridWindowSize& w = windows[s];
          double* sums = &colSum[s * static_cast<std::size_t>(cols) * kM];
          const int r0 = std::max(0, r - w.halfRows), r1 = std::min(rows - 1, r + w.halfRows);
          if (r == rBegin) {
            std::fill(sums, sums + static_cast<std::size_t>(cols) * kM, 0.0);
            for (int rr = r0; rr <= r1; ++rr) addRing(sums, rr, 1.0);
          } else {
            if (r + w.halfRows <= rows - 1) addRing(sums, r1, 1.0);
            if (r - w.halfRows - 1 >= 0) addRing(sums, r - w.halfRows - 1, -1.0);
          }
          double win[kM] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
          for (int d = -w.halfCols; d <= w.halfCols; ++d) {
            const double* cs = sums + static_cast<std::size_t>(wrapColumn(d, cols)) * kM;
            for (int k = 0; k < kM; ++k) win[k] += cs[k];
          }
          const std::size_t base = static_cast<std::size_t>(r) * cols;
          for (int col = 0; col < cols; ++col) {
            if (col > 0) {
              const double* in = sums + static_cast<std::size_t>(wrapColumn(col + w.halfCols, cols)) * kM;
              const double* outc = sums + static_cast<std::size_t>(wrapColumn(col - 1 - w.halfCols, cols)) * kM;
              for (int k = 0; k < kM; ++k) win[k] += in[k] - outc[k];
            }
            const std::size_t i = base + static_cast<std::size_t>(col);
            if (!usable[i]) continue;
            // Counts are exact small integers in double; round so drift cannot bite the < 3 test.
            double m[kM];
            std::copy(win, win + kM, m);
            m[0] = std::round(m[0]);
            float* row = matrix.ptr<float>(static_cast<int>(i)) + 6 * s;
            storeEigen5(row, featuresOfMoments(m));
            row[5] = std::log10(static_cast<float>(std::max(1.0, m[0])));
          }
        }
      }
    }
  });
}

// Same-segment window statistics (Fig. 8.4), sums of offsets from the query point, written into
// `matrix` columns col0 .. col0 + 4 (NaN for points outside every segment).
void conditionalFeatures(const PointCloud& c, const std::vector<std::uint8_t>& usable,
                         const std::vector<std::int32_t>& seg, const GridWindowSize& w, cv::Mat& matrix, int col0) {
  const int rows = c.grid.rows, cols = c.grid.cols;
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 1), [&](const auto& range) {
    for (int r = range.begin(); r != range.end(); ++r) {
      const int r0 = std::max(0, r - w.halfRows), r1 = std::min(rows - 1, r + w.halfRows);
      for (int col = 0; col < cols; ++col) {
        const std::size_t i = static_cast<std::size_t>(r) * cols + col;
        if (!usable[i]) continue;
        float* row = matrix.ptr<float>(static_cast<int>(i)) + col0;
        const std::int32_t s = seg[i];
        if (s < 0) {
          storeEigen5(row, kNaN5);
          continue;
        }
        const float qx = c.x[i], qy = c.y[i], qz = c.z[i];
        double m[kM] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
        const int c0 = wrapColumn(col - w.halfCols, cols);
        for (int rr = r0; rr <= r1; ++rr) {
          const std::size_t rowBase = static_cast<std::size_t>(rr) * cols;
          const std::int32_t* segRow = seg.data() + rowBase;
          int cc = c0;
          for (int d = -w.halfCols; d <= w.halfCols; ++d, cc = cc + 1 == cols ? 0 : cc + 1) {
            if (segRow[cc] != s) continue;  // unusable pixels have segment -1
            const std::size_t j = rowBase + static_cast<std::size_t>(cc);
            addPoint(m, c.x[j] - qx, c.y[j] - qy, c.z[j] - qz, 1.0);
          }
        }
        storeEigen5(row, featuresOfMoments(m));
      }
    }
  });
}

}  // namespace

std::vector<std::string> gridStructureFeatureNames(const StructureFeatureParams& p) {
  std::vector<std::string> names;
  for (const auto& w : p.windows) {
    const std::string t = windowTag(w);
    for (const char* base : {"lin_", "plan_", "scat_", "vert_", "dirz_", "logn_"}) names.push_back(base + t);
  }
  for (const char* n : {"cond_lin", "cond_plan", "cond_scat", "cond_vert", "cond_dirz", "seg_lin", "seg_plan",
                        "seg_scat", "seg_vert", "seg_dirz", "seg_logsize", "seg_zext", "seg_ext", "seg_height",
                        "height", "col_below", "col_above", "col_ext", "range"})
    names.emplace_back(n);
  if (p.ndvier) {
    names.emplace_back("ndvier");
    names.emplace_back("seg_ndvier");
  }
  return names;
}

StructureFeatures computeGridStructureFeatures(const PointCloud& cloud, const StructureFeatureParams& p) {
  if (!cloud.grid.organised())
    throw Error("features.neighbourhood", "grid features need an organised scan (range-image grid); this cloud has none");
  for (const auto& w : p.windows)
    if (2 * w.halfCols + 1 > cloud.grid.cols)
      throw Error("features.windows", "a window wider than the scan (" + std::to_string(cloud.grid.cols) + " columns)");
  if (2 * p.conditionalWindow.halfCols + 1 > cloud.grid.cols)
    throw Error("features.conditionalWindow", "a window wider than the scan");
  StructureFeatures out;
  out.names = gridStructureFeatureNames(p);
  const std::size_t n = cloud.size();
  const int dims = static_cast<int>(out.names.size());

  auto t0 = Clock::now();
  out.usable = usablePoints(cloud);
  // The helpers read validity from the cloud: a view with valid = usable (no return cells off).
  PointCloud work;
  work.x = cloud.x;
  work.y = cloud.y;
  work.z = cloud.z;
  work.grid = cloud.grid;
  work.valid = out.usable;
  // Every stage writes its columns straight into the matrix (no per-stage arrays).
  out.matrix.create(static_cast<int>(n), dims, CV_32F);
  for (const char* stage : kStructureStages) out.times.declare(stage);
  out.times.record("prepare", millisecondsSince(t0));

  t0 = Clock::now();
  windowFeatures(work, out.usable, p.windows, out.matrix);
  out.times.record("eigen_multiscale", millisecondsSince(t0));

  t0 = Clock::now();
  int segCount = 0;
  const std::vector<std::int32_t> seg = segmentOrganised(work, p.segmentation, segCount);
  out.times.record("segmentation", millisecondsSince(t0));

  const int condCol = 6 * static_cast<int>(p.windows.size());
  t0 = Clock::now();
  conditionalFeatures(work, out.usable, seg, p.conditionalWindow, out.matrix, condCol);
  out.times.record("conditional", millisecondsSince(t0));

  t0 = Clock::now();
  const std::vector<float> height = heightAboveGround(work, out.usable, p.groundCell, p.groundWindow);
  const ColumnFeatures column = columnFeatures(work, out.usable, height, 0.5f, 0.25f);
  out.times.record("ground", millisecondsSince(t0));

  t0 = Clock::now();
  const std::vector<SegmentStats> stats = segmentStatistics(work, seg, segCount, height);
  out.times.record("segment_stats", millisecondsSince(t0));

  features::NdvierResult nd;
  if (p.ndvier) {
    t0 = Clock::now();
    nd = features::computeNdvier(work, seg, segCount);
    out.times.record("ndvier", millisecondsSince(t0));
  }

  t0 = Clock::now();
  out.segment = seg;
  out.segmentCount = segCount;
  const SegmentStats none{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  cv::parallel_for_(cv::Range(0, static_cast<int>(n)), [&](const cv::Range& rg) {
    for (int i = rg.start; i < rg.end; ++i) {
      float* row = out.matrix.ptr<float>(i);
      const auto ui = static_cast<std::size_t>(i);
      if (!out.usable[ui]) {
        std::fill(row, row + dims, kNaN);
        continue;
      }
      int col = condCol + 5;
      const int sid = seg[ui];
      const SegmentStats& st = sid >= 0 ? stats[static_cast<std::size_t>(sid)] : none;
      for (float v : {st.lin, st.plan, st.scat, st.vert, st.dirz, st.logsize, st.zext, st.ext, st.height})
        row[col++] = v;
      row[col++] = height[ui];
      row[col++] = column.below[ui];
      row[col++] = column.above[ui];
      row[col++] = column.extent[ui];
      row[col++] = std::sqrt(cloud.x[ui] * cloud.x[ui] + cloud.y[ui] * cloud.y[ui] + cloud.z[ui] * cloud.z[ui]);
      if (p.ndvier) {
        row[col++] = nd.perPoint[ui];
        row[col++] = sid >= 0 ? nd.perSegmentMean[static_cast<std::size_t>(sid)] : kNaN;
      }
    }
  });
  out.times.add("prepare", millisecondsSince(t0));
  return out;
}

}  // namespace detail
}  // namespace sylva::terrain
