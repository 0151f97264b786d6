// The exit status of every `stairlab` command (docs/commands.md, "Exit status"), one list for the CLI and
// the sweep so that scripts and Slurm can tell a bad input from a full disk.
#pragma once

namespace stairlab {

enum ExitCode : int {
  kExitDone = 0,            // everything asked for was done (a fall is a result, not a failure)
  kExitSomeRunsFailed = 1,  // the command ran, some runs errored (their reasons are stored)
  kExitBadInput = 2,        // bad command line, experiment, scene, URDF or database: nothing run or written
  kExitStorageFailed = 3,   // a result, trace or database write failed (disk full, read-only, ...)
  kExitInterrupted = 130,   // stopped by SIGINT/SIGTERM; finished work kept
};

}  // namespace stairlab
