// Helpers for the frame-dataset tests: the message of the sylva::Error a call throws.
#pragma once

#include <functional>
#include <string>

#include "sylva/core/error.hpp"

namespace sylva::test {

// what() of the sylva::Error that f throws, or "" when it throws none.
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace sylva::test
