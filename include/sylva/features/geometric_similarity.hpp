// Geometric similarity features (dissertation §9.4.2.1, eq. 9.8-9.11): the local distribution
// weight of every point of an organised scan from sliding-window fitting planes, and the region
// statistics mu_gsf / sigma_gsf of those weights.
//
// Contract
// - Input grid: CV_32FC3 (x, y, z metres), rows = scan lines (or any organised grid of points,
//   e.g. the scan resampled on the camera grid), NaN in x = no point. Any frame; the weights are
//   invariant to rigid motions and to a uniform scale of the points.
// - Window (the text's): centred on cell C = (row r, col c), spanning columns c-1..c+1 and rows
//   r-reach..r+reach (reach = 3: the text's k = -3..3). The M valid points of the window are
//   centred on their mean (eq. 9.8). Candidate planes pass through C, L_k = (row r-k, col c-1) and
//   R_k = (row r-k, col c+1) for k = -reach..reach, as the text prints them: the plane through the
//   centre and the horizontal segment k rows above (k > 0) or below (k < 0) it. k = 0 (C on the
//   segment) and candidates with a missing point or collinear points (normal norm < 1e-9 of the
//   squared spread) are skipped, so 2 reach planes remain.
// - dst (eq. 9.10) of a plane = sum over the M points of |n . (p_i - C)| / |n|. Our normalisation
//   (the text asks for "a scale invariant feature" without giving one): w = dst / (M * s), where
//   s = sqrt(mean |p_i - mean|^2) is the window's RMS spread; so a plane gives 0 and a random blob
//   a value of order 0.5, whatever the units. w (eq. 9.9) = the smallest dst among the candidates.
// - Update rule (the text's loop): every valid point of the window keeps the minimum w of all
//   windows that contain it; windows need a valid centre and M >= 4. Points never covered by a
//   window with a valid plane get NaN.
// - regionGeometricSimilarity: eq. 9.11, the mean and population standard deviation of the
//   finite weights of each region's points (region id -1 skipped); NaN for a region with none.
// - Complexity O(cells * (2 reach + 1) * 3 (2 reach + 1)); deterministic.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace sylva::features {

struct GeometricSimilarityParams {
  int reach = 3;          // k = -reach..reach, §9.4.2.1
  void validate() const;  // throws sylva::Error("gsf.reach", ...) unless 1 <= reach <= 16
};

// CV_32FC1 weight per cell of `grid` (see contract), NaN where undefined.
cv::Mat geometricSimilarityWeights(const cv::Mat& grid, const GeometricSimilarityParams& params = {});

struct GeometricSimilarityStats {
  std::vector<float> mean, stddev;  // per region, NaN when the region has no finite weight
};
// weights[i] and region[i] of the same points (region -1 = none); regionCount regions.
GeometricSimilarityStats regionGeometricSimilarity(const std::vector<float>& weights,
                                                   const std::vector<std::int32_t>& region, int regionCount);

}  // namespace sylva::features
