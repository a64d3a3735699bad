// Internal readers shared by the frame-dataset kinds (not installed): calibration tables, class
// tables, typed image reads with size checks, Middlebury .flo, and folder listings by stem.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sylva/core/frame.hpp"
#include "sylva/core/ontology.hpp"
#include "sylva/io/frame_dataset.hpp"

namespace sylva::io::detail {

// Regular files of `dir` whose extension equals `ext` (".png"), keyed by stem. Missing folder =
// empty map; an unreadable folder throws sylva::Error(dir, ...).
std::map<std::string, std::filesystem::path> filesByStem(const std::filesystem::path& dir, const std::string& ext);

// "KEY: n n n ..." lines (KITTI calib.txt; also "fx fy cx cy" files: key "values" for a line
// without a colon). Non-numeric values make the file an error naming it.
CalibrationTable readTextCalibration(const std::filesystem::path& path, const std::string& format);
// YAML: every numeric scalar or numeric sequence, keyed by its dotted path ("camera_matrix.data",
// "os1_cloud_node-pylon_camera_node.q.w"). A YAML syntax error names the file.
CalibrationTable readYamlCalibration(const std::filesystem::path& path, const std::string& format);

// Class tables: YAML with `labels: {id: name}` and optional `color_map: {id: [b, g, r]}`
// (SemanticKITTI / RELLIS files), or the simulator's ontology.csv (id,name,r,g,b). Null when the
// file is absent; a malformed file throws naming it.
std::shared_ptr<const Ontology> readYamlOntology(const std::filesystem::path& path);
std::shared_ptr<const Ontology> readCsvOntology(const std::filesystem::path& path);

// A single-channel image of an allowed depth (CV_8U, CV_16U or CV_32F as listed in `depths`, a
// bitmask of 1 << depth), optionally of an expected size. Errors name the file.
cv::Mat readPlane(const std::filesystem::path& path, unsigned depths, cv::Size expected = {});
inline constexpr unsigned kDepth8U = 1u << CV_8U, kDepth16U = 1u << CV_16U, kDepth32F = 1u << CV_32F;

// Middlebury .flo (magic 202021.25, int32 width, height, then float32 u v per pixel), bounded by
// the file size. Errors name the file.
cv::Mat readFlo(const std::filesystem::path& path, cv::Size expected = {});

// A camera image of `layout` read from the item's files of `roles` (one per layout slot, in slot
// order); a missing role or file is an error naming it.
CameraImage readCamera(const FrameItem& item, const std::string& name, const std::string& layout,
                       const std::vector<std::string>& roles);

// Line k (0-based) of a per-sequence text file (poses.txt, times.txt), or nullopt when the file
// is shorter. poseRow parses it as a 3x4 row-major pose (12 numbers), errors naming file:line.
std::optional<std::string> lineOf(const std::filesystem::path& path, int k);
std::optional<std::vector<double>> poseRow(const std::filesystem::path& path, int k);

// Every item file whose role starts with `prefix` must exist before any is opened, so a partial
// item fails on the first missing file by name.
void requireFile(const FrameItem& item, const std::string& role);

}  // namespace sylva::io::detail
