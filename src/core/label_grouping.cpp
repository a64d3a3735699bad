#include "sylva/core/label_grouping.hpp"

#include <charconv>
#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"

namespace sylva {

int LabelGrouping::classOf(std::uint32_t id) const noexcept {
  const auto it = map.find(id);
  return it == map.end() ? kUnmapped : it->second;
}

std::vector<int> LabelGrouping::apply(const std::vector<std::uint32_t>& labels) const {
  std::vector<int> out(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) out[i] = classOf(labels[i]);
  return out;
}

Ontology LabelGrouping::ontology() const {
  std::vector<OntologyClass> list;
  for (std::size_t k = 0; k < classes.size(); ++k)
    list.push_back({static_cast<int>(k), classes[k].name, classes[k].colorBgr});
  return Ontology(std::move(list));
}

nlohmann::json LabelGrouping::toJson() const {
  nlohmann::json cls = nlohmann::json::array();
  for (const auto& c : classes)
    cls.push_back({{"name", c.name}, {"color", {c.colorBgr[0], c.colorBgr[1], c.colorBgr[2]}}});
  nlohmann::json m = nlohmann::json::object();
  for (const auto& [id, k] : map) m[std::to_string(id)] = k;
  return {{"name", name}, {"source", source}, {"classes", cls}, {"map", m}};
}

namespace {

// An integer given as a JSON number or as a decimal string (YAML scalars arrive as strings).
bool integerOf(const nlohmann::json& v, long long& out) {
  if (v.is_number_integer()) {
    out = v.get<long long>();
    return true;
  }
  if (!v.is_string()) return false;
  const auto& s = v.get_ref<const std::string&>();
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return !s.empty() && r.ec == std::errc() && r.ptr == end;
}

std::string textOf(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return {};
  if (!j[key].is_string()) throw std::invalid_argument(std::string("'") + key + "' must be text");
  return j[key].get<std::string>();
}

}  // namespace

LabelGrouping LabelGrouping::fromJson(const nlohmann::json& j, const std::string& subject) {
  if (!j.is_object()) throw Error(subject, "expected a mapping with 'classes' and 'map'");
  LabelGrouping g;
  try {
    g.name = textOf(j, "name");
    g.source = textOf(j, "source");
  } catch (const std::invalid_argument& e) {
    throw Error(subject, e.what());
  }
  if (!j.contains("classes") || !j["classes"].is_array() || j["classes"].empty())
    throw Error(subject, "'classes' must be a non-empty list");
  std::map<std::string, int> index;
  for (const auto& c : j["classes"]) {
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string())
      throw Error(subject, "every class needs a name");
    GroupClass gc;
    gc.name = c["name"].get<std::string>();
    if (gc.name.empty() || gc.name == "ignore")
      throw Error(subject, "class name '" + gc.name + "' is empty or reserved");
    if (c.contains("color") && !c["color"].is_null()) {
      const auto& col = c["color"];
      if (!col.is_array() || col.size() != 3) throw Error(subject, "class '" + gc.name + "': color must be [b, g, r]");
      for (int k = 0; k < 3; ++k) {
        long long v = -1;
        if (!integerOf(col[static_cast<std::size_t>(k)], v) || v < 0 || v > 255)
          throw Error(subject, "class '" + gc.name + "': color values must be 0..255");
        gc.colorBgr[k] = static_cast<uchar>(v);
      }
    }
    if (!index.emplace(gc.name, static_cast<int>(g.classes.size())).second)
      throw Error(subject, "duplicate class '" + gc.name + "'");
    g.classes.push_back(std::move(gc));
  }
  if (!j.contains("map") || !j["map"].is_object()) throw Error(subject, "'map' must be a mapping id -> class");
  const int k = static_cast<int>(g.classes.size());
  for (const auto& [key, target] : j["map"].items()) {
    long long id = -1;
    if (!integerOf(nlohmann::json(key), id) || id < 0 || id > 0xFFFFFFFFLL)
      throw Error(subject, "map key '" + key + "' is not a non-negative 32-bit id");
    int cls = kIgnore;
    if (target.is_number_integer()) {
      const long long v = target.get<long long>();
      if (v < kIgnore || v >= k) throw Error(subject, "id " + key + " maps to class index out of range");
      cls = static_cast<int>(v);
    } else if (target.is_string()) {
      const auto& t = target.get_ref<const std::string&>();
      if (t != "ignore") {
        const auto c = index.find(t);
        if (c == index.end()) throw Error(subject, "id " + key + " maps to unknown class '" + t + "'");
        cls = c->second;
      }
    } else {
      throw Error(subject, "id " + key + " must map to a class name, \"ignore\" or a class index");
    }
    if (!g.map.emplace(static_cast<std::uint32_t>(id), cls).second)
      throw Error(subject, "id " + key + " is mapped twice");
  }
  return g;
}

}  // namespace sylva
