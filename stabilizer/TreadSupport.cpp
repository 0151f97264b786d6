#include "stabilizer/TreadSupport.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace stairlab {

int firstStepStandingOn(const FootstepPlan& plan, int tread) {
  for (int step = 1; step <= plan.numSteps(); ++step)
    if (plan.contacts[step].surface_id == tread) return step;  // step i stands on contacts[i]
  return 0;
}

double singleSupportTime(const FootstepPlan& plan, int step, double phase) {
  if (step < 1 || step > plan.numSteps() || plan.numPhases() < 2 * step)
    throw std::invalid_argument("singleSupportTime: step " + std::to_string(step) + " of a plan of " +
                                std::to_string(plan.numSteps()) + " steps");
  // Phase 2i - 1 is step i's single support; it starts where phase 2i - 2 ends.
  const double start = plan.phase_end_s[2 * step - 2], end = plan.phase_end_s[2 * step - 1];
  return start + std::clamp(phase, 0.0, 1.0) * (end - start);
}

}  // namespace stairlab
