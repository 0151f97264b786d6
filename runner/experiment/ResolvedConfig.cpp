#include "runner/experiment/ResolvedConfig.h"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <yaml-cpp/yaml.h>

#include "runner/common/Json.h"
#include "runner/common/Sha256.h"
#include "runner/experiment/BoundedYaml.h"
#include "runner/experiment/YamlConfig.h"

namespace stairlab {
namespace {

constexpr int kDocumentVersion = 1;

// A file holding only `name:`, the base the parameters are applied onto; removed on destruction.
class NameOnlyExperiment {
 public:
  explicit NameOnlyExperiment(const std::string& name) {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/stairlab-resolved-XXXXXX.yaml";
    const int fd = mkstemps(pattern.data(), 5);
    if (fd < 0) throw std::runtime_error(pattern + ": cannot create a temporary file");
    close(fd);
    path_ = pattern;
    YAML::Emitter out;
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << name << YAML::EndMap;
    std::ofstream file(path_, std::ios::trunc);
    file << out.c_str() << "\n";
    if (!file.flush()) {
      std::remove(path_.c_str());
      throw std::runtime_error(path_ + ": cannot write a temporary file");
    }
  }
  ~NameOnlyExperiment() { std::remove(path_.c_str()); }
  NameOnlyExperiment(const NameOnlyExperiment&) = delete;
  NameOnlyExperiment& operator=(const NameOnlyExperiment&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// `message` with the temporary file's name (or "command line") replaced by the document's source.
std::string renamed(std::string message, const std::string& temporary, const std::string& source) {
  for (const std::string& from : {temporary, std::string("command line")})
    for (size_t at = message.find(from); at != std::string::npos; at = message.find(from, at + source.size()))
      message.replace(at, from.size(), source);
  return message;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> modelFileHashes(const ExperimentConfig& config) {
  std::vector<std::pair<std::string, std::string>> hashes;
  for (const auto& [key, path] : {std::pair<std::string, std::string>{"robot.urdf", config.robot.urdf},
                                  {"robot.half_sitting", config.robot.half_sitting}}) {
    try {
      hashes.emplace_back(key, sha256OfFile(path));
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(config.source + ": key '" + key + "': " + e.what());
    }
  }
  return hashes;
}

std::string resolvedConfigDocument(const std::string& name, const std::string& config_json,
                                   const std::vector<std::pair<std::string, std::string>>& model_hashes) {
  std::string files;
  for (const auto& [key, hash] : model_hashes) files += (files.empty() ? "" : ", ") + jsonString(key) + ": " + jsonString(hash);
  return "{\"stairlab_resolved_config\": " + std::to_string(kDocumentVersion) + ", \"name\": " + jsonString(name) +
         ", \"config_json\": " + jsonString(config_json) + ", \"model_files\": {" + files + "}}\n";
}

std::string resolvedConfigDocument(const ExperimentConfig& config,
                                   const std::vector<std::pair<std::string, std::string>>& model_hashes) {
  return resolvedConfigDocument(config.name, resolvedConfigJson(config), model_hashes);
}

ExperimentConfig loadResolvedConfig(const std::string& text, const std::string& source) {
  YAML::Node document;
  try {
    document = loadBoundedYaml(text, source);
  } catch (const YAML::Exception& e) {
    throw YamlConfigError(source + ": not a resolved config (" + e.msg + ")");
  }
  const auto field = [&](const char* key) {
    const YAML::Node node = document.IsMap() ? document[key] : YAML::Node();
    if (!node) throw YamlConfigError(source + ": not a resolved config: no '" + key + "'");
    return node;
  };
  // A value that must be a JSON string or number (its text); `what` names it in the message.
  const auto scalar = [&](const YAML::Node& node, const std::string& what) {
    if (!node.IsScalar())
      throw YamlConfigError(source + ": not a resolved config: " + what + " must be a string or a number, got " +
                            yaml_detail::describeNode(node));
    return node.Scalar();
  };
  const std::string version = scalar(field("stairlab_resolved_config"), "'stairlab_resolved_config'");
  if (version != std::to_string(kDocumentVersion))
    throw YamlConfigError(source + ": resolved config version " + version + ", expected " + std::to_string(kDocumentVersion));
  const std::string name = scalar(field("name"), "'name'");
  const std::string config_json = scalar(field("config_json"), "'config_json'");
  const YAML::Node files = field("model_files");
  YAML::Node leaves;
  try {
    leaves = loadBoundedYaml(config_json, source + ": config_json");
  } catch (const YAML::Exception& e) {
    throw YamlConfigError(source + ": not a resolved config: config_json is not JSON (" + e.msg + ")");
  }
  if (!leaves.IsMap() || !files.IsMap())
    throw YamlConfigError(source + ": not a resolved config: 'config_json' and 'model_files' must be objects");

  // Each leaf as the override text `flattenedParameters` would print for it.
  std::vector<std::string> overrides;
  for (const auto& item : leaves) {
    const std::string key = scalar(item.first, "a key of 'config_json'");
    const std::string what = "config_json's '" + key + "'";
    std::string value;
    if (item.second.IsSequence()) {
      for (const auto& element : item.second) value += (value.empty() ? "[" : ", ") + jsonString(scalar(element, what + " items"));
      value = value.empty() ? "[]" : value + "]";
    } else {
      value = scalar(item.second, what);
    }
    overrides.push_back(key + "=" + value);
  }
  const NameOnlyExperiment base(name);
  ExperimentConfig config;
  try {
    config = loadExperiment(base.path(), overrides);
  } catch (const YamlConfigError& e) {
    throw YamlConfigError(renamed(e.what(), base.path(), source));
  }
  config.source = source;
  config.name = name;

  for (const auto& [key, hash] : modelFileHashes(config)) {
    const YAML::Node expected = files[key];
    if (!expected) throw YamlConfigError(source + ": not a resolved config: no model_files '" + key + "'");
    const std::string planned = scalar(expected, "model_files '" + key + "'");
    if (planned != hash)
      throw YamlConfigError(source + ": key '" + key + "': the file changed since the run was planned (sha256 " +
                            hash.substr(0, 12) + ", planned " + planned.substr(0, 12) + ")");
  }
  if (resolvedConfigJson(config) != config_json)
    throw YamlConfigError(source + ": the parameters do not resolve to the planned config_json");
  return config;
}

ExperimentConfig loadResolvedConfigFile(const std::string& path) {
  std::string text;
  if (path == "-") {
    // One byte past the bound at most: loadResolvedConfig refuses a larger text by its size.
    const size_t limit = YamlBounds{}.max_bytes + 1;
    char chunk[65536];
    while (text.size() < limit && std::cin) {
      std::cin.read(chunk, static_cast<std::streamsize>(std::min(sizeof chunk, limit - text.size())));
      text.append(chunk, static_cast<size_t>(std::cin.gcount()));
    }
    return loadResolvedConfig(text, "stdin");
  }
  if (!std::ifstream(path) || std::filesystem::is_directory(path)) throw YamlConfigError(path + ": cannot read the resolved config");
  return loadResolvedConfig(readBoundedYamlFile(path), path);
}

}  // namespace stairlab
