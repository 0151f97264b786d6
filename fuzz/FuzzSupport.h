// What every fuzz target of fuzz/ shares: the input as a file (most entry points read a path) and
// the contract check: an entry point may throw only the exception its header documents, with a
// message; anything else (another type, an empty message) aborts, which libFuzzer reports as a
// crash. ASan and UBSan abort on memory errors and undefined behaviour by themselves.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <typeinfo>

namespace stairlab::fuzz {

inline std::string bytesOf(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

// A private folder under $TMPDIR (or /tmp) for this process, made on first use.
inline const std::string& scratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/stairlab-fuzz-XXXXXX";
    if (!mkdtemp(pattern.data())) {
      std::perror("stairlab fuzz: mkdtemp");
      std::abort();
    }
    return pattern;
  }();
  return dir;
}

// Writes `bytes` to scratchDir()/name (replacing it) and returns the path.
inline std::string writeScratchFile(const std::string& name, const std::string& bytes) {
  const std::string path = scratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) {
    std::fprintf(stderr, "stairlab fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

[[noreturn]] inline void contractBroken(const char* what, const std::string& detail) {
  std::fprintf(stderr, "stairlab fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

// For expectOnly<NeverThrown>: code that must not throw at all.
struct NeverThrown : std::exception {};
// Thrown by a target's own callback to end an input early (a pass); expectOnly lets it through.
struct Enough {};

// Runs `f`; returns true when it returned, false when it threw an `Allowed` (with a message).
// Any other exception breaks the entry point's contract and aborts.
template <class Allowed, class F>
bool expectOnly(F&& f) {
  try {
    f();
    return true;
  } catch (const Allowed& e) {
    if (std::string(e.what()).empty()) contractBroken("empty error message", typeid(e).name());
    return false;
  } catch (const Enough&) {
    throw;
  } catch (const std::exception& e) {
    contractBroken((std::string("undocumented exception ") + typeid(e).name()).c_str(), e.what());
  } catch (...) {
    contractBroken("undocumented exception", "not a std::exception");
  }
}

}  // namespace stairlab::fuzz
