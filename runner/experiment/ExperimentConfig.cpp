#include "runner/experiment/ExperimentConfig.h"
#include "runner/common/DataRoot.h"
#include "runner/common/FileBytes.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <set>
#include <stdexcept>

#include "runner/common/Json.h"
#include "runner/experiment/BoundedYaml.h"
#include "runner/experiment/ExperimentValidation.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/YamlConfig.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCommandLine = "command line";
const char* const kSections[] = {"name", "robot", "scene", "gait", "stabilizer", "simulation", "sweep", "tune"};

std::string sectionList() {
  std::string list;
  for (const char* s : kSections) list += (list.empty() ? "" : ", ") + std::string(s);
  return list;
}

template <class T>
std::string jsonValue(const T& value) {
  if constexpr (std::is_same_v<T, std::string> || NamedEnum<T>) return jsonString(fieldText(value));
  else return fieldText(value);
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string leafName(const std::string& key) {
  const size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

// Closest known key: one with the same leaf name (leaf names are unique), else the nearest by
// edit distance if at most a third of the leaf's length (1 to 3 edits) away; "" if none.
std::string closestKey(const std::string& key, const std::vector<std::string>& keys) {
  for (const auto& k : keys)
    if (leafName(k) == leafName(key)) return k;
  std::string best;
  size_t best_distance = std::clamp<size_t>(leafName(key).size() / 3, 1, 3) + 1;
  for (const auto& k : keys) {
    const size_t d = editDistance(key, k);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  return best;
}

// "(did you mean 'k'?)", else the keys of the deepest known group the key is under, else an example.
std::string unknownKeyHint(const std::string& key, const std::vector<std::string>& keys) {
  if (const std::string suggestion = closestKey(key, keys); !suggestion.empty())
    return "(did you mean '" + suggestion + "'?)";
  for (std::string group = key; group.find('.') != std::string::npos;) {
    group = group.substr(0, group.rfind('.'));
    std::vector<std::string> children;  // direct children, subgroups as "name.*"
    for (const auto& k : keys) {
      if (k.rfind(group + ".", 0) != 0) continue;
      const std::string rest = k.substr(group.size() + 1);
      const std::string child = rest.find('.') == std::string::npos ? rest : rest.substr(0, rest.find('.')) + ".*";
      if (std::find(children.begin(), children.end(), child) == children.end()) children.push_back(child);
    }
    std::string list;
    for (const auto& child : children) list += (list.empty() ? "" : ", ") + child;
    if (!list.empty()) return "(keys under '" + group + "': " + list + ")";
  }
  return "(expected section.key with a section among robot, scene, gait, stabilizer, simulation)";
}

struct Override {
  std::string key;
  YAML::Node value;
};

std::vector<Override> parseOverrides(const std::vector<std::string>& arguments) {
  std::vector<Override> overrides;
  std::map<std::string, std::string> seen;  // key -> its first argument
  for (const auto& argument : arguments) {
    const size_t equals = argument.find('=');
    const std::string key = argument.substr(0, equals);
    if (equals == std::string::npos || key.find('.') == std::string::npos || key.front() == '.' || key.back() == '.')
      throw YamlConfigError(std::string(kCommandLine) + ": override '" + argument + "': expected section.key=value");
    if (const auto [it, fresh] = seen.emplace(key, argument); !fresh)
      throw YamlConfigError(std::string(kCommandLine) + ": key '" + key + "' given twice ('" + it->second + "', '" +
                            argument + "'): expected each key once");
    const std::string text = argument.substr(equals + 1);
    try {
      overrides.push_back({key, loadBoundedYaml(text, std::string(kCommandLine) + ": key '" + key + "'")});
    } catch (const YAML::Exception& e) {
      throw YamlConfigError(std::string(kCommandLine) + ": key '" + key + "': malformed value '" + text + "' (" + e.msg +
                            ")");
    }
  }
  return overrides;
}

// Which file (or the command line) set each key, for messages after reading.
class Origins : public KeySources {
 public:
  Origins(std::string experiment, std::string scene_file, YAML::Node inline_scene, std::set<std::string> command_line,
          YAML::Node experiment_doc = {}, YAML::Node scene_doc = {})
      : experiment_(std::move(experiment)),
        scene_file_(std::move(scene_file)),
        inline_scene_(std::move(inline_scene)),
        command_line_(std::move(command_line)),
        experiment_doc_(std::move(experiment_doc)),
        scene_doc_(std::move(scene_doc)) {}

  std::string of(const std::string& key) const override {
    switch (rank(key)) {
      case 3: return kCommandLine;
      case 1: return scene_file_;
      default: return experiment_;
    }
  }

  // 3 command line, 2 experiment file (or defaults), 1 scene file.
  int rank(const std::string& key) const override {
    if (command_line_.count(key)) return 3;
    if (key.rfind("scene.", 0) == 0 && !scene_file_.empty() && !(inline_scene_ && inline_scene_[key.substr(6)]))
      return 1;
    return 2;
  }

  // Set on the command line, in the experiment file (dotted keys are its map path) or, for scene
  // keys, inline or in the scene file.
  bool userSet(const std::string& key) const override {
    if (command_line_.count(key)) return true;
    if (key.rfind("scene.", 0) == 0) return has(inline_scene_, key.substr(6)) || has(scene_doc_, key.substr(6));
    return has(experiment_doc_, key);
  }

 private:
  static bool has(const YAML::Node& root, const std::string& dotted) {
    if (!root || !root.IsMap()) return false;
    const size_t dot = dotted.find('.');
    const YAML::Node child = root[dotted.substr(0, dot)];
    if (!child) return false;
    return dot == std::string::npos || has(child, dotted.substr(dot + 1));
  }

  std::string experiment_;
  std::string scene_file_;
  YAML::Node inline_scene_;
  std::set<std::string> command_line_;
  YAML::Node experiment_doc_;
  YAML::Node scene_doc_;
};

std::string resolvePath(const std::string& path, const fs::path& base) {
  if (path.empty()) return path;
  const fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  // Beside the experiment (or the working directory, for the command line) first: a user's edited
  // copy of an asset wins; then stairlab's own assets.
  const fs::path beside = (base / p).lexically_normal();
  if (path.rfind("assets/", 0) == 0 && !pathExists(beside)) return (fs::path(dataRoot()) / p).lexically_normal().string();
  return beside.string();
}

}  // namespace

std::vector<std::string> experimentKeys() {
  ExperimentConfig config;
  std::vector<std::string> keys{"scene.file"};
  visitLeaves(config, "", [&](const std::string& key, auto&, const FieldInfo&) { keys.push_back(key); });
  return keys;
}

int parameterIndex(const std::string& key) {
  static const std::map<std::string, int> indices = [] {
    ExperimentConfig config;
    std::map<std::string, int> out;
    visitLeaves(config, "", [&](const std::string& k, auto&, const FieldInfo&) { out.emplace(k, static_cast<int>(out.size())); });
    return out;
  }();
  const auto it = indices.find(key);
  return it == indices.end() ? -1 : it->second;
}

std::function<void(ExperimentConfig&)> parameterCopier(const ExperimentConfig& from, int index) {
  std::function<void(ExperimentConfig&)> copier;
  ExperimentConfig source = from;  // visitFields takes non-const references
  visitLeafAt(source, index, [&](const auto& field, const FieldInfo&) {
    using T = std::decay_t<decltype(field)>;
    copier = [index, value = field](ExperimentConfig& to) {
      visitLeafAt(to, index, [&](auto& target, const FieldInfo&) {
        if constexpr (std::is_same_v<std::decay_t<decltype(target)>, T>) target = value;
      });
    };
  });
  return copier;
}

template <class T>
void checkLeaf(const T& field, const FieldInfo& info, const std::string& key) {
  if (const std::string expected = domainViolation(field, info); !expected.empty())
    throw YamlConfigError(std::string(kCommandLine) + ": key '" + key + "': expected " + expected + ", got " +
                          fieldText(field));
}

void setParameter(ExperimentConfig& config, int index, const std::string& key, const std::string& text) {
  visitLeafAt(config, index, [&](auto& field, const FieldInfo& info) {
    using T = std::decay_t<decltype(field)>;
    // Numbers as sweeps write them (jsonNumber) take the short way; anything else goes through YAML.
    char* end = nullptr;
    const double number = std::is_floating_point_v<T> && !text.empty() ? std::strtod(text.c_str(), &end) : 0.0;
    if constexpr (std::is_floating_point_v<T>)
      if (end == text.c_str() + text.size() && !text.empty() && std::isfinite(number) && !std::isspace(text[0])) {
        field = number == 0 ? 0.0 : number;  // -0 is 0: one config, one hash
        return checkLeaf(field, info, key);
      }
    if constexpr (std::is_same_v<T, std::vector<std::string>>)
      yaml_detail::parseScalar(loadBoundedYaml(text, std::string(kCommandLine) + ": key '" + key + "'"), field, kCommandLine, key);
    else
      yaml_detail::parseScalar(YAML::Node(text), field, kCommandLine, key);
    checkLeaf(field, info, key);
  });
}

ExperimentConfig loadExperiment(const std::string& path, const std::vector<std::string>& override_arguments) {
  const std::vector<Override> overrides = parseOverrides(override_arguments);
  const YAML::Node doc = loadYamlFile(path);
  if (!doc.IsMap())
    throw YamlConfigError(path + ": expected an experiment: a map of sections (" + sectionList() + "), got " +
                          yaml_detail::describeNode(doc));
  bool has_section = false;
  std::string unknown;
  for (const auto& item : doc) {
    const std::string key = item.first.as<std::string>();
    if (std::find_if(std::begin(kSections), std::end(kSections), [&](const char* s) { return key == s; }) !=
        std::end(kSections))
      has_section = true;
    else if (unknown.empty())
      unknown = key;
  }
  if (!unknown.empty()) {
    if (!has_section)
      throw YamlConfigError(path + ": not an experiment file: top-level key '" + unknown +
                            "' is not a section (expected sections: " + sectionList() + ")");
    throw YamlConfigError(path + ": unknown key '" + unknown + "' (expected one of: " + sectionList() + ")");
  }

  ExperimentConfig config;
  config.source = path;
  config.name = fs::path(path).stem().string();
  if (doc["name"]) yaml_detail::parseScalar(doc["name"], config.name, path, "name");
  readYaml(doc["robot"], config.robot, path, "robot");
  readYaml(doc["gait"], config.gait, path, "gait");
  readYaml(doc["stabilizer"], config.stabilizer, path, "stabilizer");
  readYaml(doc["simulation"], config.simulation, path, "simulation");
  if (const YAML::Node sweep = doc["sweep"]; sweep && !sweep.IsNull()) {
    if (!sweep.IsMap()) throw YamlConfigError(path + ": key 'sweep': expected a map, got " + yaml_detail::describeNode(sweep));
    config.sweep = YAML::Clone(sweep);
    YAML::Emitter emitter;
    emitter << config.sweep;
    config.sweep_text = emitter.c_str();
  }
  if (const YAML::Node tune = doc["tune"]; tune && !tune.IsNull()) {
    if (!tune.IsMap()) throw YamlConfigError(path + ": key 'tune': expected a map, got " + yaml_detail::describeNode(tune));
    config.tune = YAML::Clone(tune);
  }

  // Scene: file, then inline keys, then command-line keys.
  const fs::path experiment_dir = fs::absolute(fs::path(path)).parent_path();
  std::string scene_file;
  YAML::Node scene_doc;
  fs::path scene_base = experiment_dir;
  std::string scene_key_source = path;
  YAML::Node inline_scene;
  if (const YAML::Node scene = doc["scene"]; scene && !scene.IsNull()) {
    if (scene.IsScalar()) {
      scene_file = scene.Scalar();
    } else if (scene.IsMap()) {
      inline_scene = YAML::Node(YAML::NodeType::Map);
      for (const auto& item : scene) {
        const std::string key = item.first.as<std::string>();
        if (key == "file") yaml_detail::parseScalar(item.second, scene_file, path, "scene.file");
        else inline_scene[key] = item.second;
      }
    } else {
      throw YamlConfigError(path + ": key 'scene': expected a scene file path or a map of scene keys, got a list");
    }
  }
  std::set<std::string> command_line_keys;
  for (const auto& o : overrides) {
    command_line_keys.insert(o.key);
    if (o.key == "scene.file") {
      yaml_detail::parseScalar(o.value, scene_file, kCommandLine, o.key);
      scene_base = fs::current_path();
      scene_key_source = kCommandLine;
    }
  }
  if (!scene_file.empty()) {
    config.scene_file = resolvePath(scene_file, scene_base);
    if (!isRegularFile(config.scene_file))
      throw YamlConfigError(scene_key_source + ": key 'scene.file': cannot open '" + config.scene_file +
                            "' (expected a YAML file of scene keys)");
    scene_doc = loadYamlFile(config.scene_file, "scene");
    readYaml(scene_doc, config.scene, config.scene_file, "scene");
  }
  readYaml(inline_scene, config.scene, path, "scene");

  std::vector<std::string> keys;
  for (const auto& o : overrides) {
    if (o.key == "scene.file") continue;
    bool found = false;
    const auto apply = [&] {
      visitLeaves(config, "", [&](const std::string& key, auto& field, const FieldInfo&) {
        if (key != o.key) return;
        yaml_detail::parseScalar(o.value, field, kCommandLine, key);
        found = true;
      });
    };
    apply();
    if (!found && growListFor(config, "", o.key)) apply();
    if (!found) {
      if (keys.empty()) keys = experimentKeys();
      throw YamlConfigError(std::string(kCommandLine) + ": unknown key '" + o.key + "' " + unknownKeyHint(o.key, keys));
    }
  }

  using PathField = std::pair<const char*, std::string*>;
  for (auto [key, field] : std::initializer_list<PathField>{{"robot.urdf", &config.robot.urdf},
                                                            {"robot.half_sitting", &config.robot.half_sitting}})
    *field = resolvePath(*field, command_line_keys.count(key) ? fs::current_path() : experiment_dir);

  const Origins origins(path, config.scene_file, inline_scene, command_line_keys, doc, scene_doc);
  validateExperiment(config, origins);
  return config;
}

std::string resolvedConfigJson(const ExperimentConfig& config) {
  ExperimentConfig copy = config;  // visitFields takes non-const references
  std::string json = "{";
  visitLeaves(copy, "", [&](const std::string& key, const auto& value, const FieldInfo&) {
    json += (json.size() > 1 ? ", " : "") + jsonString(key) + ": " + jsonValue(value);
  });
  return json + "}";
}

std::vector<std::pair<std::string, std::string>> flattenedParameters(const ExperimentConfig& config) {
  ExperimentConfig copy = config;
  std::vector<std::pair<std::string, std::string>> parameters;
  visitLeaves(copy, "", [&](const std::string& key, const auto& value, const FieldInfo&) { parameters.emplace_back(key, fieldText(value)); });
  return parameters;
}

}  // namespace stairlab
