#include "sylva/core/band.hpp"
#include "sylva/core/text.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace sylva {

std::string_view bandName(Band band) noexcept {
  switch (band) {
    case Band::Red: return "red";
    case Band::Green: return "green";
    case Band::Blue: return "blue";
    case Band::Nir: return "nir";
  }
  return "unknown";
}

std::optional<Band> parseBand(std::string_view name) noexcept {
  const std::string lower = toLowerAscii(name);
  if (lower == "red" || lower == "r") return Band::Red;
  if (lower == "green" || lower == "g") return Band::Green;
  if (lower == "blue" || lower == "b") return Band::Blue;
  if (lower == "nir" || lower == "n" || lower == "nearinfrared" || lower == "near-infrared")
    return Band::Nir;
  return std::nullopt;
}

}  // namespace sylva
