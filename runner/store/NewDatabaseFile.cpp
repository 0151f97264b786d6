#include "runner/store/NewDatabaseFile.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "runner/common/Json.h"
#include "runner/common/StorageError.h"
#include "runner/store/ResultsDatabase.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSidecars[] = {"", "-wal", "-shm", "-journal"};

void removeWithSidecars(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : kSidecars) fs::remove(path + suffix, ec);
}

// "<target>.tmp.<pid>": the database is built there and renamed over the target when complete.
std::string temporaryPathBeside(const std::string& target) { return target + ".tmp." + std::to_string(::getpid()); }

bool absentOrEmpty(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return true;
  return fs::is_regular_file(path, ec) && fs::file_size(path, ec) == 0;
}

}  // namespace

NewDatabaseFile::NewDatabaseFile(const std::string& target) : target_(target), temporary_(temporaryPathBeside(target)) {
  std::error_code ec;
  if (fs::exists(target_ + "-wal", ec))
    throw ResultsDatabaseError(target_ + "-wal: exists without its database (" + target_ +
                               " absent or empty): SQLite would read it as the new file; remove it or choose another path");
  const fs::path parent = fs::path(target_).parent_path();
  for (fs::path folder = parent; !folder.empty() && !fs::exists(folder, ec); folder = folder.parent_path())
    made_folders_.insert(made_folders_.begin(), folder);
  if (!parent.empty() && !fs::exists(parent, ec)) {
    fs::create_directories(parent, ec);
    if (ec) {
      for (auto folder = made_folders_.rbegin(); folder != made_folders_.rend(); ++folder) fs::remove(*folder, ec);
      throw StorageError(parent.string() + ": cannot create folder: " + ec.message());
    }
  }
  removeWithSidecars(temporary_);  // a leftover of a killed process of the same pid
}

NewDatabaseFile::~NewDatabaseFile() {
  if (committed_) return;
  removeWithSidecars(temporary_);
  std::error_code ec;
  for (auto folder = made_folders_.rbegin(); folder != made_folders_.rend(); ++folder) fs::remove(*folder, ec);
}

void NewDatabaseFile::commit() {
  std::error_code ec;
  if (fs::exists(temporary_ + "-wal", ec))
    throw StorageError(temporary_ + ": its -wal file is still there after its last connection closed: not renamed to " +
                       target_);
  if (!absentOrEmpty(target_))
    throw StorageError(target_ + ": was created by another process meanwhile: left as it is, nothing merged into it");
  // No replace unless the target is the empty file checked above (renameat2 refuses a target that
  // appeared since; file systems without RENAME_NOREPLACE get a plain rename).
  int rc = fs::exists(target_, ec) ? std::rename(temporary_.c_str(), target_.c_str())
                                   : renameat2(AT_FDCWD, temporary_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE);
  if (rc != 0 && (errno == EINVAL || errno == ENOSYS || errno == ENOTSUP))
    rc = std::rename(temporary_.c_str(), target_.c_str());
  if (rc != 0)
    throw StorageError(target_ + ": cannot rename " + temporary_ + " onto it: " + std::strerror(errno));
  committed_ = true;
}

}  // namespace stairlab
