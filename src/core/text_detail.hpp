// Kept for src/vegetation/spreading_params.cpp only (owned by the spreading work, which switches
// to the public "sylva/core/text.hpp" when it is next edited); new code includes that header.
#pragma once

#include "sylva/core/text.hpp"

namespace sylva::detail {
using sylva::toLowerAscii;
}  // namespace sylva::detail
