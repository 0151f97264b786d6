#include "runner/experiment/YamlConfig.h"

#include <filesystem>
#include <map>

#include "runner/common/FileBytes.h"
#include "runner/experiment/BoundedYaml.h"

namespace stairlab {
namespace {

// yaml-cpp keeps the first of two equal keys and drops the second silently: refuse them, in every
// map of the document, naming the dotted key and both lines. A key that is a map or a list
// (`? [a, b]: 1`, `{[1]: 2}`) names nothing: refused too, so readers may take every key as text.
void rejectDuplicateKeys(const YAML::Node& node, const std::string& path, const std::string& prefix) {
  if (node.IsSequence()) {
    for (const auto& item : node) rejectDuplicateKeys(item, path, prefix);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> lines;
  for (const auto& item : node) {
    if (item.first.IsMap() || item.first.IsSequence())
      throw YamlConfigError(path + ": line " + std::to_string(item.first.Mark().line + 1) + ": a key " +
                            (prefix.empty() ? "" : "under '" + prefix + "' ") + "that is " +
                            yaml_detail::describeNode(item.first) + " (expected a name)");
    const std::string key = item.first.Scalar();
    const std::string dotted = yaml_detail::joinKey(prefix, key.c_str());
    const int line = item.first.Mark().line + 1;
    if (const auto [it, fresh] = lines.emplace(key, line); !fresh)
      throw YamlConfigError(path + ": key '" + dotted + "' given twice (lines " + std::to_string(it->second) + " and " +
                            std::to_string(line) + "): expected each key once");
    rejectDuplicateKeys(item.second, path, dotted);
  }
}

}  // namespace

YAML::Node loadYamlFile(const std::string& path, const std::string& prefix) {
  if (!isRegularFile(path)) throw YamlConfigError(path + ": cannot open file (expected a YAML file)");
  const std::string text = readBoundedYamlFile(path);
  YAML::Node doc;
  try {
    doc = loadBoundedYaml(text, path);
  } catch (const YAML::Exception& e) {
    throw YamlConfigError(path + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  rejectDuplicateKeys(doc, path, prefix);
  return doc;
}

}  // namespace stairlab
