#include "runner/sweep/Shard.h"

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

namespace stairlab {
namespace {

// A whole non-negative decimal integer, or -1.
long long wholeNumber(const std::string& text) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoll(text);
}

}  // namespace

Shard parseShard(const std::string& text, const std::function<const char*(const char*)>& env) {
  std::string where = "command line: --shard '";
  where += text;
  where += "': ";
  long long index = -1, count = -1;
  if (text == "slurm") {
    const auto read = [&](const char* name) {
      const char* value = env(name);
      if (!value) throw std::invalid_argument(where + name + " is not set (expected inside a Slurm array task)");
      const long long n = wholeNumber(value);
      if (n < 0) throw std::invalid_argument(where + name + " = '" + std::string(value) + "': expected a whole number >= 0");
      return n;
    };
    count = read("SLURM_ARRAY_TASK_COUNT");
    index = read("SLURM_ARRAY_TASK_ID") - read("SLURM_ARRAY_TASK_MIN");
  } else {
    const size_t slash = text.find('/');
    if (slash != std::string::npos) {
      index = wholeNumber(text.substr(0, slash));
      count = wholeNumber(text.substr(slash + 1));
    }
    if (index < 0 || count < 1) throw std::invalid_argument(where + "expected I/N with whole numbers 0 <= I < N, or slurm");
  }
  if (count < 1 || index < 0 || index >= count)
    throw std::invalid_argument(where + "shard " + std::to_string(index) + " of " + std::to_string(count) +
                                ": expected 0 <= I < N");
  return Shard{static_cast<int>(index), static_cast<int>(count)};
}

}  // namespace stairlab
