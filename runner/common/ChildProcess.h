// Runs a helper program (the matplotlib scripts of `plot` and `report`) in a child process, with
// fork/execv and no shell, so paths are never parsed as shell words.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

// Runs `argv` (argv[0] = executable path) and returns its exit status, 128 + signal number when
// it is killed, or 2 with a line on stderr prefixed by `who` when fork or waitpid fail. With
// `quiet`, the child's stdout and stderr go to /dev/null.
int runChildProcess(const std::vector<std::string>& argv, bool quiet, const std::string& who);

// /usr/bin/python3 when it runs and imports matplotlib, else "" (the scripts need Debian's
// python3-matplotlib).
std::string pythonWithMatplotlib();

}  // namespace stairlab
