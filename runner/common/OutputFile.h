// An output of a command (result JSON, trace, CSV, page, image, script), written so that it never
// destroys what is at its path and never exits 0 after a lost write. Where it lands:
//   "-"                        stdout;
//   a regular file, or none    a temporary file beside it, renamed over it by commit(): the file
//                              is whole or as it was (a replaced file keeps its permission bits);
//   a symbolic link            the same for the file the link resolves to; the link is kept;
//   anything else              opened and written through, no rename: character devices
//                              (/dev/null, /dev/full), FIFOs, /dev/stdout and the other
//                              /proc/self/fd links (an open descriptor of this process is
//                              written through that descriptor: /dev/stdout is stdout);
//   a directory                refused (by the rename, at commit()).
// Every failure, a short or failed write included, is a StorageError (exit 3) worded by
// cannotWrite() below.
#pragma once

#include <sys/types.h>

#include <cstdio>
#include <initializer_list>
#include <string>

namespace stairlab {

struct OutputOptions {
  const char* what = "file";    // the word in messages: "cannot write <what>"
  bool create_folders = false;  // create the missing folders above the target
  mode_t mode = 0666;           // permission bits of a new file, before the umask
};

// The path that means stdout on the command line.
bool isStdoutPath(const std::string& path);
// The output's name in messages: "stdout" for "-", else the path.
std::string outputName(const std::string& path);
// The message of a failed output: "<path>: cannot write <what>: <reason>", or for "-" (and the
// printout) "stdout: cannot write: <reason>".
std::string cannotWrite(const std::string& path, const char* what, const std::string& reason);

// Two outputs cannot share stdout: throws std::invalid_argument "command line: options '--a' and
// '--b' are both - (stdout): give one of them a file".
void requireOneStdout(const char* option_a, const std::string& a, const char* option_b, const std::string& b);

// Where a command prints its report: stdout, or stderr when one of its outputs is "-", so that the
// report never mixes into that output.
std::FILE* printoutStream(std::initializer_list<std::string> output_paths);

class OutputFile {
 public:
  // Opens the output (a temporary file, the device or stdout). Throws StorageError.
  explicit OutputFile(const std::string& path, const OutputOptions& options = {});
  // Without commit(): a temporary file is removed and the target left as it was.
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // The stream to write to; a caller writing to it reports each result with check().
  std::FILE* stream() const { return file_; }
  // Records a failed write (ok false) with the errno it left; commit() then throws.
  void check(bool ok);
  void write(const std::string& text);
  // Flushes and closes (stdout: flushes only), syncs a temporary file and renames it over its
  // target. Throws StorageError with the reason of the first write that failed.
  void commit();

 private:
  void openThrough(const std::string& path);
  [[noreturn]] void fail(int error);

  std::string path_, what_;
  std::string target_;     // the file renamed over; empty when written through
  std::string temporary_;  // beside target_
  std::FILE* file_ = nullptr;
  bool owns_file_ = true;  // false for stdout and stderr
  bool keep_mode_ = false;
  mode_t mode_ = 0;        // target_'s permission bits, restored on the temporary when keep_mode_
  int error_ = 0;          // errno of the first failed write
};

// Writes `text` to `path` as above, creating the folders above it. "<path>: cannot write file:
// is a directory" for a directory.
void writeOutputFile(const std::string& path, const std::string& text, const OutputOptions& options = {.create_folders = true});

}  // namespace stairlab
