// `stairlab push-limit FILE [key=value ...] --db DB [--directions ...] [--seeds ...] [--max-impulse N]
// [--tolerance N] [--jobs N]`: the largest impulse the experiment survives in each direction and
// noise seed, by bisection over simulation.plant.push_impulse_ns with one run per probe
// (PushLimit.h), stored as runs and in the push_limits table, printed as a table.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

struct PushLimitOptions {
  std::string experiment_path;
  std::vector<std::string> overrides;  // fixed key=value words of every run
  std::string db_path;
  std::string directions = "forward,backward,left,right";
  std::string seeds = "0";             // simulation.noise_seed values, comma-separated
  double max_impulse_ns = 64.0;
  double tolerance_ns = 1.0;
  int jobs = 0;
  std::string executable;              // empty: this process's binary
  double run_timeout_s = 0.0;
};

// Exit code: 0 done, 1 runs failed, 2 bad input (nothing written), 3 storage failed, 130 interrupted.
int runPushLimitCommand(const PushLimitOptions& options);

// Refuses (std::invalid_argument, naming the key) override words that are not one key=value, a
// sweep key, or a key the bisection sets itself (push_impulse_ns, push_direction, noise_seed).
void checkPushLimitOverrides(const std::vector<std::string>& overrides);

}  // namespace stairlab
