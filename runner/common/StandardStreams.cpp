#include "runner/common/StandardStreams.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>

namespace stairlab {

void reserveStandardStreams() {
  for (int fd = STDIN_FILENO; fd <= STDERR_FILENO; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    const int opened = ::open("/dev/null", O_RDONLY);
    if (opened >= 0 && opened != fd) {
      ::dup2(opened, fd);
      ::close(opened);
    }
  }
}

std::string stdoutWriteError() {
  const bool stream_failed = !std::cout.flush().good();
  errno = 0;
  const bool flush_failed = std::fflush(stdout) != 0;
  int error = flush_failed ? errno : 0;
  if (!flush_failed && !stream_failed && !std::ferror(stdout)) return "";
  // An earlier flush failed and stdio kept no reason: an empty write asks the descriptor again.
  if (error == 0 && ::write(STDOUT_FILENO, "", 0) < 0) error = errno;
  return error != 0 ? std::strerror(error) : "write error";
}

}  // namespace stairlab
