// The whole content of a file, read as bytes: the one reader behind experiment files, resolved
// configs, the replay template and file hashes, each of which words its own error.
#pragma once

#include <optional>
#include <string>

namespace stairlab {

// nullopt when `path` is a directory or cannot be opened or read to its end.
std::optional<std::string> readFileBytes(const std::string& path);

// Whether `path` names a regular file (following links), or anything at all: false, never an
// exception, when the path cannot be examined (a name too long, no permission; found by fuzzing).
bool isRegularFile(const std::string& path);
bool pathExists(const std::string& path);

}  // namespace stairlab
