// Internal helpers shared by the metric and report code of sylva::eval (not installed).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include <nlohmann/json.hpp>

namespace sylva::eval::detail {

// A ratio whose denominator is zero is undefined, not 0 or 1: NaN lets the report say so (null).
inline double ratioOrNaN(std::uint64_t num, std::uint64_t den) noexcept {
  return den == 0 ? std::numeric_limits<double>::quiet_NaN()
                  : static_cast<double>(num) / static_cast<double>(den);
}

// JSON has no NaN: undefined metrics are written as null.
inline nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace sylva::eval::detail
