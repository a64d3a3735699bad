// readPointCloud: one entry point that picks the reader from the file extension.
#include <string>

#include "point_cloud_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::io {

PointCloud readPointCloud(const std::filesystem::path& path) {
  const std::string name = toLowerAscii(path.filename().string());
  const auto endsWith = [&](std::string_view suffix) {
    return name.size() >= suffix.size() && name.compare(name.size() - suffix.size(),
                                                        suffix.size(), suffix) == 0;
  };
  if (endsWith(".bin")) return readKittiBin(path);
  if (endsWith(".ply")) return readPly(path);
  if (endsWith(".pcd")) return readPcd(path);
  if (endsWith(".xyz_label_conf")) return readOakland(path).cloud;
  throw Error(path.string(), "unknown point cloud extension (expected .bin, .ply, .pcd or "
                             ".xyz_label_conf)");
}

}  // namespace sylva::io
