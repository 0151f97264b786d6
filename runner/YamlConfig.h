// Fills config structs from YAML through their visitFields() lists: the one place where config is
// parsed. Unknown keys and ill-typed values throw std::invalid_argument with a one-line message
// naming the file, the full key and the expected form.
#pragma once

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <yaml-cpp/yaml.h>

namespace stairlab {

class YamlConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

namespace yaml_detail {

template <class T>
const char* expectedForm() {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else if constexpr (std::is_floating_point_v<T>) return "a finite number";
  else return "a string";
}

template <class T>
void parseScalar(const YAML::Node& node, T& out, const std::string& source, const std::string& key) {
  auto fail = [&]() {
    const std::string text = node.IsScalar() ? "'" + node.Scalar() + "'" : "a " + std::string(node.IsMap() ? "map" : "list");
    throw YamlConfigError(source + ": key '" + key + "': expected " + expectedForm<T>() + ", got " + text);
  };
  if (!node.IsScalar()) fail();
  try {
    if constexpr (std::is_same_v<T, std::string>) {
      out = node.Scalar();
    } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      // yaml-cpp accepts "1.5" for int by truncation in some versions: insist on an integer.
      const double value = node.as<double>();
      if (value != std::floor(value)) fail();
      out = node.as<T>();
    } else {
      out = node.as<T>();
      if constexpr (std::is_floating_point_v<T>)
        if (!std::isfinite(out)) fail();
    }
  } catch (const YAML::Exception&) {
    fail();
  }
}

}  // namespace yaml_detail

// Reads the keys of `node` (a map) into `config`. `prefix` is the dotted section ("scene") used in
// error messages. Keys absent from `node` keep their defaults.
template <class Config>
void readYaml(const YAML::Node& node, Config& config, const std::string& source, const std::string& prefix) {
  if (!node || node.IsNull()) return;
  const std::string where = prefix.empty() ? "" : prefix + ".";
  if (!node.IsMap()) throw YamlConfigError(source + ": key '" + prefix + "': expected a map of keys");
  std::set<std::string> known;
  visitFields(config, [&](const char* key, auto& field) {
    known.insert(key);
    const YAML::Node child = node[key];
    if (child) yaml_detail::parseScalar(child, field, source, where + key);
  });
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw YamlConfigError(source + ": unknown key '" + where + key + "' (expected one of: " + list + ")");
    }
  }
}

// Loads a YAML file; a missing file or a syntax error throws a one-line YamlConfigError.
YAML::Node loadYamlFile(const std::string& path);

}  // namespace stairlab
