// LabelGrouping — an explicit map from a dataset's label ids (Oakland 3-D, RELLIS-3D, ...) to the
// classes a method is trained and scored on (e.g. scatter / linear / surface). It sits beside
// Ontology: the grouping's classes are an ontology whose ids are the class indices.
//
// Contract
// - classes: order = class index 0, 1, ...; names non-empty, unique, not "ignore". Colours BGR.
// - map: label id -> class index, or kIgnore (-1) for ids the method must skip.
// - classOf(id): the class index, kIgnore, or kUnmapped (-2) for ids the map does not mention
//   (callers decide whether that is an error).
// - One codec for both document forms (toJson / fromJson): the YAML files of data/groupings/
//   (parsed by io into a JSON value whose scalars are strings) and the "grouping" object of model
//   files. fromJson accepts
//     {"name": s?, "source": s?, "classes": [{"name": s, "color": [b, g, r]?}, ...] (>= 1),
//      "map": {"<id>": class name | "ignore" | class index | -1, ...}}
//   where numbers may also be given as decimal strings (YAML scalars). toJson writes class
//   indices in "map" and colours as numbers (the model-file form). Errors:
//   sylva::Error(subject, problem) naming the class or id at fault.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sylva/core/ontology.hpp"

namespace sylva {

struct GroupClass {
  std::string name;
  cv::Vec3b colorBgr;
};

struct LabelGrouping {
  static constexpr int kIgnore = -1;
  static constexpr int kUnmapped = -2;

  std::string name;
  std::string source;
  std::vector<GroupClass> classes;
  std::map<std::uint32_t, int> map;  // id -> class index or kIgnore

  int classOf(std::uint32_t id) const noexcept;
  // Class index per label (kIgnore / kUnmapped as above), O(n log ids).
  std::vector<int> apply(const std::vector<std::uint32_t>& labels) const;
  // Ontology whose ids are the class indices (for colouring predictions).
  Ontology ontology() const;

  nlohmann::json toJson() const;
  static LabelGrouping fromJson(const nlohmann::json& j, const std::string& subject);
};

}  // namespace sylva
