// Small text helpers shared by every parser of the library and the CLI.
//
// Contract
// - toLowerAscii(s): a copy of s with the ASCII letters A-Z lowered; other bytes (UTF-8 included)
//   unchanged. Option values, names and extensions are compared case-insensitively through it,
//   independent of the C locale.
// - equalsIgnoreCase(a, b) / endsWithIgnoreCase(s, suffix): the same comparison without a copy.
#pragma once

#include <string>
#include <string_view>

namespace sylva {

constexpr char toLowerAscii(char c) noexcept { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

inline std::string toLowerAscii(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = toLowerAscii(c);
  return out;
}

constexpr bool equalsIgnoreCase(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (toLowerAscii(a[i]) != toLowerAscii(b[i])) return false;
  return true;
}

constexpr bool endsWithIgnoreCase(std::string_view s, std::string_view suffix) noexcept {
  return s.size() >= suffix.size() && equalsIgnoreCase(s.substr(s.size() - suffix.size()), suffix);
}

}  // namespace sylva
