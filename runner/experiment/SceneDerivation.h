// What the gait derives from the scene when the user did not set it (issue 22): the swing apex
// from the largest rise a swing climbs, and with one foot per tread a longer single support and a
// takeoff pitched about the toe; and
// the physics rate from the engine and plant (issue 21), only when no file or override set it. A
// gait key is derived when no file or override set it, or when
// the scene key it depends on was set more specifically (the paper's experiment file writes the
// paper's 0.24 m apex; `scene.step_height_m=0.24` on the command line then derives it). Derived
// values are written into the config, so the resolved config, its hash and the stored params hold
// what ran; each comes with one line saying what was chosen. At or below the paper's rise nothing
// is derived but the one-foot-per-tread apex, timing and takeoff pivot.
#pragma once

#include <string>
#include <vector>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/ExperimentValidation.h"

namespace stairlab {

// Derives the keys above in `config` and returns one line per derived key, e.g. "gait.swing_height_m
// = 0.295 m, derived from scene.step_height_m = 0.24 m: ...". Pure: the same config and sources
// give the same values.
std::vector<std::string> deriveFromScene(ExperimentConfig& config, const KeySources& sources);

// Whether `key` is read by deriveFromScene (a sweep over it must derive per point).
bool derivationInput(const std::string& key);

}  // namespace stairlab
