// Range image of a sweep by its scan order. Contract: include/sylva/io/sweep_range_image.hpp.
#include "sylva/io/sweep_range_image.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "sylva/core/error.hpp"

namespace sylva::io {

RangeImage rangeImageOf(const LidarSweep& sweep) {
  const std::string subject = sweep.source.empty() ? std::string("lidar") : sweep.source;
  switch (sweep.order) {
    case ScanOrder::OusterColumnMajor: {
      OusterLayout layout;
      if (sweep.scanGrid.organised()) layout = {sweep.scanGrid.rows, sweep.scanGrid.cols, true, {}};
      if (sweep.cloud.size() != static_cast<std::size_t>(layout.rows) * static_cast<std::size_t>(layout.cols))
        throw Error(subject, "an Ouster scan of " + std::to_string(layout.rows) + " x " + std::to_string(layout.cols) +
                                 " needs " + std::to_string(layout.rows * layout.cols) + " points, found " +
                                 std::to_string(sweep.cloud.size()));
      return ousterRangeImage(sweep.cloud, layout);
    }
    case ScanOrder::KittiLaserOrder: {
      KittiProjection projection;
      if (sweep.scanGrid.organised()) projection = {sweep.scanGrid.rows, sweep.scanGrid.cols, RowMethod::ScanOrder};
      return kittiRangeImage(sweep.cloud, projection);
    }
    case ScanOrder::Organised: {
      const GridShape g = sweep.cloud.grid;
      if (!g.organised() || sweep.cloud.size() != static_cast<std::size_t>(g.rows) * static_cast<std::size_t>(g.cols))
        throw Error(subject, "organised sweep without a matching grid");
      RangeImage ri;
      ri.organised = sweep.cloud;
      ri.range = cv::Mat(g.rows, g.cols, CV_32F);
      ri.index = cv::Mat(g.rows, g.cols, CV_32S);
      for (int r = 0; r < g.rows; ++r)
        for (int c = 0; c < g.cols; ++c) {
          const std::size_t i = static_cast<std::size_t>(r) * g.cols + c;
          const PointCloud& p = sweep.cloud;
          const bool ok = p.isValid(i) && std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.z[i]);
          ri.range.at<float>(r, c) =
              ok ? std::sqrt(p.x[i] * p.x[i] + p.y[i] * p.y[i] + p.z[i] * p.z[i]) : std::numeric_limits<float>::quiet_NaN();
          ri.index.at<int>(r, c) = ok ? static_cast<int>(i) : -1;
          if (!ok) ++ri.noReturn;
        }
      return ri;
    }
    case ScanOrder::Unknown: break;
  }
  throw Error(subject, "the sweep's ring / column order is unknown (unorganised cloud): no range image without "
                       "the scanner's elevation table (scannerAnglesRangeImage)");
}

}  // namespace sylva::io
