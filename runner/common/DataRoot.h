// Where stairlab finds its data (assets/, experiments/, the plot, report and replay helpers): the
// installed share folder beside the binary, else this build's source tree, so an installed
// binary runs from any directory without the checkout.
#pragma once

#include <string>

namespace stairlab {

// STAIRLAB_DATA_DIR when set; else <binary>/../share/stairlab when it holds assets/hrp4/hrp4.urdf
// (the `cmake --install` layout); else the source tree the binary was built from. No trailing '/'.
const std::string& dataRoot();

// dataRoot() + "/" + relative.
std::string dataPath(const std::string& relative);

// The commit the binary was configured from (`git rev-parse HEAD` at cmake time), "unknown"
// outside a git checkout: the installed binary's provenance when its data root is no checkout.
const char* builtCommit();

}  // namespace stairlab
