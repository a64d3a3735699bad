// Point-cloud files: readers for KITTI .bin, SemanticKITTI / RELLIS .label, Oakland ASCII
// (.xyz_label_conf), PLY and PCD; writers for .label and coloured PLY. No PCL: every format is
// parsed here (PCL's io would pull in a very large dependency for a few hundred lines of parsing).
//
// Contract
// - Coordinates are float32 metres as stored; nothing is transformed, reordered or dropped. Point i
//   of the result is record i of the file (so a .label file of the same scan lines up).
// - Every reader checks the counts a header claims against the file size *before* allocating, so
//   a corrupt header can never make it allocate more than a small multiple of the file size.
//   Malformed or truncated files throw sylva::Error(path, problem) with problems such as
//   "truncated: expected 2097152 bytes for 131072 points, found 2097000". Nothing crashes.
// - Labels: PointCloud::labels holds *semantic* ids. SemanticKITTI / RELLIS .label words pack the
//   semantic id in the low 16 bits and the instance id in the high 16 bits; readLabelFile returns
//   the raw words, semanticId()/instanceId() split them, attachLabels() stores the semantic part.
// - PLY: ascii, binary_little_endian and binary_big_endian; element "vertex" with properties x, y,
//   z (required) and optional intensity and label, in any order and any scalar type; other vertex
//   properties, list properties and other elements (faces, ...) are skipped. Intensity is the
//   first of the properties named intensity / reflectance / scalar_intensity, label the first of
//   label / class / scalar_label (case-insensitive). Integer-typed labels must be non-negative.
// - PCD (v0.7 and older headers without VERSION): DATA ascii, binary and binary_compressed (LZF);
//   fields x y z (required, COUNT 1), intensity, label (same names as PLY); other fields are
//   skipped. HEIGHT > 1 makes an organised cloud: grid = HEIGHT x WIDTH, valid[i] = 1 where x, y and
//   z are finite (PCL marks missing returns with NaN).
// - Oakland ASCII: '#' header lines, "#  <id> -- <name>" lines give the ontology (as listed in the
//   file; trailing per-id counts of the "Statistics" variant are ignored); every other non-blank
//   line is "x y z label_id confidence". Label ids absent from the header (9999 "legacy" occurs)
//   are kept as they are.
// - Writers go through writeFileAtomic (temporary file + rename).
// Complexity: every reader is one pass over the file, O(file size) memory.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sylva/core/ontology.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::io {

// ---- KITTI / SemanticKITTI / RELLIS -----------------------------------------------------------

// float32 x y z intensity per point, little-endian, no header. Size must be a multiple of 16.
PointCloud readKittiBin(const std::filesystem::path& path);

// uint32 per point, little-endian. expectedPoints >= 0 checks the count ("expected N labels ...").
std::vector<std::uint32_t> readLabelFile(const std::filesystem::path& path,
                                         long long expectedPoints = -1);

constexpr std::uint32_t semanticId(std::uint32_t raw) noexcept { return raw & 0xFFFFu; }
constexpr std::uint32_t instanceId(std::uint32_t raw) noexcept { return raw >> 16; }

// Stores the semantic ids of `raw` into cloud.labels; throws sylva::Error(subject, ...) when the
// count differs from cloud.size().
void attachLabels(PointCloud& cloud, const std::vector<std::uint32_t>& raw,
                  const std::string& subject);

// Writes labels as uint32 little-endian, one per point, atomically. encodeLabelFile returns those
// bytes (for writers that commit several files as one unit, io/file_set.hpp).
void writeLabelFile(const std::filesystem::path& path, const std::vector<std::uint32_t>& labels);
std::string encodeLabelFile(const std::vector<std::uint32_t>& labels);

// ---- Oakland ----------------------------------------------------------------------------------

struct OaklandCloud {
  PointCloud cloud;                      // labels = label_id of every line
  Ontology ontology;                     // from the header; colours from oaklandColor(id)
  std::vector<std::uint8_t> confidence;  // per point (2 = ground truth)
};

OaklandCloud readOakland(const std::filesystem::path& path);

// A fixed display colour (BGR) per Oakland id: hue by family (11xx, 12xx, ...), so that files with
// and without a header render alike.
cv::Vec3b oaklandColor(int id);

// ---- PLY --------------------------------------------------------------------------------------

PointCloud readPly(const std::filesystem::path& path);

enum class PlyEncoding { Ascii, BinaryLittleEndian };

struct PlyWriteOptions {
  PlyEncoding encoding = PlyEncoding::BinaryLittleEndian;
  bool intensity = true;  // write "float intensity" when the cloud has intensity
  bool labels = true;     // write "uint label" when the cloud has labels
};

// Vertex element: float x y z [float intensity] [uint label] uchar red green blue. Every point is
// written (invalid points of organised clouds too, as NaN), so vertex i is point i. colorsBgr has
// one entry per point (OpenCV order; written as red, green, blue).
void writeColoredPly(const std::filesystem::path& path, const PointCloud& cloud,
                     const std::vector<cv::Vec3b>& colorsBgr, const PlyWriteOptions& options = {});
// The bytes writeColoredPly writes; `subject` names the destination in errors.
std::string encodeColoredPly(const PointCloud& cloud, const std::vector<cv::Vec3b>& colorsBgr,
                             const std::string& subject, const PlyWriteOptions& options = {});
// Colours from cloud.labels through the ontology (ids it lacks get its unknownColor()); a cloud
// without labels gets unknownColor() everywhere.
void writeColoredPly(const std::filesystem::path& path, const PointCloud& cloud,
                     const Ontology& ontology, const PlyWriteOptions& options = {});

// ---- PCD --------------------------------------------------------------------------------------

PointCloud readPcd(const std::filesystem::path& path);

// ---- dispatch ---------------------------------------------------------------------------------

// By extension (case-insensitive): .bin (KITTI), .ply, .pcd, .xyz_label_conf (Oakland; labels set,
// ontology dropped). Anything else throws sylva::Error(path, "unknown point cloud extension ...").
PointCloud readPointCloud(const std::filesystem::path& path);

}  // namespace sylva::io
