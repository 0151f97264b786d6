#include "runner/cli/Command.h"

#include <filesystem>
#include <system_error>

#include "runner/common/CommandLineNumber.h"
#include "runner/common/OutputFile.h"

namespace stairlab {

void requireFilePath(const char* option, const std::string& path) {
  std::error_code error;
  if (!path.empty() && !isStdoutPath(path) && std::filesystem::is_directory(path, error))
    throw CommandLineError(std::string("command line: option '") + option + "': '" + path +
                           "' is a directory, expected a file path");
}

}  // namespace stairlab
