// Domain checks shared by the config structs' validate() functions: a bad value throws
// std::invalid_argument "validate: field = value", which loaders turn into file/key messages.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {

inline void requireNonNegative(const char* field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("validate: ") + field + " = " + std::to_string(value));
}

inline void requirePositive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("validate: ") + field + " = " + std::to_string(value));
}

}  // namespace stairlab
