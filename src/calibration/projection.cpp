// Contract: include/sylva/calibration/projection.hpp.
#include "sylva/calibration/projection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>

#include "sylva/core/error.hpp"

namespace sylva::calibration {

const ParamTable<ProjectionParams>& ProjectionParams::table() {
  using P = ProjectionParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("minDepthM", &P::minDepthM, Bounds::above(0),
                "points nearer than this camera z (m) do not land")
          .real("maxGapPx", &P::maxGapPx, Bounds::atLeast(0),
                "densification: largest hole bridged (pixels), 0 = automatic")
          .real("gapFactor", &P::gapFactor, Bounds::above(0),
                "automatic maxGapPx = gapFactor x median gap between hits")
          .real("edgeRatio", &P::edgeRatio, Bounds::above(0),
                "relative depth jump treated as an edge when densifying");
  return t;
}

void ProjectionParams::validate(const std::string& prefix) const {
  table().validate(*this, prefix);
}

CloudProjection projectCloud(const PointCloud& cloud, const Rig& rig,
                             const ProjectionParams& params) {
  params.validate();
  const PinholeCamera& cam = rig.camera;
  if (cam.width <= 0 || cam.height <= 0) throw Error("rig", "camera has no image size");
  CloudProjection out;
  out.imageSize = cam.size();
  const std::size_t n = cloud.size();
  out.pixel.assign(n, -1);
  out.depth.assign(n, std::numeric_limits<float>::quiet_NaN());
  const std::size_t pixels =
      static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
  auto* owner = static_cast<std::int32_t*>(std::calloc(pixels, sizeof(std::int32_t)));
  if (owner == nullptr) throw std::bad_alloc();
  out.owner = std::shared_ptr<const std::int32_t>(
      owner, [](const std::int32_t* p) { std::free(const_cast<std::int32_t*>(p)); });
  const Eigen::Matrix3d& R = rig.lidarToCamera.R;
  const Eigen::Vector3d& t = rig.lidarToCamera.t;
  const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1),
               r12 = R(1, 2);
  const double r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2);
  const double maxR2 = cam.maxNormalisedRadius2();
  const double minZ = params.minDepthM;
  const int w = cam.width, h = cam.height;
  const bool distorted = cam.hasDistortion();
  for (std::size_t i = 0; i < n; ++i) {
    if (!cloud.isValid(i)) continue;
    const double X = cloud.x[i], Y = cloud.y[i], Z = cloud.z[i];
    if (X == 0 && Y == 0 && Z == 0) continue;  // missing return
    const double zc = r20 * X + r21 * Y + r22 * Z + t.z();
    if (!(zc > minZ)) continue;  // also rejects NaN
    const double xn = (r00 * X + r01 * Y + r02 * Z + t.x()) / zc;
    const double yn = (r10 * X + r11 * Y + r12 * Z + t.y()) / zc;
    double u, v;
    if (distorted) {
      if (xn * xn + yn * yn > maxR2) continue;
      const cv::Point2d p = cam.pixelOf(xn, yn);
      u = p.x;
      v = p.y;
    } else {
      u = cam.fx * xn + cam.cx;
      v = cam.fy * yn + cam.cy;
    }
    const double col = std::floor(u + 0.5), row = std::floor(v + 0.5);
    if (!(col >= 0 && col < w && row >= 0 && row < h)) continue;
    const std::int32_t idx = static_cast<std::int32_t>(row) * w + static_cast<std::int32_t>(col);
    out.pixel[i] = idx;
    const float z = static_cast<float>(zc);
    out.depth[i] = z;
    ++out.landed;
    const std::int32_t current = owner[idx] - 1;
    if (current < 0) {
      ++out.kept;
      owner[idx] = static_cast<std::int32_t>(i) + 1;
    } else if (z < out.depth[static_cast<std::size_t>(
                       current)]) {  // strict: on a tie the lower index stays
      owner[idx] = static_cast<std::int32_t>(i) + 1;
    }
  }
  return out;
}

cv::Mat CloudProjection::depthImage() const {
  cv::Mat img(imageSize, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  float* d = img.ptr<float>();
  for (std::size_t i = 0; i < pixel.size(); ++i)
    if (visible(i)) d[pixel[i]] = depth[i];
  return img;
}

cv::Mat CloudProjection::pointOfPixel() const {
  cv::Mat img(imageSize, CV_32SC1, cv::Scalar(-1));
  std::int32_t* d = img.ptr<std::int32_t>();
  for (std::size_t i = 0; i < pixel.size(); ++i)
    if (visible(i)) d[pixel[i]] = static_cast<std::int32_t>(i);
  return img;
}

namespace {

// Median distance between consecutive finite entries along lines (rows of `img` when byRows, else
// columns); 0 when no line has two hits.
double medianHitGap(const cv::Mat& img, bool byRows) {
  std::vector<int> gaps;
  const int lines = byRows ? img.rows : img.cols, len = byRows ? img.cols : img.rows;
  for (int l = 0; l < lines; ++l) {
    int last = -1;
    for (int k = 0; k < len; ++k) {
      const float d = byRows ? img.at<float>(l, k) : img.at<float>(k, l);
      if (!std::isfinite(d)) continue;
      if (last >= 0 && k - last > 1) gaps.push_back(k - last);
      last = k;
    }
  }
  if (gaps.empty()) return 0;
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2),
                   gaps.end());
  return gaps[gaps.size() / 2];
}

// Fills holes of at most maxGap pixels between two finite entries along each line.
void fillLines(const cv::Mat& src, cv::Mat& dst, bool byRows, double maxGap, double edgeRatio) {
  const int lines = byRows ? src.rows : src.cols, len = byRows ? src.cols : src.rows;
  auto at = [&](const cv::Mat& m, int l, int k) -> float {
    return byRows ? m.at<float>(l, k) : m.at<float>(k, l);
  };
  auto put = [&](int l, int k, float v) {
    if (byRows)
      dst.at<float>(l, k) = v;
    else
      dst.at<float>(k, l) = v;
  };
  for (int l = 0; l < lines; ++l) {
    int last = -1;
    for (int k = 0; k < len; ++k) {
      const float d = at(src, l, k);
      if (!std::isfinite(d)) continue;
      if (last >= 0 && k - last > 1 && k - last <= maxGap) {
        const float a = at(src, l, last), b = d;
        const bool edge = std::abs(a - b) > edgeRatio * std::min(a, b);
        const int span = k - last;
        for (int j = last + 1; j < k; ++j) {
          const double f = static_cast<double>(j - last) / span;
          const float v = edge ? (f < 0.5 ? a : b) : static_cast<float>(a + (b - a) * f);
          put(l, j, v);
        }
      }
      last = k;
    }
  }
}

}  // namespace

cv::Mat densifyDepth(const cv::Mat& sparse, const ProjectionParams& params) {
  params.validate();
  CV_Assert(sparse.type() == CV_32FC1);
  const double gapV =
      params.maxGapPx > 0 ? params.maxGapPx : params.gapFactor * medianHitGap(sparse, false);
  cv::Mat columns = sparse.clone();
  if (gapV > 1) fillLines(sparse, columns, false, gapV, params.edgeRatio);
  const double gapH =
      params.maxGapPx > 0 ? params.maxGapPx : params.gapFactor * medianHitGap(columns, true);
  cv::Mat dense = columns.clone();
  if (gapH > 1) fillLines(columns, dense, true, gapH, params.edgeRatio);
  return dense;
}

cv::Mat imageOfInterest(const cv::Mat& denseDepth) {
  CV_Assert(denseDepth.type() == CV_32FC1);
  cv::Mat ioi(denseDepth.size(), CV_8UC1);
  for (int r = 0; r < denseDepth.rows; ++r) {
    const float* d = denseDepth.ptr<float>(r);
    std::uint8_t* o = ioi.ptr<std::uint8_t>(r);
    for (int c = 0; c < denseDepth.cols; ++c) o[c] = std::isfinite(d[c]) ? 255 : 0;
  }
  return ioi;
}

}  // namespace sylva::calibration
