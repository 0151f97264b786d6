// `stairlab compare DB_A DB_B` or `stairlab compare DB --experiments A B`: lines up the done runs
// of two databases (or of two experiments in one) that ran the same resolved config (same config
// hash: config and model files alike) and prints, per metric, how many common configs differ and
// by how much, then each difference with the parameters that tell the configs apart.
#pragma once

#include <string>

namespace stairlab {

struct CompareOptions {
  std::string db_a, db_b;            // db_b empty: two experiments of db_a
  std::string experiment_a, experiment_b;  // with one database: the two experiment names
  int max_lines = 40;                // differences listed one by one at most
};

// Exit code: 0 (differences are a result), 2 bad input (a database or experiment missing).
int runCompareCommand(const CompareOptions& options);

}  // namespace stairlab
