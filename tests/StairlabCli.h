// The `stairlab` binary as the integration tests run it: its path (STAIRLAB_BINARY, else beside
// the test executable), one run from the source directory with stdout and stderr captured, and
// the check that each of a list of bad command lines is refused in one line, exit 2.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "runner/common/ExitCode.h"

namespace stairlab::test_support {

inline std::string stairlabBinary() {
  if (const char* env = std::getenv("STAIRLAB_BINARY"); env && *env) return env;
  return (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "stairlab").string();
}

inline std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

struct CliResult {
  int status = -1;
  std::string out, err;
};

// Runs the binary with `args` (single-quoted for the shell) from the source directory, stderr to
// dir/stderr, stdout to dir/stdout or as `stdout_redirect` says (">'FILE'", ">/dev/full", ">&-"
// for closed); `out` is empty unless it went to dir/stdout.
inline CliResult runStairlab(const std::vector<std::string>& args, const std::filesystem::path& dir,
                             const std::string& stdout_redirect = "") {
  std::string command = "cd '" + std::string(STAIRLAB_SOURCE_DIR) + "' && '" + stairlabBinary() + "'";
  for (const auto& a : args) command += " '" + a + "'";
  const std::filesystem::path out = dir / "stdout", err = dir / "stderr";
  std::filesystem::remove(out);
  command += " " + (stdout_redirect.empty() ? ">'" + out.string() + "'" : stdout_redirect) + " 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readText(out), readText(err)};
}

// A command line and the one line it must print on stderr ("stairlab: ...", no newline).
struct BadInputCase {
  std::vector<std::string> args;
  std::string message;
};

// Each case, run from `dir`, exits 2 (bad input) with exactly its message on stderr and nothing
// on stdout.
inline void expectBadInput(const std::vector<BadInputCase>& cases, const std::filesystem::path& dir) {
  for (const BadInputCase& c : cases) {
    std::string words;
    for (const auto& a : c.args) words += " " + a;
    const CliResult r = runStairlab(c.args, dir);
    EXPECT_EQ(r.status, kExitBadInput) << "stairlab" << words;
    EXPECT_EQ(r.err, c.message + "\n") << "stairlab" << words;
    EXPECT_EQ(r.out, "") << "stairlab" << words;
  }
}

}  // namespace stairlab::test_support
