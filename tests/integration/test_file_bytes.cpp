// readFileBytes: a file's exact bytes (binary: NUL and CR kept), and nullopt for a missing file
// or a directory, which each caller turns into its own one-line error.
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "runner/common/FileBytes.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

TEST(FileBytes, ReadsTheExactBytesOrNothing) {
  char pattern[] = "/tmp/stairlab-bytes-XXXXXX";
  const fs::path dir = ::mkdtemp(pattern);
  const std::string bytes("a\r\nb\0c\xff", 7);
  std::ofstream(dir / "f.bin", std::ios::binary) << bytes;
  const std::optional<std::string> read = readFileBytes((dir / "f.bin").string());
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(*read, bytes);
  std::ofstream(dir / "empty.txt");
  EXPECT_EQ(readFileBytes((dir / "empty.txt").string()), std::string());
  EXPECT_FALSE(readFileBytes((dir / "missing.txt").string()).has_value());
  EXPECT_FALSE(readFileBytes(dir.string()).has_value());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stairlab
