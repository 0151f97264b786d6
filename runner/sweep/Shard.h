// A shard of a sweep: run I of N takes the points whose index is I modulo N, so every shard of one
// sweep expands the same points (same hashes) on any machine and the step heights of a grid are
// spread over all shards. Each shard writes its own database; `stairlab merge` joins them.
#pragma once

#include <cstdlib>
#include <functional>
#include <string>

namespace stairlab {

struct Shard {
  int index = 0;  // I, 0 .. count - 1
  int count = 1;  // N; 1 = the whole sweep
  bool active() const { return count > 1 || index != 0; }
  bool contains(int point_index) const { return point_index % count == index; }
};

// Reads the value of --shard: "I/N" (0 <= I < N), or "slurm": I = SLURM_ARRAY_TASK_ID -
// SLURM_ARRAY_TASK_MIN, N = SLURM_ARRAY_TASK_COUNT, read through `env` (getenv by default).
// Throws std::invalid_argument "command line: --shard 'TEXT': expected ..." on bad input.
Shard parseShard(const std::string& text,
                 const std::function<const char*(const char*)>& env = [](const char* name) { return std::getenv(name); });

}  // namespace stairlab
