// YAML from files and command lines, parsed within bounds, so that no input can take the machine:
// its size, its nesting depth, its node count after alias expansion (a dozen lines of aliases name
// 10^9 nodes), exactly one document, and no alias inside its own anchor (a cycle). The bounds are
// checked on yaml-cpp's event stream before any node is built: an alias counts as the nodes of its
// anchor, and the scan stops at the first node past the bound, so a refusal costs a scan of the
// text, never the expansion.
#pragma once

#include <cstddef>
#include <string>

#include <yaml-cpp/yaml.h>

namespace stairlab {

struct YamlBounds {
  size_t max_bytes = size_t{16} << 20;  // 16 MiB
  size_t max_nodes = 200000;            // scalars, nulls and collections, aliases expanded
  int max_depth = 32;                   // collections nested in one another
};

// `text` as one YAML document (a null node for a text without one). A bound crossed throws a
// YamlConfigError "WHERE: ..." naming the bound and the line; a syntax error is yaml-cpp's
// YAML::ParserException, for the caller to word.
YAML::Node loadBoundedYaml(const std::string& text, const std::string& where, const YamlBounds& bounds = {});

// The bytes of the file at `path`, at most bounds.max_bytes (checked before reading and while
// reading); throws YamlConfigError "PATH: ..." when it cannot be read or is larger.
std::string readBoundedYamlFile(const std::string& path, const YamlBounds& bounds = {});

}  // namespace stairlab
