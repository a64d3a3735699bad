// sensor_msgs <-> sylva values, for `sylva bag` and the sylva_ros node (no roscpp needed: the
// message headers only).
//
// Images
// - imageFromMessages(colour, nir): colour encodings rgb8, bgr8, rgba8, bgra8 (alpha ignored),
//   rgb16, bgr16, and 8UC4 / 16UC4 = R, G, B, NIR (a 4-channel camera); mono8 / mono16 / 8UC1 /
//   16UC1 as a lone NIR band when there is no colour. `nir` (optional) is mono8 / mono16 / 8UC1 /
//   16UC1 of the colour image's size and bit depth. Bands keep their raw values (sourceMax 255 or
//   65535), as io::readImage gives them. Big-endian 16-bit data is byte-swapped.
// - maskMessage: CV_8UC1 0/255 -> mono8; scoreMessage: CV_32FC1 -> 32FC1 (NaN kept); both with the
//   header given (the input image's, so consumers can pair them).
// Clouds
// - cloudFromMessage: PointCloud2 with FLOAT32 or FLOAT64 fields x, y, z (any offsets, point_step,
//   row_step, height x width order = the cloud's point order) and optional intensity (any numeric
//   type); non-finite points are kept (classifiers treat them as no return). Little-endian only.
// - labelledCloudMessage(in, labels): `in` with a UINT32 field `label` per point (appended after
//   the existing fields, or overwritten when `in` already has a UINT32 `label`), same header,
//   height, width and point order; unclassified points carry terrain::kUnclassifiedLabel.
// Errors: sylva::Error("sensor_msgs/Image" or "sensor_msgs/PointCloud2", what is wrong) for an
// unsupported encoding, missing x/y/z, sizes that disagree with the data, a label count that is not
// the point count. Nothing here throws anything else for any message content.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva_ros/ros_messages.hpp"

namespace sylva::ros1 {

MultispectralImage imageFromMessages(const msg::Image& colour, const msg::Image* nir = nullptr);
msg::Image maskMessage(const cv::Mat& mask, const msg::Header& header);
msg::Image scoreMessage(const cv::Mat& score, const msg::Header& header);
// The image as OpenCV sees it (BGR order for colour encodings) — for tests and pictures.
cv::Mat matFromImageMessage(const msg::Image& message);

PointCloud cloudFromMessage(const msg::PointCloud2& message);
msg::PointCloud2 labelledCloudMessage(const msg::PointCloud2& in, const std::vector<std::uint32_t>& labels);
// Builds a PointCloud2 (x, y, z, intensity FLOAT32; height 1 unless the cloud has a grid) — for
// tests and tools that turn files into bags.
msg::PointCloud2 cloudMessage(const PointCloud& cloud, const msg::Header& header);
// An image message of a CV_8UC1/3/4 or CV_16UC1/3/4 Mat with the given encoding.
msg::Image imageMessage(const cv::Mat& mat, const std::string& encoding, const msg::Header& header);

}  // namespace sylva::ros1
