// Fitting-plane depth correction (§2.5.1.3); the contract is in the header.
#include "sylva/depth/plane_fit_corrector.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "sylva/core/error.hpp"
#include "sylva/features/geometry_region.hpp"

namespace sylva::depth {
namespace {

bool isMeasuredDisparity(float d) noexcept { return std::isfinite(d) && d > 0.0f; }

// Pixels of every facet, raster order inside each facet (counting sort of the label image).
struct FacetPixels {
  std::vector<int> offset;  // count + 1
  std::vector<int> pixel;   // raster indices
};

FacetPixels groupFacetPixels(const cv::Mat& labels, int count) {
  FacetPixels g;
  g.offset.assign(static_cast<std::size_t>(count) + 1, 0);
  const int n = labels.rows * labels.cols;
  const auto* lab = labels.ptr<int>();
  for (int i = 0; i < n; ++i) {
    if (lab[i] >= count) throw Error("facets", "label " + std::to_string(lab[i]) + " >= the facet count " + std::to_string(count));
    if (lab[i] >= 0) ++g.offset[static_cast<std::size_t>(lab[i]) + 1];
  }
  std::partial_sum(g.offset.begin(), g.offset.end(), g.offset.begin());
  g.pixel.resize(static_cast<std::size_t>(g.offset.back()));
  std::vector<int> next(g.offset.begin(), g.offset.end() - 1);
  for (int i = 0; i < n; ++i)
    if (lab[i] >= 0) g.pixel[static_cast<std::size_t>(next[static_cast<std::size_t>(lab[i])]++)] = i;
  return g;
}

// 4-adjacency of facets with the shared boundary length (pixel edges).
struct FacetNeighbour {
  int facet = 0;
  int boundary = 0;
};

std::vector<std::vector<FacetNeighbour>> facetAdjacency(const cv::Mat& labels, int count) {
  std::vector<std::uint64_t> pairs;
  pairs.reserve(static_cast<std::size_t>(labels.rows) * 8);
  const auto key = [](int a, int b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
  };
  for (int y = 0; y < labels.rows; ++y) {
    const int* row = labels.ptr<int>(y);
    const int* below = y + 1 < labels.rows ? labels.ptr<int>(y + 1) : nullptr;
    for (int x = 0; x < labels.cols; ++x) {
      const int a = row[x];
      if (a < 0) continue;
      if (x + 1 < labels.cols && row[x + 1] >= 0 && row[x + 1] != a) pairs.push_back(key(a, row[x + 1]));
      if (below && below[x] >= 0 && below[x] != a) pairs.push_back(key(a, below[x]));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<std::vector<FacetNeighbour>> adj(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < pairs.size();) {
    std::size_t j = i;
    while (j < pairs.size() && pairs[j] == pairs[i]) ++j;
    const int a = static_cast<int>(pairs[i] >> 32);
    const int b = static_cast<int>(pairs[i] & 0xffffffffu);
    const int len = static_cast<int>(j - i);
    adj[static_cast<std::size_t>(a)].push_back({b, len});
    adj[static_cast<std::size_t>(b)].push_back({a, len});
    i = j;
  }
  return adj;
}

// Eq. 2.19: sorted values walked outward from the median; a gap larger than the inner value's
// distance to the centre (and than minGap) is a discontinuity, the outer value takes the inner one.
// Returns the number of values changed; `changed` flags them (indices into `d`).
int continuityDenoise(std::vector<float>& d, double minGap, std::vector<std::uint8_t>& changed) {
  const std::size_t m = d.size();
  changed.assign(m, 0);
  if (m < 3) return 0;
  // Measured disparities are positive floats, whose IEEE bits order like the values: one 64-bit
  // key (bits, index) sorts by value then index without an indirect comparator.
  std::vector<std::uint64_t> keys(m);
  for (std::size_t i = 0; i < m; ++i) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &d[i], sizeof bits);
    keys[i] = (static_cast<std::uint64_t>(bits) << 32) | static_cast<std::uint32_t>(i);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<int> order(m);
  for (std::size_t i = 0; i < m; ++i) order[i] = static_cast<int>(keys[i] & 0xffffffffu);
  const std::size_t mid = m / 2;
  const double centre = d[static_cast<std::size_t>(order[mid])];
  int count = 0;
  const auto step = [&](std::size_t inner, std::size_t outer) {
    float& pi = d[static_cast<std::size_t>(order[inner])];
    float& po = d[static_cast<std::size_t>(order[outer])];
    const double gap = std::abs(double(po) - pi);
    if (gap > minGap && (gap >= std::abs(pi - centre) || gap >= std::abs(po - centre))) {
      po = pi;
      changed[static_cast<std::size_t>(order[outer])] = 1;
      ++count;
    }
  };
  for (std::size_t j = mid; j + 1 < m; ++j) step(j, j + 1);
  for (std::size_t j = mid; j > 0; --j) step(j, j - 1);
  return count;
}

// A plane fit of points (u, v, d) with the iterated 3 x mean rule (features::fitPlane), as
// d = a u + b v + c. `defect` receives the defect flags when given.
struct PlaneFit {
  FacetPlane plane;
  double meanDistance = std::numeric_limits<double>::quiet_NaN();
  int points = 0, defects = 0, refits = 0;
};

PlaneFit fitFacetPlane(const std::vector<float>& u, const std::vector<float>& v, const std::vector<float>& d,
                       const PlaneFitParams& p, std::uint8_t* defect) {
  PlaneFit out;
  out.points = static_cast<int>(u.size());
  if (u.size() < static_cast<std::size_t>(p.minPoints)) return out;
  features::PlaneFitParams fp;
  fp.defectFactor = p.defectFactor;
  fp.minDefectDistance = p.minDefectDistance;
  fp.refits = p.maxRefits;
  fp.minPoints = p.minPoints;
  const features::RegionPlaneFit f = features::fitPlane(u.data(), v.data(), d.data(), u.size(), fp, defect);
  if (!f.fitted) return out;
  const Eigen::Vector3d& n = f.normal;
  const Eigen::Vector3d& c = f.centroid;
  out.defects = f.pNoise;
  out.refits = f.refitsDone;
  out.points = f.points - f.pNoise;
  if (out.points < p.minPoints || !(std::abs(n.z()) > 0)) return out;
  const double a = -n.x() / n.z(), b = -n.y() / n.z();
  if (!(std::hypot(a, b) <= p.maxSlope)) return out;
  out.plane = {a, b, c.z() - a * c.x() - b * c.y(), true};
  // Mean distance of the inliers to the final plane (in d, the unit users reason in).
  double s = 0;
  int k = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (defect && defect[i]) continue;
    s += std::abs(double(d[i]) - out.plane.at(u[i], v[i]));
    ++k;
  }
  out.meanDistance = k ? s / k : 0.0;
  return out;
}

// What the fit of one facet keeps for its neighbours and for the pixel pass.
struct FacetWork {
  std::vector<float> u, v, d;         // the facet's measured points (denoised values)
  std::vector<std::uint8_t> dropped;  // per point: 1 = defect of the own fit
  std::vector<std::uint8_t> denoised; // per point: 1 = changed by eq. 2.19
};

void checkDisparityInput(const cv::Size& size, const cv::Mat& disparity) {
  if (disparity.empty()) throw Error("disparity", "empty disparity image");
  if (disparity.type() != CV_32FC1)
    throw Error("disparity", "expected a single-channel float32 disparity image (convert integer encodings first)");
  if (disparity.size() != size)
    throw Error("disparity", "size " + std::to_string(disparity.cols) + "x" + std::to_string(disparity.rows) +
                                 " differs from the image's " + std::to_string(size.width) + "x" +
                                 std::to_string(size.height));
}

}  // namespace

PlaneFitCorrector::PlaneFitCorrector(PlaneFitParams params) : params_(std::move(params)) { params_.validate(); }

PlaneFitResult PlaneFitCorrector::correct(const cv::Mat& image, const cv::Mat& disparity) const {
  if (image.empty()) throw Error("image", "empty image");
  const int depth = image.depth();
  if ((depth != CV_8U && depth != CV_16U && depth != CV_32F) || (image.channels() != 1 && image.channels() != 3))
    throw Error("image", "expected an 8-bit, 16-bit or float image with 1 or 3 channels");
  checkDisparityInput(image.size(), disparity);
  StageTimings seg;
  Segmentation facets;
  {
    ScopedStage t(&seg, "segmentation");
    facets = segmentation::segmentImage(image, params_.segmentationParams());
  }
  PlaneFitResult r = correct(facets, disparity);
  seg.append(r.timings);
  r.timings = std::move(seg);
  return r;
}

PlaneFitResult PlaneFitCorrector::correct(const Segmentation& facets, const cv::Mat& disparity) const {
  const PlaneFitParams& p = params_;
  if (facets.labels.type() != CV_32SC1) throw Error("facets", "facet labels must be CV_32SC1");
  if (facets.count < 0) throw Error("facets", "negative facet count");
  checkDisparityInput(facets.labels.size(), disparity);
  const cv::Mat disp = disparity.isContinuous() ? disparity : disparity.clone();
  const cv::Mat labels = facets.labels.isContinuous() ? facets.labels : facets.labels.clone();
  {
    const auto* dp = disp.ptr<float>();
    const std::size_t n = disp.total();
    if (std::none_of(dp, dp + n, isMeasuredDisparity)) throw Error("disparity", "no valid disparity (every pixel is unknown)");
  }
  PlaneFitResult r;
  r.facets = facets;
  r.facets.labels = labels;
  const int count = facets.count;
  const int cols = disp.cols;
  r.facet.assign(static_cast<std::size_t>(count), FacetResult{});
  const FacetPixels groups = groupFacetPixels(labels, count);
  std::vector<FacetWork> work(static_cast<std::size_t>(count));
  const auto* dp = disp.ptr<float>();

  // Steps 2-4 for every facet: gather, denoise, classify, fit the textured ones.
  {
    ScopedStage t(&r.timings, "denoise_fit");
    cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& range) {
      for (int f = range.start; f < range.end; ++f) {
        FacetWork& w = work[static_cast<std::size_t>(f)];
        FacetResult& fr = r.facet[static_cast<std::size_t>(f)];
        const int begin = groups.offset[static_cast<std::size_t>(f)];
        const int end = groups.offset[static_cast<std::size_t>(f) + 1];
        fr.pixels = end - begin;
        w.u.reserve(static_cast<std::size_t>(fr.pixels));
        w.v.reserve(static_cast<std::size_t>(fr.pixels));
        w.d.reserve(static_cast<std::size_t>(fr.pixels));
        for (int k = begin; k < end; ++k) {
          const int i = groups.pixel[static_cast<std::size_t>(k)];
          if (!isMeasuredDisparity(dp[i])) continue;
          w.u.push_back(static_cast<float>(i % cols));
          w.v.push_back(static_cast<float>(i / cols));
          w.d.push_back(dp[i]);
        }
        fr.validPixels = static_cast<int>(w.d.size());
        if (p.continuityDenoise) continuityDenoise(w.d, p.continuityMinGap, w.denoised);
        else w.denoised.assign(w.d.size(), 0);
        w.dropped.assign(w.d.size(), 0);
        if (fr.pixels == 0 || double(fr.validPixels) <= p.texturedFraction * fr.pixels) {
          fr.kind = FacetKind::Uniform;  // decided below (step 5)
          continue;
        }
        const PlaneFit fit = fitFacetPlane(w.u, w.v, w.d, p, w.dropped.data());
        fr.fitPoints = fit.points;
        fr.defects = fit.defects;
        fr.refits = fit.refits;
        if (fit.plane.valid) {
          fr.kind = FacetKind::Textured;
          fr.plane = fit.plane;
        } else {
          fr.kind = FacetKind::Uniform;  // own fit failed: its neighbours may still give a plane
          std::fill(w.dropped.begin(), w.dropped.end(), std::uint8_t{1});
        }
      }
    });
  }

  // Step 5: uniform facets from their neighbours' points (Property 1).
  {
    ScopedStage t(&r.timings, "uniform");
    const auto adjacency = facetAdjacency(labels, count);
    std::vector<double> centreU(static_cast<std::size_t>(count), 0.0), centreV(static_cast<std::size_t>(count), 0.0);
    for (int f = 0; f < count; ++f) {
      const int begin = groups.offset[static_cast<std::size_t>(f)], end = groups.offset[static_cast<std::size_t>(f) + 1];
      for (int k = begin; k < end; ++k) {
        centreU[static_cast<std::size_t>(f)] += groups.pixel[static_cast<std::size_t>(k)] % cols;
        centreV[static_cast<std::size_t>(f)] += groups.pixel[static_cast<std::size_t>(k)] / cols;
      }
      if (end > begin) {
        centreU[static_cast<std::size_t>(f)] /= end - begin;
        centreV[static_cast<std::size_t>(f)] /= end - begin;
      }
    }
    std::vector<int> pending;
    for (int f = 0; f < count; ++f)
      if (r.facet[static_cast<std::size_t>(f)].kind == FacetKind::Uniform) pending.push_back(f);
    for (int pass = 0; pass < p.uniformPasses && !pending.empty(); ++pass) {
      // Planes decided this pass become visible only in the next one (order-independent result).
      std::vector<FacetResult> decided(pending.size());
      cv::parallel_for_(cv::Range(0, static_cast<int>(pending.size())), [&](const cv::Range& range) {
        std::vector<float> u, v, d;
        std::vector<std::uint8_t> defect;
        for (int k = range.start; k < range.end; ++k) {
          const int f = pending[static_cast<std::size_t>(k)];
          FacetResult fr = r.facet[static_cast<std::size_t>(f)];
          const FacetWork& own = work[static_cast<std::size_t>(f)];
          u.clear();
          v.clear();
          d.clear();
          int best = -1, bestBoundary = -1;
          std::vector<int> planeNeighbours;
          // The neighbours' inliers, every stride-th one so at most uniformMaxPoints enter the fit
          // (a least-squares plane of thousands of points barely moves when thinned evenly).
          std::size_t pooled = 0;
          for (const FacetNeighbour& nb : adjacency[static_cast<std::size_t>(f)])
            if (r.facet[static_cast<std::size_t>(nb.facet)].kind == FacetKind::Textured)
              pooled += static_cast<std::size_t>(r.facet[static_cast<std::size_t>(nb.facet)].fitPoints);
          const std::size_t stride =
              p.uniformMaxPoints > 0 ? std::max<std::size_t>(1, (pooled + p.uniformMaxPoints - 1) / p.uniformMaxPoints) : 1;
          std::size_t taken = 0;
          for (const FacetNeighbour& nb : adjacency[static_cast<std::size_t>(f)]) {
            const FacetResult& nr = r.facet[static_cast<std::size_t>(nb.facet)];
            if (!nr.plane.valid) continue;
            planeNeighbours.push_back(nb.facet);
            if (nb.boundary > bestBoundary || (nb.boundary == bestBoundary && nb.facet < best)) {
              best = nb.facet;
              bestBoundary = nb.boundary;
            }
            if (nr.kind != FacetKind::Textured) continue;
            const FacetWork& nw = work[static_cast<std::size_t>(nb.facet)];
            for (std::size_t i = 0; i < nw.d.size(); ++i) {
              if (nw.dropped[i] || taken++ % stride != 0) continue;
              u.push_back(nw.u[i]);
              v.push_back(nw.v[i]);
              d.push_back(nw.d[i]);
            }
          }
          if (planeNeighbours.empty()) {
            decided[static_cast<std::size_t>(k)] = fr;
            continue;
          }
          defect.assign(u.size(), 0);
          const PlaneFit fit = fitFacetPlane(u, v, d, p, defect.data());
          // The pooled plane stands for the neighbours only when every textured neighbour's own
          // plane agrees with it at the facet's centre: a fit through two surfaces can have a
          // small mean distance (the 3 x mean rule trims both) yet be neither.
          bool agree = fit.plane.valid;
          if (agree) {
            const double cu = centreU[static_cast<std::size_t>(f)], cvv = centreV[static_cast<std::size_t>(f)];
            const double pooled = fit.plane.at(cu, cvv);
            for (int nbFacet : planeNeighbours) {
              const FacetResult& nr = r.facet[static_cast<std::size_t>(nbFacet)];
              if (nr.kind == FacetKind::Textured && std::abs(nr.plane.at(cu, cvv) - pooled) > p.uniformMixTolerance)
                agree = false;
            }
          }
          if (agree) {
            fr.plane = fit.plane;
            fr.fitPoints = fit.points;
            fr.defects = fit.defects;
            fr.refits = fit.refits;
            fr.sourceNeighbour = -1;
          } else {
            // Neighbours on different surfaces: one of their planes, judged by the facet's own
            // measurements when it has enough, else by the longest shared boundary.
            int pick = best;
            if (own.d.size() >= static_cast<std::size_t>(p.minPoints)) {
              double bestErr = std::numeric_limits<double>::infinity();
              std::vector<double> res(own.d.size());
              for (int nbFacet : planeNeighbours) {
                const FacetPlane& pl = r.facet[static_cast<std::size_t>(nbFacet)].plane;
                for (std::size_t i = 0; i < own.d.size(); ++i) res[i] = std::abs(own.d[i] - pl.at(own.u[i], own.v[i]));
                std::nth_element(res.begin(), res.begin() + static_cast<std::ptrdiff_t>(res.size() / 2), res.end());
                const double err = res[res.size() / 2];
                if (err < bestErr) {
                  bestErr = err;
                  pick = nbFacet;
                }
              }
            }
            fr.plane = r.facet[static_cast<std::size_t>(pick)].plane;
            fr.sourceNeighbour = pick;
            fr.fitPoints = 0;
          }
          decided[static_cast<std::size_t>(k)] = fr;
        }
      });
      std::vector<int> still;
      for (std::size_t k = 0; k < pending.size(); ++k) {
        r.facet[static_cast<std::size_t>(pending[k])] = decided[k];
        if (!decided[k].plane.valid) still.push_back(pending[k]);
      }
      if (still.size() == pending.size()) break;
      pending.swap(still);
    }
    for (auto& fr : r.facet)
      if (!fr.plane.valid) fr.kind = FacetKind::Rejected;
  }

  // Eq. 2.14 fill, per facet.
  {
    ScopedStage t(&r.timings, "fill");
    r.disparity.create(disp.size(), CV_32FC1);
    r.pixelStatus.create(disp.size(), CV_8UC1);
    auto* out = r.disparity.ptr<float>();
    auto* status = r.pixelStatus.ptr<std::uint8_t>();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // Pixels in no facet keep their measurement.
    const auto* lab = labels.ptr<int>();
    const std::size_t total = disp.total();
    for (std::size_t i = 0; i < total; ++i)
      if (lab[i] < 0) {
        out[i] = isMeasuredDisparity(dp[i]) ? dp[i] : nan;
        status[i] = isMeasuredDisparity(dp[i]) ? kPixelKept : kPixelUnknown;
      }
    cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& range) {
      for (int f = range.start; f < range.end; ++f) {
        const FacetResult& fr = r.facet[static_cast<std::size_t>(f)];
        const FacetWork& w = work[static_cast<std::size_t>(f)];
        const int begin = groups.offset[static_cast<std::size_t>(f)];
        const int end = groups.offset[static_cast<std::size_t>(f) + 1];
        // Measured pixels of this facet are visited in the same raster order as when gathered.
        std::size_t m = 0;
        for (int k = begin; k < end; ++k) {
          const int i = groups.pixel[static_cast<std::size_t>(k)];
          const bool has = isMeasuredDisparity(dp[i]);
          const std::size_t point = has ? m++ : 0;
          if (!fr.plane.valid) {
            out[i] = has ? dp[i] : nan;
            status[i] = has ? kPixelKept : kPixelUnknown;
            continue;
          }
          const float planeValue = static_cast<float>(std::max(0.0, fr.plane.at(i % cols, i / cols)));
          if (!has) {
            out[i] = planeValue;
            status[i] = kPixelFilled;
          } else if (p.replaceInliers || fr.kind != FacetKind::Textured || w.dropped[point] || w.denoised[point]) {
            // Uniform facets' own few points are untrusted ("we also are not sure if those points
            // are correct"): the neighbours' plane replaces them like defects.
            out[i] = planeValue;
            status[i] = kPixelReplaced;
          } else {
            out[i] = dp[i];
            status[i] = kPixelKept;
          }
        }
      }
    });
  }
  for (const auto& fr : r.facet) {
    r.textured += fr.kind == FacetKind::Textured;
    r.uniform += fr.kind == FacetKind::Uniform;
    r.rejected += fr.kind == FacetKind::Rejected;
  }
  const auto* status = r.pixelStatus.ptr<std::uint8_t>();
  const std::size_t total = r.pixelStatus.total();
  for (std::size_t i = 0; i < total; ++i) {
    r.filledPixels += status[i] == kPixelFilled;
    r.replacedPixels += status[i] == kPixelReplaced;
    r.unknownPixels += status[i] == kPixelUnknown;
  }
  return r;
}

}  // namespace sylva::depth
