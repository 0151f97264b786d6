#include "runner/sweep/SweepSpec.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <type_traits>
#include <unordered_map>

#include <yaml-cpp/yaml.h>

#include "runner/experiment/BoundedYaml.h"
#include "runner/experiment/ExperimentValidation.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/SceneDerivation.h"

#include "runner/common/JoinWords.h"
#include "runner/common/Json.h"
#include "runner/experiment/YamlConfig.h"

namespace stairlab {
namespace {

constexpr const char* kCommandLine = "command line";
constexpr size_t kMaxValues = 100000;   // per axis
constexpr size_t kMaxPoints = 1000000;  // per sweep, before replicates
constexpr size_t kMaxRuns = 1000000;    // per sweep, replicates included

[[noreturn]] void fail(const std::string& origin, const std::string& message) {
  throw YamlConfigError(origin + ": " + message);
}

// How a key's values are written: numbers are canonicalized, text is kept, string lists are one value.
enum class Kind { kNumber, kText, kStringList };

const std::map<std::string, Kind>& keyKinds() {
  static const std::map<std::string, Kind> kinds = [] {
    ExperimentConfig config;
    std::map<std::string, Kind> out{{"scene.file", Kind::kText}};
    visitLeaves(config, "", [&](const std::string& key, auto& field, const FieldInfo&) {
      using T = std::decay_t<decltype(field)>;
      if constexpr (std::is_same_v<T, bool>) out[key] = Kind::kText;
      else if constexpr (std::is_integral_v<T> || std::is_floating_point_v<T>) out[key] = Kind::kNumber;
      else if constexpr (std::is_same_v<T, std::vector<std::string>>) out[key] = Kind::kStringList;
      else out[key] = Kind::kText;
    });
    return out;
  }();
  return kinds;
}

Kind kindOf(const std::string& key) {
  const auto it = keyKinds().find(key);
  return it == keyKinds().end() ? Kind::kText : it->second;
}

std::string trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(" \t") - begin + 1);
}

// A finite number written in full (no trailing characters).
bool parseNumber(const std::string& text, double& out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  const double value = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(value)) return false;
  out = value == 0 ? 0.0 : value;  // -0 is 0: one override text, one config
  return true;
}

// Removes float noise from a computed grid value (0.1 + 0.05 = 0.15000000000000002 -> 0.15).
double round15(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.15g", value);
  return std::strtod(buffer, nullptr);
}

std::string canonical(const std::string& key, const std::string& text) {
  double value = 0;
  if (kindOf(key) == Kind::kNumber && parseNumber(text, value)) return jsonNumber(value);
  return trim(text);
}

std::string parameterLabel(const std::string& key) { return "sweep parameter '" + key + "'"; }

// An axis of at most kMaxValues values, checked on the count before any value is built.
void requireValueCount(size_t count, const std::string& key, const std::string& origin) {
  if (count > kMaxValues)
    throw YamlConfigError(origin + ": " + parameterLabel(key) + ": expected at most " + std::to_string(kMaxValues) +
                          " values, got " + std::to_string(count));
}

// A sweep axis: a list of values, or a sampled interval (random and lhs modes), taken by one key
// or by tied keys ("a+b": every key of the axis takes the same value at each point).
struct Axis {
  std::string key;                // as written: "a" or "a+b", naming the axis in messages
  std::vector<std::string> keys;  // the experiment keys it sets, in the order written
  std::string origin;             // experiment file or "command line"
  std::vector<std::string> values;
  bool sampled = false;
  double low = 0, high = 0;
  bool log = false;
};

// "name(a, b, c)" -> the argument texts; false when `text` is not a call of `name`.
bool parseCall(const std::string& text, const std::string& name, std::vector<std::string>& args) {
  if (text.rfind(name, 0) != 0) return false;
  const std::string rest = trim(text.substr(name.size()));
  if (rest.empty() || rest.front() != '(') return false;
  args.clear();
  if (rest.back() != ')') return true;  // no arguments: reported as malformed
  const std::string inner = rest.substr(1, rest.size() - 2);
  size_t start = 0;
  for (size_t comma; (comma = inner.find(',', start)) != std::string::npos; start = comma + 1)
    args.push_back(trim(inner.substr(start, comma - start)));
  args.push_back(trim(inner.substr(start)));
  return true;
}

bool isCall(const std::string& text) {
  std::vector<std::string> args;
  for (const char* name : {"range", "linspace", "logspace"})
    if (parseCall(trim(text), name, args)) return true;
  return false;
}

std::vector<std::string> rangeValues(const std::string& key, const std::string& origin, const std::string& text,
                                     const std::vector<std::string>& args) {
  const std::string where = origin + ": " + parameterLabel(key) + ": ";
  double a = 0, b = 0, step = 0;
  if (args.size() != 3 || !parseNumber(args[0], a) || !parseNumber(args[1], b) || !parseNumber(args[2], step))
    throw YamlConfigError(where + "malformed '" + text + "': expected range(start, stop, step) with three numbers");
  if (step == 0) throw YamlConfigError(where + "'" + text + "': expected a non-zero step");
  std::vector<std::string> values;
  for (size_t k = 0;; ++k) {
    const double v = round15(a + static_cast<double>(k) * step);
    if (step > 0 ? !(v < b) : !(v > b)) break;
    if (values.size() == kMaxValues)
      throw YamlConfigError(where + "'" + text + "': expected at most " + std::to_string(kMaxValues) + " values");
    values.push_back(jsonNumber(v));
  }
  if (values.empty())
    throw YamlConfigError(where + "'" + text + "' is empty: expected a step whose sign goes from start toward stop " +
                          "(stop is excluded)");
  return values;
}

std::vector<std::string> spacedValues(const std::string& key, const std::string& origin, const std::string& text,
                                      const std::string& name, const std::vector<std::string>& args) {
  const std::string where = origin + ": " + parameterLabel(key) + ": ";
  double a = 0, b = 0, n = 0;
  if (args.size() != 3 || !parseNumber(args[0], a) || !parseNumber(args[1], b) || !parseNumber(args[2], n) ||
      n != std::floor(n))
    throw YamlConfigError(where + "malformed '" + text + "': expected " + name +
                          "(start, stop, n) with two numbers and an integer n >= 1");
  if (n < 1 || n > static_cast<double>(kMaxValues))
    throw YamlConfigError(where + "'" + text + "': expected an integer n in [1, " + std::to_string(kMaxValues) +
                          "], got " + jsonNumber(n));
  const auto count = static_cast<size_t>(n);
  std::vector<std::string> values;
  for (size_t i = 0; i < count; ++i) {
    double v = a;
    if (i + 1 == count && count > 1) v = b;
    else if (i > 0) v = a + static_cast<double>(i) * (b - a) / static_cast<double>(count - 1);
    if (name == "logspace") v = std::pow(10.0, v);
    values.push_back(jsonNumber(round15(v)));
  }
  return values;
}

// Values of an axis written as text: "1,3,5", "[1, 3, 5]", "range(...)", "linspace(...)",
// "logspace(...)", or a single value.
// `key` names the axis in messages, `kind_key` (one of its keys) says how its values are written.
std::vector<std::string> axisValues(const std::string& key, const std::string& kind_key, const std::string& origin,
                                    const std::string& text) {
  const std::string t = trim(text);
  std::vector<std::string> args;
  if (parseCall(t, "range", args)) return rangeValues(key, origin, t, args);
  for (const char* name : {"linspace", "logspace"})
    if (parseCall(t, name, args)) return spacedValues(key, origin, t, name, args);
  std::vector<std::string> items;
  if (!t.empty() && t.front() == '[') {
    YAML::Node list;
    try {
      list = loadBoundedYaml(t, origin + ": " + parameterLabel(key));
    } catch (const YAML::Exception&) {
    }
    if (!list.IsSequence())
      fail(origin, parameterLabel(key) + ": malformed list '" + t + "': expected [a, b, ...]");
    requireValueCount(list.size(), key, origin);
    for (const auto& item : list) {
      if (!item.IsScalar()) fail(origin, parameterLabel(key) + ": malformed list '" + t + "': expected [a, b, ...]");
      items.push_back(item.Scalar());
    }
  } else {
    requireValueCount(static_cast<size_t>(std::count(t.begin(), t.end(), ',')) + 1, key, origin);
    size_t start = 0;
    for (size_t comma; (comma = t.find(',', start)) != std::string::npos; start = comma + 1)
      items.push_back(t.substr(start, comma - start));
    items.push_back(t.substr(start));
  }
  if (items.empty() || (items.size() == 1 && trim(items[0]).empty()))
    fail(origin, parameterLabel(key) + ": empty sweep: expected at least one value");
  std::vector<std::string> values;
  for (const auto& item : items) {
    if (trim(item).empty())
      fail(origin, parameterLabel(key) + ": empty value in '" + t + "': expected values separated by commas");
    values.push_back(canonical(kind_key, item));
  }
  return values;
}

// The section's options and who set the ones whose absence matters ("": nobody).
struct Options {
  SweepSection section;
  std::string mode_origin;
  std::string samples_origin;
};

// Reads `node` (a map of sweep keys, from the file or from one command-line word) through
// SweepSection's field list: unknown keys, types and domains, `origin` naming the source.
void readOptions(Options& o, const YAML::Node& node, const std::string& origin) {
  readYaml(node, o.section, origin, "sweep");
  checkDomains(o.section, "sweep", [&](const std::string&) { return origin; });
  if (node["mode"]) o.mode_origin = origin;
  if (node["samples"]) o.samples_origin = origin;
}

// A sampled axis from {low: a, high: b, log: bool}.
Axis sampledAxis(const std::string& key, const std::string& origin, const YAML::Node& node) {
  const std::string where = origin + ": " + parameterLabel(key) + ": ";
  const std::string form = "expected {low: a, high: b} or {low: a, high: b, log: true} with numbers low < high";
  Axis axis{key, {}, origin, {}, true};
  for (const auto& item : node) {
    const std::string name = item.first.as<std::string>();
    if (name != "low" && name != "high" && name != "log")
      throw YamlConfigError(where + "unknown key '" + name + "' (" + form + ")");
  }
  for (const char* name : {"low", "high"})
    if (!node[name]) throw YamlConfigError(where + "missing '" + name + "': " + form);
  const auto number = [&](const char* name, double& out) {
    const YAML::Node value = node[name];
    if (!value.IsScalar() || !parseNumber(value.Scalar(), out))
      throw YamlConfigError(where + "'" + name + "': " + form + ", got " + yaml_detail::describeNode(value));
  };
  number("low", axis.low);
  number("high", axis.high);
  if (const YAML::Node log = node["log"]) yaml_detail::parseScalar(log, axis.log, origin, "sweep.parameters." + key + ".log");
  if (!(axis.low < axis.high))
    throw YamlConfigError(where + form + ", got low " + jsonNumber(axis.low) + ", high " + jsonNumber(axis.high));
  if (axis.log && !(axis.low > 0))
    throw YamlConfigError(where + "expected low > 0 with log: true, got low " + jsonNumber(axis.low));
  return axis;
}

// splitmix64: a bijective 64-bit mixer, used to derive replicate seeds.
uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Seeds of replicates 0..k-1: the base seed, then distinct hashes of (base, r).
std::vector<unsigned> replicateSeeds(unsigned base, int k) {
  std::vector<unsigned> seeds{base};
  for (int r = 1; r < k; ++r) {
    uint64_t h = splitmix64((static_cast<uint64_t>(base) << 32) | static_cast<uint32_t>(r));
    auto seed = static_cast<unsigned>(h >> 32);
    while (std::find(seeds.begin(), seeds.end(), seed) != seeds.end()) {
      h = splitmix64(h);
      seed = static_cast<unsigned>(h >> 32);
    }
    seeds.push_back(seed);
  }
  return seeds;
}

// Uniform in [0, 1) from the top 53 bits of one draw: identical across standard libraries.
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform integer in [0, n) by rejection (no modulo bias).
uint64_t below(std::mt19937_64& rng, uint64_t n) {
  const uint64_t threshold = (0 - n) % n;  // 2^64 mod n
  uint64_t r = rng();
  while (r < threshold) r = rng();
  return r % n;
}

// The value of `axis` at u in [0, 1).
std::string valueAt(const Axis& axis, double u) {
  if (!axis.sampled) {
    const auto i = std::min(static_cast<size_t>(u * static_cast<double>(axis.values.size())), axis.values.size() - 1);
    return axis.values[i];
  }
  double x = axis.log ? std::exp(std::log(axis.low) + u * (std::log(axis.high) - std::log(axis.low)))
                      : axis.low + u * (axis.high - axis.low);
  x = std::clamp(x, axis.low, axis.high);
  return jsonNumber(x);
}

// The key named in a loader message ("...: key 'a.b': ..."), or "".
std::string messageKey(const std::string& message) {
  const size_t open = message.find("key '");
  if (open == std::string::npos) return "";
  const size_t close = message.find('\'', open + 5);
  return close == std::string::npos ? "" : message.substr(open + 5, close - open - 5);
}

std::string withoutCommandLine(const std::string& message) {
  const std::string prefix = std::string(kCommandLine) + ": ";
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
}

std::string keyOf(const std::string& word) { return word.substr(0, word.find('=')); }

class Expander {
 public:
  Expander(const ExperimentConfig& base, std::string source, const SweepPointVisitor& on_point, bool keep_points)
      : base_(base), source_(std::move(source)), on_point_(on_point), keep_points_(keep_points) {
    if (source_.empty()) source_ = base.source;
    keys_ = experimentKeys();
  }

  SweepSpec expand(const std::vector<std::string>& cli_args) {
    readSection();
    readWords(cli_args);
    checkMode();
    checkRunCount();
    prepareValidation();
    SweepSpec spec;
    spec.mode = options_.section.mode;
    spec.fixed_overrides = fixed_;
    spec.replicates = options_.section.replicates;
    if (spec.replicates > 1)  // each point's own simulation.seed override carries the fixed one's
      spec.fixed_overrides.erase(std::remove_if(spec.fixed_overrides.begin(), spec.fixed_overrides.end(),
                                                [](const std::string& w) { return keyOf(w) == "simulation.seed"; }),
                                 spec.fixed_overrides.end());
    size_t designs = 0;
    forEachDesign([&](const std::vector<std::string>& values) { addPoint(spec, designs++, values); });
    if (designs == 0) fail(source_, "sweep: empty sweep: expected at least one point");
    return spec;
  }


 private:
  // `tie`: the tied keys' text ("a+b") when `key` is one of them, named in the message.
  void requireKnown(const std::string& key, const std::string& origin, const std::string& tie = "") const {
    if (std::find(keys_.begin(), keys_.end(), key) != keys_.end()) return;
    // The loader's own hint ("(did you mean ...?)"), obtained by overriding the key.
    std::string hint = "(expected a dotted experiment key such as 'stabilizer.dcm.kp')";
    try {
      loadExperiment(base_.source, {key + "=0"});
    } catch (const YamlConfigError& e) {
      const std::string message = e.what();
      const std::string marker = "unknown key '" + key + "' ";
      if (const size_t at = message.find(marker); at != std::string::npos) hint = message.substr(at + marker.size());
    }
    fail(origin, "unknown sweep parameter '" + key + "' " + (tie.empty() ? "" : "in '" + tie + "' ") + hint);
  }

  // The keys of an axis written "a" or tied "a+b+..." (a sweep parameter's name, or a word's text
  // before '='): distinct known keys of one kind of value, none a list of names.
  std::vector<std::string> tiedKeys(const std::string& text, const std::string& origin) const {
    if (text.find('+') == std::string::npos) return {text};
    const std::string where = parameterLabel(text) + ": ";
    const std::string form = " (expected tied keys as key1+key2, e.g. stabilizer.admittance.cop_x+stabilizer.admittance.cop_y)";
    std::vector<std::string> keys;
    size_t start = 0;
    for (size_t plus;; start = plus + 1) {
      plus = text.find('+', start);
      keys.push_back(trim(text.substr(start, plus == std::string::npos ? std::string::npos : plus - start)));
      if (plus == std::string::npos) break;
    }
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i].empty()) fail(origin, where + "empty key" + form);
      if (std::find(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(i), keys[i]) != keys.begin() + static_cast<std::ptrdiff_t>(i))
        fail(origin, where + "key '" + keys[i] + "' appears twice" + form);
      requireKnown(keys[i], origin, text);
      if (kindOf(keys[i]) == Kind::kStringList)
        fail(origin, where + "key '" + keys[i] + "' takes a list of names and cannot be tied (expected number or text keys)");
      if (kindOf(keys[i]) != kindOf(keys[0]))
        fail(origin, where + "keys '" + keys[0] + "' and '" + keys[i] + "' take different kinds of values (numbers "
                     "and text): expected tied keys of one kind");
    }
    return keys;
  }

  // Takes `keys` out of the axes (an axis left without keys is removed); returns where the first
  // axis that had one of them stood, or the end.
  size_t releaseKeys(const std::vector<std::string>& keys) {
    size_t first = std::string::npos;
    for (size_t i = 0; i < axes_.size(); ++i) {
      std::vector<std::string>& held = axes_[i].keys;
      const size_t before = held.size();
      held.erase(std::remove_if(held.begin(), held.end(),
                                [&](const std::string& k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); }),
                 held.end());
      if (held.size() == before) continue;
      if (first == std::string::npos) first = i;
      axes_[i].key = joinWords(held, "+");
    }
    size_t position = first == std::string::npos ? axes_.size() : first;
    for (size_t i = axes_.size(); i-- > 0;)
      if (axes_[i].keys.empty()) {
        axes_.erase(axes_.begin() + static_cast<std::ptrdiff_t>(i));
        if (i < position) --position;
      }
    return std::min(position, axes_.size());
  }

  // A new axis takes the place of the first axis holding one of its keys, else goes last.
  void setAxis(Axis axis) {
    const size_t at = releaseKeys(axis.keys);
    axes_.insert(axes_.begin() + static_cast<std::ptrdiff_t>(at), std::move(axis));
  }

  void readSection() {
    const YAML::Node& sweep = base_.sweep;
    if (!sweep || sweep.IsNull()) return;
    readOptions(options_, sweep, source_);
    const YAML::Node& parameters = options_.section.parameters.node;
    if (!parameters || parameters.IsNull()) return;
    for (const auto& item : parameters) {
      const std::string key = item.first.as<std::string>();
      const std::vector<std::string> keys = tiedKeys(key, source_);
      if (keys.size() == 1) requireKnown(key, source_);
      const YAML::Node& node = item.second;
      if (node.IsMap()) {
        Axis axis = sampledAxis(key, source_, node);
        axis.keys = keys;
        setAxis(std::move(axis));
      } else if (node.IsSequence()) {
        requireValueCount(node.size(), key, source_);
        Axis axis{key, keys, source_, {}};
        for (const auto& value : node) {
          if (kindOf(key) == Kind::kStringList && value.IsSequence()) {
            YAML::Emitter emitter;
            emitter << YAML::Flow << value;
            axis.values.push_back(emitter.c_str());
          } else if (value.IsScalar()) {
            axis.values.push_back(canonical(keys[0], value.Scalar()));
          } else {
            fail(source_, parameterLabel(key) + ": expected a list of values, got an element that is " +
                              yaml_detail::describeNode(value));
          }
        }
        if (axis.values.empty()) fail(source_, parameterLabel(key) + ": empty sweep: expected at least one value");
        setAxis(std::move(axis));
      } else if (node.IsScalar()) {
        setAxis(Axis{key, keys, source_, axisValues(key, keys[0], source_, node.Scalar())});
      } else {
        fail(source_, parameterLabel(key) +
                          ": expected a list, range(start, stop, step), linspace(start, stop, n), logspace(a, b, n) "
                          "or {low: a, high: b}, got nothing");
      }
    }
  }

  void readWords(const std::vector<std::string>& words) {
    for (const auto& word : words) {
      const size_t equals = word.find('=');
      const std::string key = keyOf(word);
      if (equals != std::string::npos && key.rfind("sweep.", 0) == 0) {
        readOptionWord(key, word.substr(equals + 1));
        continue;
      }
      const std::vector<std::string> keys = equals == std::string::npos ? std::vector<std::string>{key}
                                                                        : tiedKeys(key, kCommandLine);
      const auto drop_fixed = [&] {
        fixed_.erase(std::remove_if(fixed_.begin(), fixed_.end(),
                                    [&](const auto& w) { return std::find(keys.begin(), keys.end(), keyOf(w)) != keys.end(); }),
                     fixed_.end());
      };
      const std::string value = equals == std::string::npos ? "" : trim(word.substr(equals + 1));
      const bool axis = equals != std::string::npos && kindOf(keys[0]) != Kind::kStringList &&
                        (value.find(',') != std::string::npos || isCall(value) || (!value.empty() && value[0] == '['));
      if (axis) {
        if (keys.size() == 1) requireKnown(key, kCommandLine);
        drop_fixed();
        setAxis(Axis{key, keys, kCommandLine, axisValues(key, keys[0], kCommandLine, value)});
      } else {
        // Malformed words go through too: the loader reports them ("expected section.key=value").
        drop_fixed();
        releaseKeys(keys);
        if (equals == std::string::npos) fixed_.push_back(word);
        else
          for (const auto& k : keys) fixed_.push_back(k + "=" + canonical(k, word.substr(equals + 1)));
      }
    }
  }

  // "sweep.mode=zip": the value parsed as a YAML scalar, like an override, then read as the section's.
  void readOptionWord(const std::string& key, const std::string& text) {
    const std::string name = key.substr(6);
    if (name == "parameters")
      fail(kCommandLine, "key 'sweep.parameters': expected axes as words key=values (stabilizer.dcm.kp=1,3,5)");
    YAML::Node node(YAML::NodeType::Map);
    try {
      node[name] = loadBoundedYaml(text, std::string(kCommandLine) + ": key '" + key + "'");
    } catch (const YAML::Exception& e) {
      fail(kCommandLine, "key '" + key + "': malformed value '" + text + "' (" + e.msg + ")");
    }
    readOptions(options_, node, kCommandLine);
  }

  std::string modeOrigin() const { return options_.mode_origin.empty() ? source_ : options_.mode_origin; }

  void checkMode() const {
    const std::string& mode = options_.section.mode;
    const bool given = !options_.samples_origin.empty();
    if (given && options_.section.samples == 0)
      fail(options_.samples_origin, "key 'sweep.samples': empty sweep: expected a positive integer, got 0");
    const bool sampling = mode == "random" || mode == "lhs";
    if (!sampling) {
      for (const auto& a : axes_)
        if (a.sampled)
          fail(a.origin, parameterLabel(a.key) + ": {low, high} needs mode random or lhs (mode is " + mode +
                             "): expected a list, range(start, stop, step), linspace(start, stop, n) or "
                             "logspace(a, b, n)");
      if (given)
        fail(options_.samples_origin, "key 'sweep.samples': expected only with mode random or lhs (mode is " + mode + ")");
      return;
    }
    if (!given) fail(modeOrigin(), "key 'sweep.samples': expected a positive integer for mode " + mode + ", got nothing");
    if (axes_.empty()) fail(modeOrigin(), "key 'sweep.parameters': expected at least one parameter for mode " + mode);
  }

  // At most kMaxPoints points and kMaxRuns runs with their replicates, from the axes' lengths,
  // before any point is validated or built.
  void checkRunCount() const {
    const std::string& mode = options_.section.mode;
    size_t points = 1;
    if (mode == "grid") {
      for (const auto& a : axes_) {
        points *= a.values.size();
        if (points > kMaxPoints) fail(source_, "sweep: expected at most " + std::to_string(kMaxPoints) + " grid points");
      }
    } else if (mode == "zip") {
      points = axes_.empty() ? 1 : axes_[0].values.size();
    } else {
      points = static_cast<size_t>(options_.section.samples);
    }
    const auto replicates = static_cast<size_t>(options_.section.replicates);
    if (points * replicates > kMaxRuns)  // both at most 10^6: no overflow
      fail(source_, "sweep: expected at most " + std::to_string(kMaxRuns) + " runs, got " + std::to_string(points) +
                        " points x " + std::to_string(replicates) + " replicates");
  }

  // Calls point(values) for each design point in order, values[d] being axis d's value text.
  template <class F>
  void forEachDesign(F&& point) const {
    const std::string& mode = options_.section.mode;
    std::vector<std::string> values(axes_.size());
    if (mode == "grid") {
      size_t total = 1;
      for (const auto& a : axes_) {
        total *= a.values.size();
        if (total > kMaxPoints)
          fail(source_, "sweep: expected at most " + std::to_string(kMaxPoints) + " grid points");
      }
      for (size_t i = 0; i < total; ++i) {
        size_t rest = i;
        for (size_t d = axes_.size(); d-- > 0;) {
          values[d] = axes_[d].values[rest % axes_[d].values.size()];
          rest /= axes_[d].values.size();
        }
        point(values);
      }
    } else if (mode == "zip") {
      const size_t n = axes_.empty() ? 1 : axes_[0].values.size();
      for (const auto& a : axes_)
        if (a.values.size() != n)
          fail(a.origin, "sweep mode zip: parameters '" + axes_[0].key + "' (" + std::to_string(n) + " values) and '" +
                             a.key + "' (" + std::to_string(a.values.size()) +
                             " values) differ in length (expected lists of equal length)");
      for (size_t i = 0; i < n; ++i) {
        for (size_t d = 0; d < axes_.size(); ++d) values[d] = axes_[d].values[i];
        point(values);
      }
    } else {
      std::mt19937_64 rng(options_.section.seed);
      const auto n = static_cast<size_t>(options_.section.samples);
      std::vector<std::vector<size_t>> strata(axes_.size());
      if (mode == "lhs")
        for (auto& perm : strata) {
          perm.resize(n);
          for (size_t i = 0; i < n; ++i) perm[i] = i;
          for (size_t i = n; i-- > 1;) std::swap(perm[i], perm[below(rng, i + 1)]);
        }
      for (size_t i = 0; i < n; ++i) {
        for (size_t d = 0; d < axes_.size(); ++d) {
          double u = unit(rng);
          if (mode == "lhs") {
            const double nd = static_cast<double>(n);
            const double upper = static_cast<double>(strata[d][i] + 1) / nd;
            u = (static_cast<double>(strata[d][i]) + u) / nd;
            if (u >= upper) u = std::nextafter(upper, 0.0);  // rounding at the stratum's top
          }
          values[d] = valueAt(axes_[d], u);
        }
        point(values);
      }
    }
  }

  ExperimentConfig load(const std::vector<std::string>& overrides) const {
    std::vector<std::string> all = fixed_;
    all.insert(all.end(), overrides.begin(), overrides.end());
    return loadExperiment(base_.source, all);
  }

  // Validation, each distinct value once: the experiment with the fixed overrides is loaded (the
  // loader's own messages), then every distinct list value (low and high of sampled axes) is
  // loaded once with it. Points then set their axes' leaves on one resolved config and run only
  // the cross-field rules (checkRules), unless an axis is no single leaf (scene.file): then every
  // point is loaded.
  void prepareValidation() {
    point_config_ = load({});
    full_load_per_point_ = false;
    for (const auto& a : axes_) {
      AxisSetters setters;
      bool leaves = true;
      for (const auto& key : a.keys) {
        setters.indices.push_back(parameterIndex(key));
        if (setters.indices.back() < 0) full_load_per_point_ = true, leaves = false;
        // What the gait derives from the scene is derived per point, as its load would.
        if (derivationInput(key)) full_load_per_point_ = true;
      }
      std::vector<std::string> values = a.values;
      if (a.sampled) values = {jsonNumber(a.low), jsonNumber(a.high)};
      for (const auto& value : values) {
        if (setters.by_value.count(value)) continue;
        std::vector<std::string> words;
        for (const auto& key : a.keys) words.push_back(key + "=" + value);
        ExperimentConfig loaded;
        try {
          loaded = load(words);
        } catch (const YamlConfigError& e) {
          fail(a.origin, "sweep value '" + a.key + "=" + value + "': " + withoutCommandLine(e.what()));
        }
        if (a.sampled || !leaves) continue;
        std::vector<std::function<void(ExperimentConfig&)>> copiers;
        for (const int index : setters.indices) copiers.push_back(parameterCopier(loaded, index));
        setters.by_value.emplace(value, copiers.size() == 1 ? std::move(copiers[0]) : [copiers](ExperimentConfig& c) {
          for (const auto& copy : copiers) copy(c);
        });
      }
      setters_.push_back(std::move(setters));
    }
    if (options_.section.replicates > 1)
      for (const auto& a : axes_)
        if (std::find(a.keys.begin(), a.keys.end(), "simulation.seed") != a.keys.end())
          fail(a.origin, parameterLabel(a.key) +
                             ": expected no seed axis with sweep.replicates > 1 (replicates set simulation.seed)");
    sources_ = std::make_unique<PointSources>(axes_, fixed_);
  }

  // Keys of a sweep point come from the command line (axes and fixed words) or the experiment.
  class PointSources : public KeySources {
   public:
    PointSources(const std::vector<Axis>& axes, const std::vector<std::string>& fixed) {
      for (const auto& a : axes) keys_.insert(a.keys.begin(), a.keys.end());
      for (const auto& w : fixed) keys_.insert(keyOf(w));
    }
    std::string of(const std::string&) const override { return kCommandLine; }
    int rank(const std::string& key) const override {
      return keys_.count(key) ? 3 : key.rfind("scene.", 0) == 0 ? 1 : 2;
    }

   private:
    std::set<std::string> keys_;
  };

  void addPoint(SweepSpec& spec, size_t d, const std::vector<std::string>& values) {
    std::vector<std::string> overrides;
    overrides.reserve(axes_.size() + 1);
    for (size_t a = 0; a < axes_.size(); ++a)
      for (const auto& key : axes_[a].keys) overrides.push_back(key + "=" + values[a]);
    unsigned seed = 0;
    std::optional<ExperimentConfig> loaded;
    try {
      if (full_load_per_point_) {
        loaded = load(overrides);
        seed = loaded->simulation.seed;
      } else {
        for (size_t a = 0; a < axes_.size(); ++a) {
          const AxisSetters& s = setters_[a];
          if (const auto it = s.by_value.find(values[a]); it != s.by_value.end()) it->second(point_config_);
          else
            for (size_t k = 0; k < s.indices.size(); ++k) setParameter(point_config_, s.indices[k], axes_[a].keys[k], values[a]);
        }
        checkRules(point_config_, *sources_);
        seed = point_config_.simulation.seed;
      }
    } catch (const YamlConfigError& e) {
      const std::string message = withoutCommandLine(e.what());
      const std::string key = messageKey(message);
      std::string origin = source_;
      for (const auto& a : axes_)
        if (std::find(a.keys.begin(), a.keys.end(), key) != a.keys.end()) origin = a.origin;
      for (const auto& w : fixed_)
        if (keyOf(w) == key) origin = kCommandLine;
      fail(origin, "sweep point " + std::to_string(d) + " (" + joinWords(overrides, ", ") + "): " + message);
    }
    const int k = spec.replicates;
    const std::vector<unsigned> seeds = k > 1 ? replicateSeeds(seed, k) : std::vector<unsigned>{seed};
    std::vector<SweepPoint> made(static_cast<size_t>(k));
    for (int r = 0; r < k; ++r) {
      SweepPoint& p = made[static_cast<size_t>(r)];
      p.overrides = r + 1 < k ? overrides : std::move(overrides);
      if (k > 1) p.overrides.push_back("simulation.seed=" + std::to_string(seeds[r]));
      p.seed = seeds[r];
      p.replicate = r;
      p.index = spec.runs++;
      p.design = static_cast<int>(d);
    }
    if (on_point_) {
      ExperimentConfig& config = full_load_per_point_ ? *loaded : point_config_;
      const unsigned design_seed = config.simulation.seed;
      struct RestoreSeed {
        ExperimentConfig& config;
        unsigned seed;
        ~RestoreSeed() { config.simulation.seed = seed; }
      } restore{config, design_seed};
      for (int r = 0; r < k; ++r) {
        config.simulation.seed = seeds[r];
        on_point_(made[static_cast<size_t>(r)], config);
      }
    }
    if (keep_points_) std::move(made.begin(), made.end(), std::back_inserter(spec.points));
  }

  // How a point sets an axis's leaves (one per key): a copier per distinct list value, else from
  // its text.
  struct AxisSetters {
    std::vector<int> indices;  // parameterIndex of each key, -1 for no single leaf
    std::unordered_map<std::string, std::function<void(ExperimentConfig&)>> by_value;
  };

  const ExperimentConfig& base_;
  std::string source_;
  const SweepPointVisitor& on_point_;
  bool keep_points_ = true;  // false: points are handed to on_point_ only (streamSweep)
  std::vector<std::string> keys_;
  Options options_;
  std::vector<Axis> axes_;
  std::vector<std::string> fixed_;
  ExperimentConfig point_config_;  // the resolved config points set their axes on
  bool full_load_per_point_ = false;
  std::vector<AxisSetters> setters_;
  std::unique_ptr<PointSources> sources_;
};

}  // namespace

SweepSpec expandSweep(const ExperimentConfig& base, const std::vector<std::string>& cli_args,
                      const std::string& source, const SweepPointVisitor& on_point) {
  return Expander(base, source, on_point, true).expand(cli_args);
}

SweepSpec streamSweep(const ExperimentConfig& base, const std::vector<std::string>& cli_args, const std::string& source,
                      const SweepPointVisitor& on_point) {
  return Expander(base, source, on_point, false).expand(cli_args);
}

std::vector<std::string> runOverrides(const SweepSpec& spec, const SweepPoint& point) {
  std::vector<std::string> all = spec.fixed_overrides;
  all.insert(all.end(), point.overrides.begin(), point.overrides.end());
  return all;
}

std::string describePoint(const SweepPoint& point) {
  std::vector<std::string> shown;
  for (const auto& o : point.overrides)
    if (o.rfind("simulation.seed=", 0) != 0) shown.push_back(o);
  std::string line = "#" + std::to_string(point.index) + " " + (shown.empty() ? "(no overrides)" : joinWords(shown));
  if (point.replicate != 0) line += " (replicate " + std::to_string(point.replicate) + ", seed " + std::to_string(point.seed) + ")";
  else line += " (seed " + std::to_string(point.seed) + ")";
  return line;
}

}  // namespace stairlab
