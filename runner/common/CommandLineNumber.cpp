#include "runner/common/CommandLineNumber.h"

#include <unistd.h>

#include <algorithm>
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

void requireJobCount(const char* option, int jobs) {
  const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
  const long most = kJobsPerCore * cores;
  if (jobs >= 0 && jobs <= most) return;
  throw CommandLineError(std::string("command line: option '") + option + "': expected a count in [0, " +
                         std::to_string(most) + "] (0: one per core; at most " + std::to_string(kJobsPerCore) +
                         " per core, " + std::to_string(cores) + " cores here), got " + std::to_string(jobs));
}

}  // namespace stairlab
