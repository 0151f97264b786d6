#include "runner/common/DataRoot.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#ifndef STAIRLAB_GIT_COMMIT
#define STAIRLAB_GIT_COMMIT "unknown"
#endif

namespace stairlab {
namespace fs = std::filesystem;

namespace {

std::string findDataRoot() {
  if (const char* env = std::getenv("STAIRLAB_DATA_DIR"); env != nullptr && *env != '\0')
    return fs::path(env).lexically_normal().string();
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path share = (exe.parent_path() / ".." / "share" / "stairlab").lexically_normal();
    if (fs::exists(share / "assets" / "hrp4" / "hrp4.urdf", ec)) return share.string();
  }
  return STAIRLAB_SOURCE_DIR;
}

}  // namespace

const std::string& dataRoot() {
  static const std::string root = findDataRoot();
  return root;
}

std::string dataPath(const std::string& relative) { return dataRoot() + "/" + relative; }

const char* builtCommit() { return STAIRLAB_GIT_COMMIT; }

}  // namespace stairlab
