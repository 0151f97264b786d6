#include "runner/common/ChildProcess.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace stairlab {

int runChildProcess(const std::vector<std::string>& argv, bool quiet, const std::string& who) {
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::fflush(nullptr);  // buffered output must not be written twice, by parent and child
  const pid_t pid = fork();
  if (pid < 0) {
    std::fprintf(stderr, "%s: fork: %s\n", who.c_str(), std::strerror(errno));
    return 2;
  }
  if (pid == 0) {
    if (quiet) {
      const int null_fd = open("/dev/null", O_WRONLY);
      if (null_fd >= 0) {
        dup2(null_fd, STDOUT_FILENO);
        dup2(null_fd, STDERR_FILENO);
      }
    }
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      std::fprintf(stderr, "%s: waitpid: %s\n", who.c_str(), std::strerror(errno));
      return 2;
    }
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 2;
}

std::string pythonWithMatplotlib() {
  const std::string python = "/usr/bin/python3";
  if (access(python.c_str(), X_OK) != 0) return {};
  return runChildProcess({python, "-c", "import matplotlib"}, true, "python3") == 0 ? python : std::string();
}

}  // namespace stairlab
