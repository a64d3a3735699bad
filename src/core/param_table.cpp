// Text parsing and range text of the parameter tables. Contract: include/sylva/core/param_table.hpp.
#include "sylva/core/param_table.hpp"

#include <charconv>
#include <cstdio>

#include "sylva/core/text.hpp"

namespace sylva {

namespace {
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

bool Bounds::contains(double v) const noexcept {
  if (loOpen ? !(v > lo) : !(v >= lo)) return false;
  if (hiOpen ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Bounds::text() const {
  const bool hasLo = std::isfinite(lo), hasHi = std::isfinite(hi);
  if (!hasLo && !hasHi) return "any";
  if (!hasHi) return (loOpen ? "> " : ">= ") + number(lo);
  if (!hasLo) return (hiOpen ? "< " : "<= ") + number(hi);
  return std::string(loOpen ? "(" : "[") + number(lo) + ", " + number(hi) + (hiOpen ? ")" : "]");
}

namespace paramtext {

std::string joinPath(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

void outOfRange(const std::string& path, const Bounds& b, double v) {
  throw Error(path, "must be " + (b.text() == "any" ? std::string("finite") : b.text()) + ", got " + number(v));
}

std::string display(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return number(v.get<double>());
  if (v.is_array()) {
    std::string s;
    for (const auto& e : v) s += (s.empty() ? "" : ", ") + (e.is_array() ? "[" + display(e) + "]" : display(e));
    return s.empty() ? "(none)" : s;
  }
  return v.dump();
}

double parseReal(std::string_view text, const std::string& path) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
    throw Error(path, "expected a finite number, got '" + std::string(text) + "'");
  return v;
}

int parseInteger(std::string_view text, const std::string& path) {
  int v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end)
    throw Error(path, "expected an integer, got '" + std::string(text) + "'");
  return v;
}

bool parseFlag(std::string_view text, const std::string& path) {
  const std::string s = toLowerAscii(text);
  if (s == "true" || s == "1" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return false;
  throw Error(path, "expected true or false, got '" + std::string(text) + "'");
}

std::vector<float> parseReals(std::string_view text, const std::string& path) {
  std::vector<float> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    std::string_view item = text.substr(pos, comma - pos);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (!item.empty() || comma < text.size()) out.push_back(static_cast<float>(parseReal(item, path)));
    pos = comma + 1;
  }
  return out;
}

}  // namespace paramtext
}  // namespace sylva
