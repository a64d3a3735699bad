// Contract: include/sylva/features/geometric_similarity.hpp.
#include "sylva/features/geometric_similarity.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "sylva/core/error.hpp"

namespace sylva::features {

void GeometricSimilarityParams::validate() const {
  if (reach < 1 || reach > 16) throw Error("gsf.reach", "must be in 1..16, got " + std::to_string(reach));
}

cv::Mat geometricSimilarityWeights(const cv::Mat& grid, const GeometricSimilarityParams& params) {
  params.validate();
  if (grid.type() != CV_32FC3) throw Error("gsf", "grid must be CV_32FC3 (x, y, z)");
  const int rows = grid.rows, cols = grid.cols, reach = params.reach;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  cv::Mat best(rows, cols, CV_32FC1, cv::Scalar(kInf));
  auto valid = [&](int r, int c) {
    return r >= 0 && r < rows && c >= 0 && c < cols && std::isfinite(grid.at<cv::Vec3f>(r, c)[0]);
  };
  std::vector<cv::Vec3d> pts;
  std::vector<cv::Point> cells;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (!valid(r, c)) continue;
      pts.clear();
      cells.clear();
      cv::Vec3d mean(0, 0, 0);
      for (int rr = r - reach; rr <= r + reach; ++rr)
        for (int cc = c - 1; cc <= c + 1; ++cc)
          if (valid(rr, cc)) {
            const cv::Vec3f& p = grid.at<cv::Vec3f>(rr, cc);
            pts.emplace_back(p[0], p[1], p[2]);
            cells.emplace_back(cc, rr);
            mean += pts.back();
          }
      const auto m = static_cast<double>(pts.size());
      if (pts.size() < 4) continue;
      mean *= 1.0 / m;
      double spread2 = 0;
      for (cv::Vec3d& p : pts) {
        p -= mean;  // eq. 9.8
        spread2 += p.dot(p);
      }
      spread2 /= m;
      if (!(spread2 > 0)) continue;
      const cv::Vec3f& cf = grid.at<cv::Vec3f>(r, c);
      const cv::Vec3d centre = cv::Vec3d(cf[0], cf[1], cf[2]) - mean;
      double w = kInf;
      for (int k = -reach; k <= reach; ++k) {
        if (!valid(r - k, c - 1) || !valid(r - k, c + 1)) continue;
        const cv::Vec3f& lf = grid.at<cv::Vec3f>(r - k, c - 1);
        const cv::Vec3f& rf = grid.at<cv::Vec3f>(r - k, c + 1);
        const cv::Vec3d a = cv::Vec3d(lf[0], lf[1], lf[2]) - mean - centre;
        const cv::Vec3d b = cv::Vec3d(rf[0], rf[1], rf[2]) - mean - centre;
        const cv::Vec3d n = a.cross(b);
        const double norm = std::sqrt(n.dot(n));
        if (!(norm > 1e-9 * spread2)) continue;  // collinear: no plane
        double dst = 0;
        for (const cv::Vec3d& p : pts) dst += std::abs(n.dot(p - centre));
        w = std::min(w, dst / norm / (m * std::sqrt(spread2)));
      }
      if (!std::isfinite(w)) continue;
      for (const cv::Point& q : cells) {
        float& b = best.at<float>(q.y, q.x);
        if (w < b) b = static_cast<float>(w);
      }
    }
  best.setTo(std::numeric_limits<float>::quiet_NaN(), best == kInf);
  return best;
}

GeometricSimilarityStats regionGeometricSimilarity(const std::vector<float>& weights,
                                                   const std::vector<std::int32_t>& region, int regionCount) {
  if (weights.size() != region.size())
    throw Error("gsf", std::to_string(weights.size()) + " weights for " + std::to_string(region.size()) + " regions");
  const auto n = static_cast<std::size_t>(std::max(0, regionCount));
  std::vector<double> sum(n, 0.0), sum2(n, 0.0), count(n, 0.0);
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (region[i] < 0 || region[i] >= regionCount || !std::isfinite(weights[i])) continue;
    const auto k = static_cast<std::size_t>(region[i]);
    sum[k] += weights[i];
    sum2[k] += static_cast<double>(weights[i]) * weights[i];
    count[k] += 1;
  }
  GeometricSimilarityStats out;
  out.mean.assign(n, std::numeric_limits<float>::quiet_NaN());
  out.stddev = out.mean;
  for (std::size_t k = 0; k < n; ++k) {
    if (count[k] == 0) continue;
    const double mu = sum[k] / count[k];
    out.mean[k] = static_cast<float>(mu);
    out.stddev[k] = static_cast<float>(std::sqrt(std::max(0.0, sum2[k] / count[k] - mu * mu)));
  }
  return out;
}

}  // namespace sylva::features
