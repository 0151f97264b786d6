// The process's stdin, stdout and stderr: kept on descriptors 0-2 so that no file a command opens
// lands there (with stdout closed, printf would write into that file), and stdout's fate checked
// when a command ends, so that a lost printout never exits 0.
#pragma once

#include <string>

namespace stairlab {

// Opens /dev/null read-only on each of descriptors 0, 1 and 2 that is closed: reading it gives end
// of file and writing to it fails with EBADF, as on the closed descriptor.
void reserveStandardStreams();

// Flushes std::cout and stdout. "" when everything written to them reached stdout, otherwise the
// reason ("No space left on device", "Bad file descriptor").
std::string stdoutWriteError();

}  // namespace stairlab
