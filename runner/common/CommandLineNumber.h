// Numbers given as command-line options, checked before anything runs or is written. A refusal is
// one line "command line: option '--x': expected <form>, got <value>" (exit 2): NaN and the
// infinities (CLI11 reads "1e400" as inf) never pass.
#pragma once

#include <stdexcept>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

class CommandLineError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A wall-clock limit or period (--run-timeout, --timeout, --poll) is at most a week: beyond, a
// typo (and past 292 years a deadline overflows std::chrono's nanosecond clocks).
inline constexpr double kMaxWallClock_s = 7 * 24 * 3600.0;

// `value` in `domain`, e.g. "expected a number in (0, 3600] s, got 0"; `note` follows the unit.
void requireInRange(const char* option, double value, const Domain& domain, const char* unit, const char* note = "");

// A positive finite number of seconds, at most kMaxWallClock_s; `note` follows the form, e.g.
// " (0: the default)" where the caller lets 0 through.
void requireWallClockSeconds(const char* option, double value, const char* note = "");

// Parallel runs (--jobs of sweep and tune): 0 for one per core, else at most kJobsPerCore per
// core (each run is a process with its own simulation: more only thrash the machine).
inline constexpr int kJobsPerCore = 4;
void requireJobCount(const char* option, int jobs);

}  // namespace stairlab
