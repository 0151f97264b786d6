#include "runner/common/CommandLineNumber.h"

#include <cmath>
#include <string>

#include "runner/common/OutputFields.h"

namespace stairlab {
namespace {

bool inDomain(double value, const Domain& domain) {
  const bool below = domain.min_open ? !(value > domain.min) : !(value >= domain.min);
  const bool above = domain.max_open ? !(value < domain.max) : !(value <= domain.max);
  return std::isfinite(value) && !below && !above;
}

}  // namespace

void requireInRange(const char* option, double value, const Domain& domain, const char* unit, const char* note) {
  if (inDomain(value, domain)) return;
  throw CommandLineError(std::string("command line: option '") + option + "': expected a number in " + domainText(domain) +
                         " " + unit + note + ", got " + printedValue(value));
}

void requireWallClockSeconds(const char* option, double value, const char* note) {
  if (inDomain(value, positive(kMaxWallClock_s))) return;
  throw CommandLineError(std::string("command line: option '") + option +
                         "': expected a positive finite number of seconds, at most " + printedValue(kMaxWallClock_s) +
                         " (a week)" + note + ", got " + printedValue(value));
}

}  // namespace stairlab
