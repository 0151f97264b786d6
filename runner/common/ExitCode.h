// The exit status of every `stairlab` command (docs/commands.md, "Exit status"), one list for the CLI and
// the sweep so that scripts and Slurm can tell a bad input from a full disk.
#pragma once

#include <cstdio>
#include <new>  // std::bad_alloc, caught beside exitOutOfMemory()

namespace stairlab {

enum ExitCode : int {
  kExitDone = 0,            // everything asked for was done (a fall is a result, not a failure)
  kExitSomeRunsFailed = 1,  // the command ran, some runs errored (their reasons are stored)
  kExitBadInput = 2,        // bad command line, experiment, scene, URDF or database: nothing run or written
  kExitStorageFailed = 3,   // a result, trace or database write failed (disk full, read-only, ...), or memory ran out
  kExitInterrupted = 130,   // stopped by SIGINT/SIGTERM; finished work kept
};

// Running out of memory (std::bad_alloc) is a failed resource, never bad input: one line on stderr,
// then exit 3. Every command that catches std::exception catches std::bad_alloc first with this.
inline int exitOutOfMemory() {
  std::fflush(stdout);
  std::fprintf(stderr, "stairlab: out of memory (std::bad_alloc)\n");
  return kExitStorageFailed;
}

}  // namespace stairlab
