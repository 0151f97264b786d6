// What one field of a config or output struct means: its SI unit, the values it may take and a
// one-line description. Field lists pass one with every leaf, `v("kp", c.kp, FieldInfo{...})`, so
// that validation, YAML parsing, key tables, database columns and output headers read one list.
#pragma once

#include <limits>

namespace stairlab {

// The values a field may take. Numbers (integers too): an interval whose ends are open or closed
// (values are always finite). Names: checked against the robot model or the file system where
// validated. Choice: a string among `choices`, written "a|b|c". Enums (NamedEnum) are Any: their
// parser already refuses other names.
struct Domain {
  enum class Kind { Any, Interval, FrameName, JointNames, FilePath, Choice };
  Kind kind = Kind::Any;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;
  const char* choices = "";
};

constexpr double kInf = std::numeric_limits<double>::infinity();

// [lo, hi]
constexpr Domain interval(double lo, double hi) { return {Domain::Kind::Interval, lo, hi, false, false}; }
// [0, hi]
constexpr Domain nonNegative(double hi = kInf) { return interval(0.0, hi); }
// (0, hi]
constexpr Domain positive(double hi = kInf) { return {Domain::Kind::Interval, 0.0, hi, true, false}; }
// (0, 1]
constexpr Domain fraction() { return positive(1.0); }
// (lo, hi]
constexpr Domain aboveUpTo(double lo, double hi) { return {Domain::Kind::Interval, lo, hi, true, false}; }
// [0, 1)
constexpr Domain unitIntervalOpenAbove() { return {Domain::Kind::Interval, 0.0, 1.0, false, true}; }
constexpr Domain frameName() { return {Domain::Kind::FrameName}; }
constexpr Domain jointNames() { return {Domain::Kind::JointNames}; }
constexpr Domain filePath() { return {Domain::Kind::FilePath}; }
// "stairs|flat"
constexpr Domain oneOf(const char* choices) { return {Domain::Kind::Choice, -kInf, kInf, false, false, choices}; }
// Any value of the field's type (seeds, enums).
constexpr Domain anyValue() { return {}; }

struct FieldInfo {
  const char* unit = "";  // SI unit: "m", "s", "N/m", "1/s", "1" (dimensionless); "" for text and names
  Domain domain;
  const char* doc = "";
  bool wall_clock = false;  // an output that measures the machine (wall time), never bit-identical
};

// FieldInfo{unit, domain, doc, kWallClock}: a timing output, skipped where runs are compared.
constexpr bool kWallClock = true;

}  // namespace stairlab
