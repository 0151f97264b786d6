// Where a gait-described event falls in time: the single support standing on a given tread of the
// plan, and the time at a fraction of it. Pushes on the stairs are placed this way (issue 22 §3),
// so a push "at mid single support on the third tread" follows the plan's timing, not a clock.
#pragma once

#include "stabilizer/FootstepPlan.h"

namespace stairlab {

// The step i (1..plan.numSteps()) of the first single support whose stance contact lies on
// surface `tread` (Contact::surface_id: 0 the ground, k the k-th tread, the top landing being the
// last), or 0 when no single support stands there. With both feet per tread (the paper's mode)
// tread k >= 1 is stood on first by step 2k, whose swing brings the trailing foot up from tread
// k - 1 beside the leading one; with one foot per tread by step k + 1.
int firstStepStandingOn(const FootstepPlan& plan, int tread);

// The time [s] at fraction `phase` (0: lift-off, 1: touchdown, clamped to [0, 1]) of the single
// support of step `step` (1..plan.numSteps()). Throws std::invalid_argument for another step.
double singleSupportTime(const FootstepPlan& plan, int step, double phase);

}  // namespace stairlab
