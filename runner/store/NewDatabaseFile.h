// A database file that appears only once complete (`stairlab merge` into a new output): built at
// a temporary path beside its target, in any parent folders it needs, and renamed onto the target
// by commit(). Destroyed uncommitted, it removes the temporary file, the -wal, -shm and -journal
// SQLite made beside it, and the folders it created: a failed command leaves no new file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace stairlab {

class NewDatabaseFile {
 public:
  // `target` absent or empty (0 bytes). Throws ResultsDatabaseError when a -wal file lies beside
  // the target (SQLite would read it as the new file's contents), StorageError when the folders
  // or the temporary file cannot be made.
  explicit NewDatabaseFile(const std::string& target);
  NewDatabaseFile(const NewDatabaseFile&) = delete;
  NewDatabaseFile& operator=(const NewDatabaseFile&) = delete;
  ~NewDatabaseFile();

  // Where to build the database ("TARGET.tmp.PID"); close every connection to it before commit().
  const std::string& path() const { return temporary_; }
  // Renames the finished file onto the target, which must still be absent or empty. Throws
  // StorageError (the temporary file is then removed by the destructor).
  void commit();

 private:
  std::string target_;
  std::string temporary_;
  std::vector<std::filesystem::path> made_folders_;  // outermost first
  bool committed_ = false;
};

}  // namespace stairlab
