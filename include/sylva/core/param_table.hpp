// ParamTable<P> — the one parameter mechanism: a declarative table per Params struct (key,
// member, range, one-line doc) that drives validate(), JSON read/write, `--set key=value`, the
// `--help` text and the parameter tables of the docs, so the five cannot disagree.
//
// Contract
// - Keys are camelCase, dotted for nested structs ("segmentation.knn"); one casing everywhere:
//   --set, JSON documents, errors and docs. Every error is sylva::Error(path, problem) with path =
//   prefix + "." + key, e.g. "structure.features.segmentation.knn": the library names the
//   parameter, never a CLI flag (the CLI maps paths to its flags).
// - Field kinds: real (double or float member), integer (int member), flag (bool), choice (an enum
//   with its names, matched case-insensitively), reals (a std::vector<float> with a count range and
//   a range for every entry), nested (a member struct with its own table), custom (any other
//   member, with caller-supplied conversions). Ranges are closed or
//   open bounds (Bounds); non-finite numbers are always rejected.
// - validate(p, prefix): every field's range, then the cross-field rules (rule()) in the order
//   declared; the first violation throws.
// - toJson(p): an object with one entry per field, nested tables as nested objects, choices as
//   their names. readJson(p, j, prefix): fields present in j overwrite p's (absent ones keep p's
//   values, so older documents read with today's defaults); unknown keys, wrong types and values
//   that do not parse throw. A dotted key ("segmentation.k": 100) is the same as the nested form
//   ("segmentation": {"k": 100}), so flat documents read too. It does not validate (call validate()).
// - toFlatJson(p): one entry per leaf field with its dotted key ({"segmentation.k": 100, ...}),
//   the form of the spreading parameter files; readJson reads it back.
// - only(keys): a copy of the table with just those top-level fields (and the rules keyed on them),
//   for a Params struct that exposes a subset of a member struct's fields.
// - set(p, "a.b", "text", prefix): one `--set` override, text parsed as the field's kind (reals:
//   comma-separated); unknown keys throw and list the known ones. Does not validate.
// - keys(), helpText(prefix) (one line per field: "key = default  range  doc") and
//   markdownTable(prefix) ("| key | default | range | meaning |") are generated from the table.
//
// Porting a Params struct: declare `static const ParamTable<P>& table();` built once (a function
// static), and implement validate() / toJson() / fromJson() / applyOverride() as one-line calls.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"

namespace sylva {

// A numeric range [lo, hi] with either end open or unbounded.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false;
  bool hiOpen = false;

  static Bounds any() { return {}; }
  static Bounds atLeast(double v) { return {v, std::numeric_limits<double>::infinity(), false, false}; }
  static Bounds above(double v) { return {v, std::numeric_limits<double>::infinity(), true, false}; }
  static Bounds between(double a, double b) { return {a, b, false, false}; }

  bool contains(double v) const noexcept;
  std::string text() const;  // "any", ">= 0", "> 0", "[0, 1]", "(0, 1]"
};

namespace paramtext {
// Text -> value for `--set`; throw sylva::Error(path, "expected ...").
double parseReal(std::string_view text, const std::string& path);
int parseInteger(std::string_view text, const std::string& path);
bool parseFlag(std::string_view text, const std::string& path);
std::vector<float> parseReals(std::string_view text, const std::string& path);
std::string joinPath(const std::string& prefix, const std::string& key);
// A default value for help and docs: numbers with %g (floats print as 0.8, not 0.800000011920929),
// lists comma-separated, names bare.
std::string display(const nlohmann::json& value);
// "must be > 0, got 0"
[[noreturn]] void outOfRange(const std::string& path, const Bounds& b, double v);
}  // namespace paramtext

// One documented leaf parameter: dotted key, default (as text), range (as text), one-line doc.
struct ParamDoc {
  std::string key, defaultValue, range, doc;
};

template <class P>
class ParamTable {
 public:
  struct Field {
    std::string key;
    std::string doc;
    std::string range;
    std::function<nlohmann::json(const P&)> get;
    std::function<void(P&, const nlohmann::json&, const std::string& path)> read;
    std::function<void(P&, std::string_view, const std::string& path)> parse;
    std::function<void(const P&, const std::string& path)> check;
    // Nested tables answer for their own keys (set / keys / docs).
    std::function<bool(P&, std::string_view key, std::string_view text, const std::string& path)> setNested;
  };

  template <class T>
  ParamTable& real(std::string key, T P::*member, Bounds b, std::string doc) {
    static_assert(std::is_floating_point_v<T>);
    Field f{std::move(key), std::move(doc), b.text(), {}, {}, {}, {}, {}};
    f.get = [member](const P& p) { return nlohmann::json(p.*member); };
    f.read = [member](P& p, const nlohmann::json& j, const std::string& path) {
      if (!j.is_number()) throw Error(path, "expected a number");
      p.*member = j.get<T>();
    };
    f.parse = [member](P& p, std::string_view t, const std::string& path) {
      p.*member = static_cast<T>(paramtext::parseReal(t, path));
    };
    f.check = [member, b](const P& p, const std::string& path) {
      const double v = static_cast<double>(p.*member);
      if (!std::isfinite(v) || !b.contains(v)) paramtext::outOfRange(path, b, v);
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  template <class T>
  ParamTable& integer(std::string key, T P::*member, Bounds b, std::string doc) {
    static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
    Field f{std::move(key), std::move(doc), b.text(), {}, {}, {}, {}, {}};
    f.get = [member](const P& p) { return nlohmann::json(p.*member); };
    f.read = [member](P& p, const nlohmann::json& j, const std::string& path) {
      if (!j.is_number_integer() || (std::is_unsigned_v<T> && !j.is_number_unsigned()))
        throw Error(path, std::is_unsigned_v<T> ? "expected a non-negative integer" : "expected an integer");
      p.*member = j.get<T>();
    };
    f.parse = [member](P& p, std::string_view t, const std::string& path) {
      T v{};
      const char* end = t.data() + t.size();
      const auto r = std::from_chars(t.data(), end, v);
      if (t.empty() || r.ec != std::errc() || r.ptr != end)
        throw Error(path, std::string(std::is_unsigned_v<T> ? "expected a non-negative integer" : "expected an integer") +
                              ", got '" + std::string(t) + "'");
      p.*member = v;
    };
    f.check = [member, b](const P& p, const std::string& path) {
      const double v = static_cast<double>(p.*member);
      if (!b.contains(v)) paramtext::outOfRange(path, b, v);
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  ParamTable& flag(std::string key, bool P::*member, std::string doc) {
    Field f{std::move(key), std::move(doc), "true or false", {}, {}, {}, {}, {}};
    f.get = [member](const P& p) { return nlohmann::json(p.*member); };
    f.read = [member](P& p, const nlohmann::json& j, const std::string& path) {
      if (!j.is_boolean()) throw Error(path, "expected true or false");
      p.*member = j.get<bool>();
    };
    f.parse = [member](P& p, std::string_view t, const std::string& path) { p.*member = paramtext::parseFlag(t, path); };
    f.check = [](const P&, const std::string&) {};
    fields_.push_back(std::move(f));
    return *this;
  }

  template <class E>
  ParamTable& choice(std::string key, E P::*member, std::vector<std::pair<std::string, E>> names, std::string doc) {
    auto shared = std::make_shared<const std::vector<std::pair<std::string, E>>>(std::move(names));
    std::string range;
    for (const auto& n : *shared) range += (range.empty() ? "" : ", ") + n.first;
    Field f{std::move(key), std::move(doc), range, {}, {}, {}, {}, {}};
    f.get = [member, shared](const P& p) {
      for (const auto& [name, v] : *shared)
        if (v == p.*member) return nlohmann::json(name);
      return nlohmann::json(nullptr);
    };
    const auto pick = [member, shared, range](P& p, std::string_view text, const std::string& path) {
      for (const auto& [name, v] : *shared)
        if (name.size() == text.size() && std::equal(name.begin(), name.end(), text.begin(), [](char a, char b) {
              return a == ((b >= 'A' && b <= 'Z') ? static_cast<char>(b - 'A' + 'a') : b);
            })) {
          p.*member = v;
          return;
        }
      throw Error(path, "unknown value '" + std::string(text) + "' (known: " + range + ")");
    };
    f.read = [pick](P& p, const nlohmann::json& j, const std::string& path) {
      if (!j.is_string()) throw Error(path, "expected a name");
      pick(p, j.get_ref<const std::string&>(), path);
    };
    f.parse = pick;
    f.check = [member, shared, range](const P& p, const std::string& path) {
      for (const auto& n : *shared)
        if (n.second == p.*member) return;
      throw Error(path, "must be one of " + range);
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  ParamTable& reals(std::string key, std::vector<float> P::*member, std::size_t minCount, std::size_t maxCount,
                    Bounds each, std::string doc) {
    const std::string range = std::to_string(minCount) + ".." + std::to_string(maxCount) + " values, each " + each.text();
    Field f{std::move(key), std::move(doc), range, {}, {}, {}, {}, {}};
    f.get = [member](const P& p) { return nlohmann::json(p.*member); };
    f.read = [member](P& p, const nlohmann::json& j, const std::string& path) {
      if (!j.is_array()) throw Error(path, "expected a list of numbers");
      std::vector<float> v;
      for (const auto& e : j) {
        if (!e.is_number()) throw Error(path, "expected a list of numbers");
        v.push_back(e.get<float>());
      }
      p.*member = std::move(v);
    };
    f.parse = [member](P& p, std::string_view t, const std::string& path) { p.*member = paramtext::parseReals(t, path); };
    f.check = [member, minCount, maxCount, each](const P& p, const std::string& path) {
      const auto& v = p.*member;
      if (v.size() < minCount || v.size() > maxCount)
        throw Error(path, "need " + std::to_string(minCount) + ".." + std::to_string(maxCount) + " values, got " +
                              std::to_string(v.size()));
      for (float x : v)
        if (!std::isfinite(x) || !each.contains(x)) paramtext::outOfRange(path, each, x);
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  template <class Q>
  ParamTable& nested(std::string key, Q P::*member, const ParamTable<Q>& inner) {
    Field f{key, "", "", {}, {}, {}, {}, {}};
    const ParamTable<Q>* t = &inner;  // tables are function statics: they outlive every use
    f.get = [member, t](const P& p) { return t->toJson(p.*member); };
    f.read = [member, t](P& p, const nlohmann::json& j, const std::string& path) {
      if (!j.is_object()) throw Error(path, "expected an object");
      t->readJsonAt(p.*member, j, path);
    };
    f.check = [member, t](const P& p, const std::string& path) { t->validate(p.*member, path); };
    f.setNested = [member, t](P& p, std::string_view k, std::string_view text, const std::string& path) {
      return t->trySet(p.*member, k, text, path);
    };
    // The enclosing struct's defaults of the member (spreading's superpixels are not
    // segmentation's defaults), not Q{}.
    nestedKeys_.push_back({std::move(key), [t, member](const std::string& prefix, const P& defaults) {
                             std::vector<ParamDoc> out;
                             for (auto d : t->docs(defaults.*member)) {
                               d.key = prefix + "." + d.key;
                               out.push_back(std::move(d));
                             }
                             return out;
                           }});
    fields_.push_back(std::move(f));
    return *this;
  }

  // Any other member type (a list of window sizes, ...): the caller supplies the four conversions.
  ParamTable& custom(std::string key, std::string range, std::string doc, std::function<nlohmann::json(const P&)> get,
                     std::function<void(P&, const nlohmann::json&, const std::string&)> read,
                     std::function<void(P&, std::string_view, const std::string&)> parse,
                     std::function<void(const P&, const std::string&)> check) {
    fields_.push_back({std::move(key), std::move(doc), std::move(range), std::move(get), std::move(read),
                       std::move(parse), std::move(check), {}});
    return *this;
  }

  // A cross-field rule: when !ok(p), throws Error(prefix + "." + key, problem).
  ParamTable& rule(std::string key, std::function<bool(const P&)> ok, std::string problem) {
    rules_.push_back({std::move(key), std::move(ok), std::move(problem)});
    return *this;
  }

  void validate(const P& p, const std::string& prefix) const {
    for (const auto& f : fields_) f.check(p, paramtext::joinPath(prefix, f.key));
    for (const auto& r : rules_)
      if (!r.ok(p)) throw Error(paramtext::joinPath(prefix, r.key), r.problem);
  }

  nlohmann::json toJson(const P& p) const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& f : fields_) j[f.key] = f.get(p);
    return j;
  }

  nlohmann::json toFlatJson(const P& p) const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& f : fields_) {
      if (!f.setNested) {
        j[f.key] = f.get(p);
        continue;
      }
      // Nested tables give objects (their custom and list fields give arrays), so every object
      // below a nested field is a table level.
      const std::function<void(const std::string&, const nlohmann::json&)> flatten = [&](const std::string& key,
                                                                                       const nlohmann::json& v) {
        if (!v.is_object()) {
          j[key] = v;
          return;
        }
        for (const auto& [k, inner] : v.items()) flatten(key + "." + k, inner);
      };
      flatten(f.key, f.get(p));
    }
    return j;
  }

  ParamTable only(const std::vector<std::string>& keys) const {
    const auto wanted = [&keys](const std::string& k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
    ParamTable out;
    for (const auto& f : fields_)
      if (wanted(f.key)) out.fields_.push_back(f);
    for (const auto& r : rules_)
      if (wanted(r.key)) out.rules_.push_back(r);
    for (const auto& n : nestedKeys_)
      if (wanted(n.first)) out.nestedKeys_.push_back(n);
    return out;
  }

  // `subject` names the document in errors about its shape; field errors name the field's path.
  void readJson(P& p, const nlohmann::json& j, const std::string& prefix) const {
    if (!j.is_object()) throw Error(prefix, "expected an object of parameters");
    readJsonAt(p, j, prefix);
  }

  void set(P& p, std::string_view key, std::string_view text, const std::string& prefix) const {
    if (trySet(p, key, text, prefix)) return;
    std::string known;
    for (const auto& k : keys()) known += (known.empty() ? "" : ", ") + k;
    throw Error(paramtext::joinPath(prefix, std::string(key)), "unknown parameter (known: " + known + ")");
  }

  // One entry per leaf field of `defaults`, nested ones with dotted keys.
  std::vector<ParamDoc> docs(const P& defaults) const {
    std::vector<ParamDoc> out;
    for (const auto& f : fields_) {
      if (f.setNested) {
        for (const auto& n : nestedKeys_)
          if (n.first == f.key)
            for (auto d : n.second(f.key, defaults)) out.push_back(std::move(d));
        continue;
      }
      out.push_back({f.key, paramtext::display(f.get(defaults)), f.range, f.doc});
    }
    return out;
  }

  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    for (const auto& d : docs(P{})) out.push_back(d.key);
    return out;
  }

  std::string helpText(const std::string& prefix) const {
    std::string s;
    for (const auto& d : docs(P{}))
      s += "  " + paramtext::joinPath(prefix, d.key) + " = " + d.defaultValue + "  (" + d.range + ")  " + d.doc + "\n";
    return s;
  }

  std::string markdownTable(const std::string& prefix) const {
    std::string s = "| key | default | range | meaning |\n|---|---|---|---|\n";
    for (const auto& d : docs(P{}))
      s += "| `" + paramtext::joinPath(prefix, d.key) + "` | " + d.defaultValue + " | " + d.range + " | " + d.doc + " |\n";
    return s;
  }

  // Implementation pieces shared with enclosing tables.
  void readJsonAt(P& p, const nlohmann::json& j, const std::string& prefix) const {
    for (const auto& [key, value] : j.items()) {
      const Field* f = find(key);
      if (!f) {
        // "a.b": v reads as "a": {"b": v} when a is a nested table.
        const std::size_t dot = key.find('.');
        const Field* outer = dot == std::string::npos ? nullptr : find(key.substr(0, dot));
        if (!outer || !outer->setNested) throw Error(paramtext::joinPath(prefix, key), "unknown parameter");
        outer->read(p, nlohmann::json{{key.substr(dot + 1), value}}, paramtext::joinPath(prefix, key.substr(0, dot)));
        continue;
      }
      f->read(p, value, paramtext::joinPath(prefix, key));
    }
  }
  bool trySet(P& p, std::string_view key, std::string_view text, const std::string& prefix) const {
    for (const auto& f : fields_) {
      if (f.setNested) {
        if (key.size() > f.key.size() && key.substr(0, f.key.size()) == f.key && key[f.key.size()] == '.' &&
            f.setNested(p, key.substr(f.key.size() + 1), text, paramtext::joinPath(prefix, f.key)))
          return true;
        continue;
      }
      if (key == f.key) {
        f.parse(p, text, paramtext::joinPath(prefix, f.key));
        return true;
      }
    }
    return false;
  }

 private:
  const Field* find(std::string_view key) const {
    for (const auto& f : fields_)
      if (f.key == key) return &f;
    return nullptr;
  }
  struct Rule {
    std::string key;
    std::function<bool(const P&)> ok;
    std::string problem;
  };
  std::vector<Field> fields_;
  std::vector<Rule> rules_;
  std::vector<std::pair<std::string, std::function<std::vector<ParamDoc>(const std::string&, const P&)>>> nestedKeys_;
};

}  // namespace sylva
