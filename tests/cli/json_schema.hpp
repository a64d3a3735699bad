// A validator for the subset of JSON Schema (2020-12) that docs/report.schema.json uses: type
// (one name or a list), required, properties, additionalProperties (bool or schema),
// propertyNames, items, enum, minimum, minLength, pattern (ECMAScript regex) and local $ref
// ("#/$defs/NAME"). Unknown keywords are an error, so the schema cannot silently use more.
#pragma once

#include <algorithm>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sylva::test {

class JsonSchema {
 public:
  explicit JsonSchema(nlohmann::json schema) : root_(std::move(schema)) {}

  // Every violation as "<json pointer>: <what>"; empty = valid.
  std::vector<std::string> validate(const nlohmann::json& doc) const {
    std::vector<std::string> errors;
    check(root_, doc, "", errors);
    return errors;
  }

 private:
  static bool hasType(const nlohmann::json& v, const std::string& t) {
    if (t == "object") return v.is_object();
    if (t == "array") return v.is_array();
    if (t == "string") return v.is_string();
    if (t == "integer") return v.is_number_integer() || v.is_number_unsigned();
    if (t == "number") return v.is_number();
    if (t == "boolean") return v.is_boolean();
    if (t == "null") return v.is_null();
    return false;
  }

  const nlohmann::json& resolve(const nlohmann::json& s) const {
    if (!s.contains("$ref")) return s;
    const std::string ref = s["$ref"].get<std::string>();
    const std::string prefix = "#/$defs/";
    if (ref.rfind(prefix, 0) != 0) throw std::runtime_error("unsupported $ref " + ref);
    return root_["$defs"].at(ref.substr(prefix.size()));
  }

  void check(const nlohmann::json& schemaIn, const nlohmann::json& v, const std::string& at,
             std::vector<std::string>& errors) const {
    const nlohmann::json& s = resolve(schemaIn);
    static const std::vector<std::string> known = {
        "$schema", "$id", "title", "description", "type", "required", "properties", "additionalProperties",
        "propertyNames", "items", "enum", "minimum", "minLength", "pattern", "$defs", "$ref"};
    for (const auto& [key, value] : s.items())
      if (std::find(known.begin(), known.end(), key) == known.end())
        throw std::runtime_error("schema keyword not supported by this validator: " + key);
    if (s.contains("type")) {
      bool ok = false;
      if (s["type"].is_string()) ok = hasType(v, s["type"].get<std::string>());
      else
        for (const auto& t : s["type"]) ok = ok || hasType(v, t.get<std::string>());
      if (!ok) {
        errors.push_back(at + ": expected type " + s["type"].dump() + ", got " + v.dump().substr(0, 80));
        return;
      }
    }
    if (s.contains("enum") && std::find(s["enum"].begin(), s["enum"].end(), v) == s["enum"].end())
      errors.push_back(at + ": " + v.dump() + " is not one of " + s["enum"].dump());
    if (s.contains("minimum") && v.is_number() && v.get<double>() < s["minimum"].get<double>())
      errors.push_back(at + ": " + v.dump() + " < minimum " + s["minimum"].dump());
    if (v.is_string()) {
      const std::string str = v.get<std::string>();
      if (s.contains("minLength") && str.size() < s["minLength"].get<std::size_t>())
        errors.push_back(at + ": shorter than " + s["minLength"].dump());
      if (s.contains("pattern") && !std::regex_search(str, std::regex(s["pattern"].get<std::string>())))
        errors.push_back(at + ": '" + str + "' does not match " + s["pattern"].dump());
    }
    if (v.is_object()) {
      if (s.contains("required"))
        for (const auto& r : s["required"])
          if (!v.contains(r.get<std::string>())) errors.push_back(at + ": missing required key " + r.dump());
      for (const auto& [key, value] : v.items()) {
        const std::string child = at + "/" + key;
        if (s.contains("propertyNames")) check(s["propertyNames"], key, child + " (key)", errors);
        if (s.contains("properties") && s["properties"].contains(key)) {
          check(s["properties"][key], value, child, errors);
        } else if (s.contains("additionalProperties")) {
          const nlohmann::json& ap = s["additionalProperties"];
          if (ap.is_boolean()) {
            if (!ap.get<bool>()) errors.push_back(child + ": key not allowed");
          } else {
            check(ap, value, child, errors);
          }
        }
      }
    }
    if (v.is_array() && s.contains("items"))
      for (std::size_t i = 0; i < v.size(); ++i) check(s["items"], v[i], at + "/" + std::to_string(i), errors);
  }

  nlohmann::json root_;
};

}  // namespace sylva::test
