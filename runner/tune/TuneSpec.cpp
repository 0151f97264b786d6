#include "runner/tune/TuneSpec.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "runner/common/JoinWords.h"
#include "runner/common/Json.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/config/ClosedLoopMetrics.h"

namespace stairlab {

bool isTuneAlgorithm(const std::string& name) { return inDomain(name, oneOf(kTuneAlgorithms)); }

namespace {

std::string algorithmList() {
  std::string list = kTuneAlgorithms;
  for (size_t bar; (bar = list.find('|')) != std::string::npos;) list.replace(bar, 1, ", ");
  return list;
}

// The section's field description of `key` ("budget", "objective.metric").
FieldInfo sectionInfo(const std::string& key) {
  TuneSection section;
  FieldInfo found;
  visitLeaves(section, "", [&](const std::string& k, const auto&, const FieldInfo& info) {
    if (k == key) found = info;
  });
  return found;
}

// The section a spec was read from (its open maps aside), for the field list's domain checks.
TuneSection sectionOf(const TuneSpec& spec) {
  TuneSection section;
  section.objective.metric = spec.objective.metric;
  section.objective.aggregate = spec.objective.aggregate;
  section.objective.push_limit = spec.objective.push_limit;
  section.fall_penalty = spec.fall_penalty;
  section.algorithm = spec.algorithm;
  section.budget = spec.budget;
  section.seed = spec.seed;
  return section;
}

// The numeric (double) leaves of the config with their domains.
struct NumericLeaf {
  std::string key;
  Domain domain;
};
std::vector<NumericLeaf> numericLeaves(const ExperimentConfig& base) {
  ExperimentConfig copy = base;
  std::vector<NumericLeaf> leaves;
  visitLeaves(copy, "", [&](const std::string& key, auto& field, const FieldInfo& info) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) leaves.push_back({key, info.domain});
  });
  return leaves;
}

std::vector<std::string> metricNames() {
  std::vector<std::string> names;
  const ClosedLoopMetrics m;
  visitFields(m, [&](const char* key, const auto& value, const FieldInfo&) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, int> || std::is_same_v<T, double>)
      if (!isTimingMetric(key)) names.push_back(key);
  });
  return names;
}

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& what) {
  throw YamlConfigError(source + ": key '" + key + "': " + what);
}

// Like fail, naming the command-line option instead when the value came from there.
[[noreturn]] void failAt(bool from_command_line, const char* option, const std::string& source, const std::string& key,
                         const std::string& what) {
  if (from_command_line) throw YamlConfigError(std::string("command line: option '") + option + "': " + what);
  fail(source, key, what);
}

void checkKeys(const YAML::Node& map, const std::string& source, const std::string& prefix,
               const std::vector<std::string>& allowed) {
  for (const auto& item : map) {
    const std::string key = item.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      throw YamlConfigError(source + ": unknown key '" + prefix + "." + key + "' (expected one of: " + joinWords(allowed, ", ") + ")");
  }
}

template <class T>
void readScalar(const YAML::Node& map, const char* name, T& out, const std::string& source, const std::string& prefix) {
  if (const YAML::Node node = map[name]) yaml_detail::parseScalar(node, out, source, prefix + "." + name);
}

TuneVariable parseVariable(const std::string& key, const YAML::Node& node, const std::string& source) {
  const std::string where = "tune.variables." + key;
  if (!node.IsMap()) fail(source, where, "expected a map {low: L, high: H, log: true|false}, got " + yaml_detail::describeNode(node));
  checkKeys(node, source, where, {"low", "high", "log"});
  if (!node["low"] || !node["high"]) fail(source, where, "expected both low and high");
  TuneVariable v;
  v.key = key;
  readScalar(node, "low", v.low, source, where);
  readScalar(node, "high", v.high, source, where);
  readScalar(node, "log", v.log, source, where);
  return v;
}

void checkVariable(const TuneVariable& v, const std::vector<NumericLeaf>& leaves, const std::string& source) {
  const std::string where = "tune.variables." + v.key;
  const auto leaf = std::find_if(leaves.begin(), leaves.end(), [&](const NumericLeaf& l) { return l.key == v.key; });
  if (leaf == leaves.end()) fail(source, where, "expected a numeric experiment key such as stabilizer.dcm.kp");
  if (!(v.low < v.high)) fail(source, where, "expected low < high, got [" + jsonNumber(v.low) + ", " + jsonNumber(v.high) + "]");
  if (v.log && !(v.low > 0.0)) fail(source, where, "expected low > 0 with log: true, got " + jsonNumber(v.low));
  const Domain& d = leaf->domain;
  if (d.kind == Domain::Kind::Interval) {
    const bool low_ok = d.min_open ? v.low > d.min : v.low >= d.min;
    const bool high_ok = d.max_open ? v.high < d.max : v.high <= d.max;
    if (!low_ok || !high_ok)
      fail(source, where, "expected bounds within the key's domain " + std::string(d.min_open ? "(" : "[") +
                              jsonNumber(d.min) + ", " + jsonNumber(d.max) + (d.max_open ? ")" : "]") + ", got [" +
                              jsonNumber(v.low) + ", " + jsonNumber(v.high) + "]");
  }
}

std::string sceneValues(const std::string& key, const YAML::Node& node, const std::string& source) {
  const std::string where = "tune.objective.scenes." + key;
  if (node.IsScalar()) return node.Scalar();
  if (!node.IsSequence() || node.size() == 0)
    fail(source, where, "expected a list of values or \"range(a, b, step)\", got " + yaml_detail::describeNode(node));
  if (node.size() > kMaxConfigListItems)
    fail(source, where, "expected a list of at most " + std::to_string(kMaxConfigListItems) + " values, got " +
                            std::to_string(node.size()));
  std::string text;
  for (const auto& item : node) {
    if (!item.IsScalar()) fail(source, where, "expected a list of values, got a list holding " + yaml_detail::describeNode(item));
    text += (text.empty() ? "" : ",") + item.Scalar();
  }
  return text;
}

}  // namespace

std::vector<TuneVariable> defaultTuneVariables() {
  return {{"stabilizer.dcm.kp", 1.0, 30.0, true}, {"stabilizer.dcm.ki", 1.0, 60.0, true}, {"stabilizer.dcm.kz", 0.1, 20.0, true}};
}

TuneSpec parseTuneSpec(const ExperimentConfig& base, const std::string& source, const TuneCommandLine& command_line) {
  TuneSection section;
  readYaml(base.tune, section, source, "tune");
  TuneSpec spec;
  spec.objective.metric = command_line.metric.empty() ? section.objective.metric : command_line.metric;
  spec.objective.aggregate = section.objective.aggregate;
  spec.objective.push_limit = section.objective.push_limit;
  spec.fall_penalty = section.fall_penalty;
  spec.algorithm = command_line.algorithm.empty() ? section.algorithm : command_line.algorithm;
  spec.budget = command_line.budget.value_or(section.budget);
  spec.seed = section.seed;
  if (const YAML::Node& vars = section.variables.node; vars && !vars.IsNull()) {
    if (vars.size() == 0) fail(source, "tune.variables", "expected a map key -> {low, high, log}, got an empty map");
    for (const auto& item : vars) spec.variables.push_back(parseVariable(item.first.as<std::string>(), item.second, source));
  } else {
    spec.variables = defaultTuneVariables();
  }
  if (const YAML::Node& scenes = section.objective.scenes.node; scenes && !scenes.IsNull())
    for (const auto& item : scenes) {
      const std::string key = item.first.as<std::string>();
      spec.objective.scenes.emplace_back(key, sceneValues(key, item.second, source));
    }
  checkTuneSpec(spec, source, command_line);
  // Keys against the config's leaves.
  const std::vector<NumericLeaf> leaves = numericLeaves(base);
  for (const TuneVariable& v : spec.variables) checkVariable(v, leaves, source);
  const std::vector<std::string> keys = experimentKeys();
  for (const auto& [key, values] : spec.objective.scenes) {
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      fail(source, "tune.objective.scenes." + key, "expected an experiment key such as scene.step_height_m");
    for (const TuneVariable& v : spec.variables)
      if (v.key == key) fail(source, "tune.objective.scenes." + key, "expected a key that is not also a tune variable");
  }
  return spec;
}

void checkTuneSpec(const TuneSpec& spec, const std::string& source, const TuneCommandLine& command_line) {
  const bool algorithm_given = !command_line.algorithm.empty(), budget_given = command_line.budget.has_value();
  // The command line's values first, naming the option; then every value against the field list.
  if (algorithm_given && !isTuneAlgorithm(spec.algorithm))
    failAt(true, "--algorithm", source, "tune.algorithm", "expected one of " + algorithmList() + ", got '" + spec.algorithm + "'");
  if (const Domain budget = sectionInfo("budget").domain; budget_given && !inDomain(spec.budget, budget))
    failAt(true, "--budget", source, "tune.budget",
           "expected a number of evaluations in " + describeDomain(budget) + ", got " + std::to_string(spec.budget));
  TuneSection section = sectionOf(spec);
  checkDomains(section, "tune", [&](const std::string&) { return source; });
  const std::vector<std::string> metrics = metricNames();
  if (spec.objective.pushLimit()) {
    checkPushLimitSpec(spec.objective.push_limit, source, "tune.objective.push_limit");
    if (!spec.objective.scenes.empty())
      fail(source, "tune.objective.scenes",
           std::string("expected no scenes with ") + kPushLimitMetric + " (the push's place is simulation.plant.push_*)");
    for (const TuneVariable& v : spec.variables)
      if (v.key == "simulation.plant.push_impulse_ns" || v.key == "simulation.plant.push_direction" ||
          v.key == "simulation.noise_seed")
        fail(source, "tune.variables." + v.key, "expected a key the push bisection does not set");
  } else if (std::find(metrics.begin(), metrics.end(), spec.objective.metric) == metrics.end()) {
    failAt(!command_line.metric.empty(), "--objective", source, "tune.objective.metric",
           "expected a numeric run metric that is not a timing (" + joinWords(metrics, ", ") + "), or " + kPushLimitMetric + ", got '" +
               spec.objective.metric + "'");
  }
  if (spec.algorithm == "LN_BOBYQA" && spec.variables.size() < 2)
    failAt(algorithm_given, "--algorithm", source, "tune.algorithm",
           "expected an algorithm other than LN_BOBYQA for one variable (LN_BOBYQA needs 2 or more)");
  for (size_t i = 0; i < spec.variables.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (spec.variables[i].key == spec.variables[j].key)
        fail(source, "tune.variables." + spec.variables[i].key, "expected each key once");
}

std::string variablesJson(const std::vector<TuneVariable>& variables) {
  std::string json = "[";
  for (const TuneVariable& v : variables)
    json += std::string(json.size() > 1 ? ", " : "") + "{\"key\": " + jsonString(v.key) + ", \"low\": " + jsonNumber(v.low) +
            ", \"high\": " + jsonNumber(v.high) + ", \"log\": " + (v.log ? "true" : "false") + "}";
  return json + "]";
}

std::string describeObjective(const TuneObjective& objective, double fall_penalty) {
  if (objective.pushLimit())
    return std::string("-smallest ") + kPushLimitMetric + " over " + describePushLimitSpec(objective.push_limit);
  std::string text = objective.aggregate + " " + objective.metric + " over ";
  if (objective.scenes.empty()) text += "the file's scene";
  for (size_t i = 0; i < objective.scenes.size(); ++i)
    text += (i ? " x " : "") + objective.scenes[i].first + "=" + objective.scenes[i].second;
  return text + " (fall_penalty " + jsonNumber(fall_penalty) + ")";
}

std::string tuneSpecText(const TuneSpec& spec) {
  return "variables " + variablesJson(spec.variables) + "; objective " + describeObjective(spec.objective, spec.fall_penalty) +
         "; algorithm " + spec.algorithm + "; seed " + std::to_string(spec.seed);
}

}  // namespace stairlab
