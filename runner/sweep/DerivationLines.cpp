#include "runner/sweep/DerivationLines.h"

#include <cstdio>

namespace stairlab {

void DerivationLines::print(const std::vector<std::string>& lines) {
  for (const std::string& line : lines)
    if (printed_.insert(line).second) std::fprintf(stderr, "stairlab: %s\n", line.c_str());
}

}  // namespace stairlab
