// Field-list-driven checks of values against their FieldInfo domains, and the text of a value as
// messages, result files and overrides write it. Names that need the robot model or the file system
// (frames, joints, files) are checked by validateExperiment (ExperimentValidation.h).
#pragma once

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "runner/common/Json.h"
#include "runner/experiment/YamlConfig.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

// A leaf's value as text: numbers shortest round-trip, enums by name, lists as [a, "b c"], maps
// in YAML's flow style ({} when empty).
template <class T>
std::string fieldText(const T& value) {
  if constexpr (std::is_same_v<T, bool>) return value ? "true" : "false";
  else if constexpr (std::is_same_v<T, YamlMap>) {
    if (!value.node || value.node.IsNull() || value.node.size() == 0) return "{}";
    YAML::Emitter emitter;
    emitter << YAML::Flow << value.node;
    return emitter.c_str();
  }
  else if constexpr (std::is_integral_v<T>) return std::to_string(value);
  else if constexpr (std::is_floating_point_v<T>) return jsonNumber(value);
  else if constexpr (NamedEnum<T>) return toString(value);
  else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    std::string text = "[";
    for (size_t i = 0; i < value.size(); ++i) text += (i ? ", " : "") + jsonString(value[i]);
    return text + "]";
  } else return value;
}

// The type name of a leaf for key tables: number, integer, bool, name, text, list, map.
template <class T>
const char* fieldTypeName() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_same_v<T, YamlMap>) return "map";
  else if constexpr (std::is_integral_v<T>) return "integer";
  else if constexpr (std::is_floating_point_v<T>) return "number";
  else if constexpr (NamedEnum<T>) return "name";
  else if constexpr (std::is_same_v<T, std::vector<std::string>>) return "list";
  else return "text";
}

// The domain in words: "[0, 500] 1/s", "(0, 1]", "> 0 N/m", "'stairs' or 'flat'", "a model frame".
std::string describeDomain(const Domain& domain, const char* unit = "");

// Whether `value` lies in `domain` (names always do here: see the header comment).
bool inDomain(double value, const Domain& domain);
bool inDomain(const std::string& value, const Domain& domain);

// "" when the leaf's value lies in its domain, else what was expected ("a number in [0, 500] 1/s").
template <class T>
std::string domainViolation(const T& value, const FieldInfo& info) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (info.domain.kind != Domain::Kind::Interval || inDomain(static_cast<double>(value), info.domain)) return "";
    return std::string(std::is_integral_v<T> ? "an integer" : "a number") + " in " + describeDomain(info.domain, info.unit);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (info.domain.kind != Domain::Kind::Choice || inDomain(value, info.domain)) return "";
    return describeDomain(info.domain);
  } else {
    return "";
  }
}

// Throws YamlConfigError "ORIGIN: key 'K': expected FORM, got V" for the first leaf of `config`
// outside its domain; origin_of(key) names the file (or "command line") that set it.
template <class Config, class OriginOf>
void checkDomains(Config& config, const std::string& prefix, OriginOf&& origin_of) {
  visitLeaves(config, prefix, [&](const std::string& key, const auto& value, const FieldInfo& info) {
    if (const std::string expected = domainViolation(value, info); !expected.empty())
      throw YamlConfigError(origin_of(key) + ": key '" + key + "': expected " + expected + ", got " + fieldText(value));
  });
}

}  // namespace stairlab
