// KITTI .bin clouds and SemanticKITTI / RELLIS .label files: headerless little-endian arrays, so
// the only checks are that the size is a whole number of records (and the expected count).
#include <algorithm>
#include <cstring>
#include <string>

#include "point_cloud_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::io {

namespace {

float leFloat(const char* p) noexcept {
  return static_cast<float>(detail::loadScalar(p, detail::Scalar::F32, false));
}

}  // namespace

PointCloud readKittiBin(const std::filesystem::path& path) {
  const std::string bytes = detail::readFileBytes(path);
  constexpr std::size_t kRecord = 16;  // float32 x y z intensity
  if (bytes.size() % kRecord != 0) {
    const std::uint64_t points = bytes.size() / kRecord + 1;
    throw Error(path.string(), detail::truncatedProblem(points * kRecord, points, bytes.size()) +
                                   " (KITTI .bin holds 16-byte records: float32 x y z intensity)");
  }
  const std::size_t n = bytes.size() / kRecord;
  PointCloud cloud;
  cloud.x.resize(n);
  cloud.y.resize(n);
  cloud.z.resize(n);
  cloud.intensity.resize(n);
  const char* p = bytes.data();
  for (std::size_t i = 0; i < n; ++i, p += kRecord) {
    cloud.x[i] = leFloat(p);
    cloud.y[i] = leFloat(p + 4);
    cloud.z[i] = leFloat(p + 8);
    cloud.intensity[i] = leFloat(p + 12);
  }
  return cloud;
}

std::vector<std::uint32_t> readLabelFile(const std::filesystem::path& path,
                                         long long expectedPoints) {
  const std::string bytes = detail::readFileBytes(path);
  if (expectedPoints >= 0) {
    // Counts beyond 2^60 cannot match any file; capping keeps the byte count from overflowing.
    const std::uint64_t points = std::min<std::uint64_t>(static_cast<std::uint64_t>(expectedPoints),
                                                         1ull << 60);
    const std::uint64_t want = points * 4u;
    if (bytes.size() != want)
      throw Error(path.string(), (bytes.size() < want ? "truncated: " : "too long: ") +
                                     std::string("expected ") + std::to_string(want) +
                                     " bytes for " + std::to_string(points) + " points, found " +
                                     std::to_string(bytes.size()));
  }
  if (bytes.size() % 4 != 0) {
    const std::uint64_t points = bytes.size() / 4 + 1;
    throw Error(path.string(), detail::truncatedProblem(points * 4, points, bytes.size()) +
                                   " (.label holds one uint32 per point)");
  }
  std::vector<std::uint32_t> labels(bytes.size() / 4);
  for (std::size_t i = 0; i < labels.size(); ++i)
    labels[i] = static_cast<std::uint32_t>(
        detail::loadScalar(bytes.data() + 4 * i, detail::Scalar::U32, false));
  return labels;
}

void attachLabels(PointCloud& cloud, const std::vector<std::uint32_t>& raw,
                  const std::string& subject) {
  if (raw.size() != cloud.size())
    throw Error(subject, "expected " + std::to_string(cloud.size()) + " labels, found " +
                             std::to_string(raw.size()));
  cloud.labels.resize(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) cloud.labels[i] = semanticId(raw[i]);
}

std::string encodeLabelFile(const std::vector<std::uint32_t>& labels) {
  std::string bytes(labels.size() * 4, '\0');
  for (std::size_t i = 0; i < labels.size(); ++i) detail::storeLe32(bytes.data() + 4 * i, labels[i]);
  return bytes;
}

void writeLabelFile(const std::filesystem::path& path, const std::vector<std::uint32_t>& labels) {
  writeFileAtomic(path, encodeLabelFile(labels));
}

}  // namespace sylva::io
