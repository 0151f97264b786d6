// Fills config structs from YAML through their visitFields() lists: the one place where config is
// parsed. A visited field is a leaf (bool, integer, double, string, a named enum, a list of
// strings) or a nested struct with its own visitFields (a YAML map under the field's key). Unknown
// keys and ill-typed values throw YamlConfigError with a one-line message naming the file, the
// full dotted key and the expected form.
#pragma once

#include <cmath>
#include <concepts>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

class YamlConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A key whose value is an open-ended map read by the section that owns it (sweep.parameters,
// tune.variables, tune.objective.scenes): readYaml keeps the map as written (nothing or a map,
// else an error), the owner checks its entries, and key tables give it one row.
struct YamlMap {
  YAML::Node node;  // null when absent
};

// The most items a config list takes (robot.locked_joints, simulation.plant.pushes): checked
// before the list is built, and the bound of growListFor.
inline constexpr size_t kMaxConfigListItems = 1000;

namespace yaml_detail {

struct NoopVisitor {
  template <class Field, class... Info>
  void operator()(const char*, Field&, const Info&...) const {}
};

// The field's description when its list gives one, else an empty one.
inline const FieldInfo& infoOf() {
  static const FieldInfo none{};
  return none;
}
inline const FieldInfo& infoOf(const FieldInfo& info) { return info; }

}  // namespace yaml_detail

// A struct with a field list `visitFields(config, visitor)`, found by argument-dependent lookup.
template <class T>
concept HasFieldList = std::is_class_v<T> && requires(T& config) { visitFields(config, yaml_detail::NoopVisitor{}); };

// A list of structs with field lists (a YAML sequence of maps), e.g. simulation.plant.pushes.
template <class T>
concept FieldListSequence = requires { typename T::value_type; } &&
                            std::is_same_v<T, std::vector<typename T::value_type>> && HasFieldList<typename T::value_type>;

// An enum with `bool parse(std::string_view, E&)` and `const char* toString(E)` beside it.
template <class T>
concept NamedEnum = std::is_enum_v<T> && requires(std::string_view text, T& value) {
  { parse(text, value) } -> std::same_as<bool>;
  { toString(value) } -> std::convertible_to<const char*>;
};

namespace yaml_detail {

// Names of a NamedEnum's values: every value among the first 64 whose name parses back to it.
template <NamedEnum T>
std::string enumNames() {
  std::string names;
  using Underlying = std::underlying_type_t<T>;
  for (int i = 0; i < 64; ++i) {
    const T value = static_cast<T>(static_cast<Underlying>(i));
    const char* name = toString(value);
    T parsed{};
    if (name != nullptr && parse(name, parsed) && parsed == value)
      names += (names.empty() ? "'" : ", '") + std::string(name) + "'";
  }
  return names;
}

template <class T>
std::string expectedForm() {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  else if constexpr (std::is_unsigned_v<T>) return "a non-negative integer";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else if constexpr (std::is_floating_point_v<T>) return "a finite number";
  else if constexpr (NamedEnum<T>) {
    const std::string names = enumNames<T>();
    return names.empty() ? "a name such as '" + std::string(toString(T{})) + "'" : "one of " + names;
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) return "a list of strings such as [a, b]";
  else if constexpr (std::is_same_v<T, YamlMap>) return "a map";
  else return "a string";
}

inline std::string describeNode(const YAML::Node& node) {
  if (!node || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  return node.IsMap() ? "a map" : "a list";
}

template <class T>
[[noreturn]] void failParse(const YAML::Node& node, const std::string& source, const std::string& key) {
  throw YamlConfigError(source + ": key '" + key + "': expected " + expectedForm<T>() + ", got " + describeNode(node));
}

// A list of at most kMaxConfigListItems, before anything is built from it.
inline void requireListSize(const YAML::Node& node, const std::string& source, const std::string& key) {
  if (node.size() > kMaxConfigListItems)
    throw YamlConfigError(source + ": key '" + key + "': expected a list of at most " + std::to_string(kMaxConfigListItems) +
                          " items, got " + std::to_string(node.size()));
}

// Parses one leaf field of type T from `node`; `key` is the full dotted key for messages.
template <class T>
void parseScalar(const YAML::Node& node, T& out, const std::string& source, const std::string& key) {
  if constexpr (std::is_same_v<T, YamlMap>) {
    if (node.IsNull()) out.node = YAML::Node();
    else if (node.IsMap()) out.node = YAML::Clone(node);
    else failParse<T>(node, source, key);
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    if (!node.IsSequence()) failParse<T>(node, source, key);
    requireListSize(node, source, key);
    std::vector<std::string> items;
    for (const auto& item : node) {
      if (!item.IsScalar()) failParse<T>(node, source, key);
      items.push_back(item.Scalar());
    }
    out = std::move(items);
  } else {
    if (!node.IsScalar()) failParse<T>(node, source, key);
    if constexpr (std::is_same_v<T, std::string>) {
      out = node.Scalar();
    } else if constexpr (NamedEnum<T>) {
      if (!parse(node.Scalar(), out)) failParse<T>(node, source, key);
    } else {
      try {
        if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
          // yaml-cpp accepts "1.5" for int by truncation in some versions: insist on an integer.
          const double value = node.as<double>();
          if (value != std::floor(value)) failParse<T>(node, source, key);
          if (std::is_unsigned_v<T> && (value < 0 || node.Scalar().find('-') != std::string::npos))
            failParse<T>(node, source, key);
          out = node.as<T>();
        } else {
          T value = node.as<T>();
          if constexpr (std::is_floating_point_v<T>) {
            if (!std::isfinite(value)) failParse<T>(node, source, key);
            if (value == 0) value = 0;  // -0 is 0: one config, one hash
          }
          out = value;
        }
      } catch (const YAML::Exception&) {
        failParse<T>(node, source, key);
      }
    }
  }
}

inline std::string joinKey(const std::string& prefix, const char* key) {
  return prefix.empty() ? std::string(key) : prefix + "." + key;
}

}  // namespace yaml_detail

// Reads the keys of `node` (a map) into `config`. `prefix` is the dotted section ("scene") used in
// error messages; nested structs read the map under their key with prefix "scene.sub". Keys
// absent from `node` keep their defaults.
template <class Config>
void readYaml(const YAML::Node& node, Config& config, const std::string& source, const std::string& prefix) {
  if (!node || node.IsNull()) return;
  if (!node.IsMap()) throw YamlConfigError(source + ": key '" + prefix + "': expected a map of keys, got " +
                                           yaml_detail::describeNode(node));
  std::set<std::string> known;
  visitFields(config, [&](const char* key, auto& field, const auto&...) {
    known.insert(key);
    const YAML::Node child = node[key];
    if (!child) return;
    using Field = std::decay_t<decltype(field)>;
    if constexpr (HasFieldList<Field>) {
      readYaml(child, field, source, yaml_detail::joinKey(prefix, key));
    } else if constexpr (FieldListSequence<Field>) {
      const std::string list_key = yaml_detail::joinKey(prefix, key);
      if (!child.IsSequence())
        throw YamlConfigError(source + ": key '" + list_key + "': expected a list of maps, got " +
                              yaml_detail::describeNode(child));
      yaml_detail::requireListSize(child, source, list_key);
      Field items(child.size());
      for (size_t i = 0; i < child.size(); ++i) readYaml(child[i], items[i], source, list_key + "." + std::to_string(i));
      field = std::move(items);
    } else {
      yaml_detail::parseScalar(child, field, source, yaml_detail::joinKey(prefix, key));
    }
  });
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw YamlConfigError(source + ": unknown key '" + (prefix.empty() ? key : prefix + "." + key) +
                            "' (expected one of: " + list + ")");
    }
  }
}

namespace yaml_detail {
template <class Config, class F>
bool visitLeafAtImpl(Config& config, int& countdown, F& f) {
  bool done = false;
  visitFields(config, [&](const char*, auto& field, const auto&... info) {
    if (done) return;
    using Field = std::decay_t<decltype(field)>;
    if constexpr (HasFieldList<Field>) {
      done = visitLeafAtImpl(field, countdown, f);
    } else if constexpr (FieldListSequence<Field>) {  // as visitLeaves: each element's leaves
      for (size_t i = 0; i < field.size() && !done; ++i) done = visitLeafAtImpl(field[i], countdown, f);
    } else if (countdown-- == 0) {
      f(field, infoOf(info...));
      done = true;
    }
  });
  return done;
}
}  // namespace yaml_detail

// Calls f(dotted_key, field, info) for every leaf of `config`, descending into nested structs and
// into each element of a list of structs ("simulation.plant.pushes.0.time_s"), in visit order;
// `info` is the leaf's FieldInfo (empty when its list gives none). `prefix` is
// prepended to every key ("stabilizer" gives "stabilizer.dcm.kp").
template <class Config, class F>
void visitLeaves(Config& config, const std::string& prefix, F&& f) {
  visitFields(config, [&](const char* key, auto& field, const auto&... info) {
    using Field = std::decay_t<decltype(field)>;
    if constexpr (HasFieldList<Field>) {
      visitLeaves(field, yaml_detail::joinKey(prefix, key), f);
    } else if constexpr (FieldListSequence<Field>) {
      for (size_t i = 0; i < field.size(); ++i)
        visitLeaves(field[i], yaml_detail::joinKey(prefix, key) + "." + std::to_string(i), f);
    } else {
      f(yaml_detail::joinKey(prefix, key), field, yaml_detail::infoOf(info...));
    }
  });
}

// Makes room for an override of a list element's leaf ("simulation.plant.pushes.1.time_s", as
// resolved configs write them): grows the list the key names so that it holds that element (new
// elements at their defaults; at most kMaxConfigListItems). True when a list grew.
template <class Config>
bool growListFor(Config& config, const std::string& prefix, const std::string& key) {
  bool grown = false;
  visitFields(config, [&](const char* name, auto& field, const auto&...) {
    using Field = std::decay_t<decltype(field)>;
    const std::string k = yaml_detail::joinKey(prefix, name);
    if (grown || key.rfind(k + ".", 0) != 0) return;
    if constexpr (HasFieldList<Field>) {
      grown = growListFor(field, k, key);
    } else if constexpr (FieldListSequence<Field>) {
      const std::string rest = key.substr(k.size() + 1);
      const size_t dot = rest.find('.');
      const std::string index = rest.substr(0, dot);
      if (dot == std::string::npos || index.empty() || index.size() > 4 ||
          index.find_first_not_of("0123456789") != std::string::npos)
        return;
      const size_t i = std::stoul(index);
      if (i >= kMaxConfigListItems) return;
      if (i >= field.size()) {
        field.resize(i + 1);
        grown = true;
      }
    }
  });
  return grown;
}

// Calls f(field, info) for the leaf at position `index` of `config` in visitLeaves order, without
// building keys (cheap enough per sweep point); false when there is no such leaf.
template <class Config, class F>
bool visitLeafAt(Config& config, int index, F&& f) {
  int countdown = index;
  return yaml_detail::visitLeafAtImpl(config, countdown, f);
}

// Loads a YAML file within the bounds of BoundedYaml.h (size, nodes, depth, one document, no alias
// cycle); a missing file, a syntax error, a bound crossed or a key given twice in one map throws a
// one-line YamlConfigError. `prefix` ("scene" for a scene file) is prepended to keys in messages.
YAML::Node loadYamlFile(const std::string& path, const std::string& prefix = "");

}  // namespace stairlab
