// The footstep plan an experiment walks: its staircase's steps, flat steps, or none (a stand), as
// gait.footsteps says.
#pragma once

#include "stabilizer/FootstepPlan.h"
#include "stabilizer/StabilizerConfig.h"

namespace stairlab {

// gait.footsteps "stairs": makeStairPlan(stairs, gait.plan); "flat": makeFlatPlan with
// num_flat_steps and flat_step_length_m; "stand": makeStandPlan(gait.plan). Throws std::invalid_argument for another name or a
// plan the builders refuse (the experiment loader checks these first, naming the key).
FootstepPlan makeWalkingPlan(const StairGeometry& stairs, const GaitSection& gait);

}  // namespace stairlab
