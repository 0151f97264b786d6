#include "stabilizer/WalkingPlan.h"

#include <stdexcept>

namespace stairlab {

FootstepPlan makeWalkingPlan(const StairGeometry& stairs, const GaitSection& gait) {
  if (gait.footsteps == "flat") return makeFlatPlan(gait.plan.num_flat_steps, gait.plan.step_length_m, gait.plan);
  if (gait.footsteps == "stand") return makeStandPlan(gait.plan);
  if (gait.footsteps != "stairs") throw std::invalid_argument("makeWalkingPlan: footsteps = " + gait.footsteps);
  return makeStairPlan(stairs, gait.plan);
}

}  // namespace stairlab
