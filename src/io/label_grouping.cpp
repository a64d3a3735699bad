// Label groupings from YAML (yaml-cpp), plus the built-in copies of data/groupings/.
#include "sylva/io/label_grouping.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>

#include <nlohmann/json.hpp>

#include "builtin_groupings.hpp"
#include "point_cloud_detail.hpp"
#include "sylva/core/error.hpp"

namespace sylva::io {

namespace {

// YAML -> JSON with every scalar kept as text (the grouping codec reads numbers from decimal text),
// so YAML and model-file groupings go through the same validation.
nlohmann::json toJsonValue(const YAML::Node& n, const std::string& subject) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (auto it = n.begin(); it != n.end(); ++it) {
        const std::string key = it->first.as<std::string>();
        if (o.contains(key)) throw Error(subject, "key '" + key + "' appears twice");
        o[key] = toJsonValue(it->second, subject);
      }
      return o;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const YAML::Node& e : n) a.push_back(toJsonValue(e, subject));
      return a;
    }
    case YAML::NodeType::Scalar: return n.as<std::string>();
    default: return nullptr;
  }
}

}  // namespace

LabelGrouping parseGrouping(std::string_view yaml, const std::string& subject) {
  try {
    return LabelGrouping::fromJson(toJsonValue(YAML::Load(std::string(yaml)), subject), subject);
  } catch (const YAML::Exception& e) {
    throw Error(subject, std::string("YAML: ") + e.what());
  }
}

LabelGrouping loadGrouping(const std::filesystem::path& path) {
  return parseGrouping(detail::readFileBytes(path), path.string());
}

std::vector<std::string> builtinGroupingNames() {
  std::vector<std::string> out;
  for (int k = 0; k < detail::kBuiltinGroupingCount; ++k)
    out.emplace_back(detail::kBuiltinGroupings[k].name);
  return out;
}

namespace {
const detail::BuiltinGrouping& findBuiltin(std::string_view name) {
  for (int k = 0; k < detail::kBuiltinGroupingCount; ++k)
    if (detail::kBuiltinGroupings[k].name == name) return detail::kBuiltinGroupings[k];
  std::string known;
  for (const std::string& n : builtinGroupingNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error("grouping", "unknown built-in grouping '" + std::string(name) + "' (known: " + known + ")");
}
}  // namespace

std::string_view builtinGroupingYaml(std::string_view name) { return findBuiltin(name).yaml; }

std::string builtinGroupingFile(std::string_view name) {
  return std::string(findBuiltin(name).file);
}

LabelGrouping builtinGrouping(std::string_view name) {
  return parseGrouping(findBuiltin(name).yaml, "grouping " + std::string(name));
}

LabelGrouping resolveGrouping(const std::string& nameOrPath) {
  const std::vector<std::string> names = builtinGroupingNames();
  if (std::find(names.begin(), names.end(), nameOrPath) != names.end())
    return builtinGrouping(nameOrPath);
  return loadGrouping(nameOrPath);
}

GroupedPixels groupPixels(const cv::Mat& ids, const LabelGrouping& grouping, int cls) {
  cv::Mat id32;
  ids.convertTo(id32, CV_32S);
  GroupedPixels out{cv::Mat(ids.size(), CV_8UC1, cv::Scalar(0)), cv::Mat(ids.size(), CV_8UC1, cv::Scalar(0))};
  for (int y = 0; y < id32.rows; ++y) {
    const int* id = id32.ptr<int>(y);
    std::uint8_t *m = out.mask.ptr<std::uint8_t>(y), *c = out.counted.ptr<std::uint8_t>(y);
    for (int x = 0; x < id32.cols; ++x) {
      const int k = grouping.classOf(static_cast<std::uint32_t>(id[x]));
      if (k < 0) continue;
      c[x] = 255;
      m[x] = k == cls ? 255 : 0;
    }
  }
  return out;
}

}  // namespace sylva::io
