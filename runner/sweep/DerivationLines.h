// The gait's scene-derivation lines (runner/experiment/SceneDerivation.h) as a command prints them
// on stderr: each distinct line once per command, however often it plans the same scenes (a sweep
// validates and then runs its points, a tuning plans every evaluation, push-limit every probe).
#pragma once

#include <set>
#include <string>
#include <vector>

namespace stairlab {

class DerivationLines {
 public:
  // "stairlab: LINE" on stderr for each of `lines` not printed before by this object.
  void print(const std::vector<std::string>& lines);

 private:
  std::set<std::string> printed_;
};

}  // namespace stairlab
