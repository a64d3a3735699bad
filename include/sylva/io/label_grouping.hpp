// Label groupings: explicit maps from a dataset's label ids (Oakland 3-D, RELLIS-3D, ...) to the
// classes a method is trained and scored on (e.g. scatter / linear / surface).
//
// Contract
// - File format (YAML, see docs/formats.md "## Label groupings"):
//     name: oakland-structure        # optional
//     source: oakland                # optional, informative
//     classes:                       # at least one; order = class index 0, 1, ...
//       - {name: scatter, color: [0, 200, 0]}   # BGR (OpenCV order), each 0..255
//     map:                           # every id the data may hold
//       1004: scatter                # a class name, or "ignore"
// - classOf(id) is the class index, kIgnore for ids mapped to "ignore" and kUnmapped for ids the
//   file does not mention (callers decide whether that is an error; the shipped groupings cover
//   every id of their dataset, which a test checks against the real files).
// - Built-in groupings are the YAML files of data/groupings/ compiled into the library (a test
//   keeps the copies identical): oakland-structure, oakland-munoz, rellis-structure, rellis-munoz.
// - Errors: sylva::Error(path or "grouping <name>", problem) for YAML syntax errors, unknown class
//   names in `map`, duplicate class names, bad colours, negative or non-integer ids. Everything
//   after the YAML syntax is checked by the one grouping codec, LabelGrouping::fromJson.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/label_grouping.hpp"

namespace sylva::io {

// The grouping type lives in core (sylva/core/label_grouping.hpp); io reads its YAML files.
using sylva::GroupClass;
using sylva::LabelGrouping;

// Parses YAML text; `subject` names it in errors.
LabelGrouping parseGrouping(std::string_view yaml, const std::string& subject);
LabelGrouping loadGrouping(const std::filesystem::path& path);

std::vector<std::string> builtinGroupingNames();
// The embedded YAML text of a built-in grouping; throws sylva::Error("grouping", ...) listing
// the known names when `name` is unknown.
std::string_view builtinGroupingYaml(std::string_view name);
LabelGrouping builtinGrouping(std::string_view name);
// The file name under data/groupings/ a built-in grouping was copied from
// ("oakland-structure" -> "oakland_structure.yaml").
std::string builtinGroupingFile(std::string_view name);

// A built-in name, or else a path to a YAML file.
LabelGrouping resolveGrouping(const std::string& nameOrPath);

// A class image (CV_8UC1 / CV_16UC1 / CV_32SC1 dataset ids) through a grouping: `mask` CV_8UC1
// 255 where the id maps to class index `cls`, `counted` CV_8UC1 255 where the id maps to any
// class (ignored and unmapped ids: 0 in both). E.g. the vegetation truth of a RELLIS label image.
struct GroupedPixels {
  cv::Mat mask, counted;
};
GroupedPixels groupPixels(const cv::Mat& ids, const LabelGrouping& grouping, int cls);

}  // namespace sylva::io
