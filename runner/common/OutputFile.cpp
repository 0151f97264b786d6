#include "runner/common/OutputFile.h"

#include <fcntl.h>
#include <linux/magic.h>
#include <sys/stat.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "runner/common/StorageError.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxLinkHops = 40;          // the kernel's own limit before ELOOP
constexpr int kTemporaryAttempts = 100;   // names tried beside a target before giving up

std::atomic<unsigned> next_temporary{0};

std::string folderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

bool onProcFs(const std::string& folder) {
  struct statfs info {};
  return ::statfs(folder.c_str(), &info) == 0 && info.f_type == PROC_SUPER_MAGIC;
}

// Where a write to a path lands: the end of its chain of symbolic links, or the first link that
// lies in /proc (those name open files, not paths: /dev/stdout -> /proc/self/fd/1 -> "pipe:[7]").
struct Landing {
  std::string file;
  bool proc_link = false;
  int error = 0;  // errno of a link that cannot be followed; a missing file is no error
};

Landing landing(const std::string& path) {
  std::string p = path;
  for (int hop = 0; hop < kMaxLinkHops; ++hop) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) return {p, false, errno == ENOENT ? 0 : errno};
    if (!S_ISLNK(st.st_mode)) return {p};
    const std::string folder = folderOf(p);
    if (onProcFs(folder)) return {p, true};
    char buffer[PATH_MAX];
    const ssize_t n = ::readlink(p.c_str(), buffer, sizeof buffer);
    if (n < 0) return {p, false, errno};
    if (n == 0 || static_cast<size_t>(n) == sizeof buffer) return {p, false, ENAMETOOLONG};
    const std::string link(buffer, static_cast<size_t>(n));
    p = link[0] == '/' ? link : folder + "/" + link;
  }
  return {p, false, ELOOP};
}

// The descriptor of this process a /proc link names ("/proc/self/fd/1", "/dev/fd/4"), or -1.
int ownDescriptor(const std::string& link) {
  std::error_code error;
  const fs::path folder = fs::canonical(folderOf(link), error);
  if (error || folder != fs::path("/proc/" + std::to_string(::getpid()) + "/fd")) return -1;
  const std::string name = fs::path(link).filename().string();
  if (name.empty() || name.size() > 9 || name.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(name);
}

// A new file "<target>.tmp.<pid>.<n>" beside `target`; never one that exists (nor a link there).
int createTemporary(const std::string& target, mode_t mode, std::string& temporary) {
  for (int attempt = 0; attempt < kTemporaryAttempts; ++attempt) {
    temporary = target + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(next_temporary++);
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  return -1;
}

}  // namespace

bool isStdoutPath(const std::string& path) { return path == "-"; }

std::string outputName(const std::string& path) { return isStdoutPath(path) ? "stdout" : path; }

std::string cannotWrite(const std::string& path, const char* what, const std::string& reason) {
  return isStdoutPath(path) ? "stdout: cannot write: " + reason : path + ": cannot write " + what + ": " + reason;
}

void requireOneStdout(const char* option_a, const std::string& a, const char* option_b, const std::string& b) {
  if (isStdoutPath(a) && isStdoutPath(b))
    throw std::invalid_argument(std::string("command line: options '") + option_a + "' and '" + option_b +
                                "' are both - (stdout): give one of them a file");
}

std::FILE* printoutStream(std::initializer_list<std::string> output_paths) {
  for (const std::string& path : output_paths)
    if (isStdoutPath(path)) return stderr;
  return stdout;
}

OutputFile::OutputFile(const std::string& path, const OutputOptions& options) : path_(path), what_(options.what) {
  if (isStdoutPath(path)) {
    file_ = stdout;
    owns_file_ = false;
    return;
  }
  const Landing land = landing(path);
  if (land.error != 0) fail(land.error);
  if (land.proc_link) {
    openThrough(land.file);
    return;
  }
  struct stat st {};
  const bool exists = ::stat(land.file.c_str(), &st) == 0;
  if (exists && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
    openThrough(path);
    return;
  }
  // A regular file or none; a directory gets a temporary file too, which the rename refuses.
  target_ = land.file;
  if (exists && S_ISREG(st.st_mode)) {
    keep_mode_ = true;
    mode_ = st.st_mode & 07777;
  }
  if (options.create_folders) {
    std::error_code error;
    fs::create_directories(folderOf(target_), error);
    if (error) fail(error.value());
  }
  std::string temporary;
  // Never more open than the file it replaces, even before commit() restores its bits exactly.
  const int fd = createTemporary(target_, keep_mode_ ? mode_ : options.mode, temporary);
  if (fd < 0) fail(errno);
  temporary_ = temporary;
  file_ = ::fdopen(fd, "w");
  if (file_ == nullptr) {
    const int error = errno;
    ::close(fd);
    fail(error);
  }
}

void OutputFile::openThrough(const std::string& path) {
  const int own = ownDescriptor(path);
  if (own == STDOUT_FILENO || own == STDERR_FILENO) {
    file_ = own == STDOUT_FILENO ? stdout : stderr;
    owns_file_ = false;
    return;
  }
  const int fd = own >= 0 ? ::fcntl(own, F_DUPFD_CLOEXEC, 3) : ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) fail(errno);
  file_ = ::fdopen(fd, "w");
  if (file_ == nullptr) {
    const int error = errno;
    ::close(fd);
    fail(error);
  }
}

OutputFile::~OutputFile() {
  if (file_ != nullptr && owns_file_) std::fclose(file_);
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
}

void OutputFile::check(bool ok) {
  if (!ok && error_ == 0) error_ = errno != 0 ? errno : EIO;
}

void OutputFile::write(const std::string& text) {
  errno = 0;
  check(std::fwrite(text.data(), 1, text.size(), file_) == text.size());
}

void OutputFile::commit() {
  errno = 0;
  check(std::fflush(file_) == 0);
  if (error_ == 0 && std::ferror(file_)) error_ = EIO;
  if (!temporary_.empty()) {
    if (error_ == 0 && ::fsync(::fileno(file_)) != 0) error_ = errno;
    if (error_ == 0 && keep_mode_ && ::fchmod(::fileno(file_), mode_) != 0) error_ = errno;
  }
  if (owns_file_ && std::fclose(file_) != 0 && error_ == 0) error_ = errno;
  file_ = nullptr;
  if (error_ != 0) fail(error_);
  if (!temporary_.empty()) {
    if (::rename(temporary_.c_str(), target_.c_str()) != 0) fail(errno);
    temporary_.clear();
  }
}

void OutputFile::fail(int error) {
  if (file_ != nullptr && owns_file_) std::fclose(file_);
  file_ = nullptr;
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
  temporary_.clear();
  throw StorageError(cannotWrite(path_, what_.c_str(), std::strerror(error)));
}

void writeOutputFile(const std::string& path, const std::string& text, const OutputOptions& options) {
  std::error_code error;
  if (!isStdoutPath(path) && fs::is_directory(path, error))
    throw StorageError(cannotWrite(path, options.what, "is a directory"));
  OutputFile out(path, options);
  out.write(text);
  out.commit();
}

}  // namespace stairlab
