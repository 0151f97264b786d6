// CoM height reference over a footstep plan: h above the surface that carries the weight. Each
// double support that moves the weight to a higher (or lower) tread starts a quintic lift, spread
// from `com_lift_before_s` before that double support to `com_lift_after_s` after it, i.e. delayed
// into the following single support (the paper's mitigation, Sec. IV-B: height changes disturb
// the horizontal ZMP backwards). Lifting only within the upper single support was measured to
// leave the stance knee so bent that HRP-4's shank hits the next nosing of the Airbus staircase.
// The same contact sets the highest rise: the leg just landed on the upper tread bends its knee
// forward under the still low CoM of that double support, and its shank meets the nosing of the
// riser 0.12 m ahead of its sole centre, swing or no swing. An earlier lift raises the CoM there
// until the trailing knee is straight; docs/findings/defaults.md ("The highest rise", make
// findings) gives the highest rise with the default and an earlier window. Windows may overlap
// (one foot per tread): their lifts add.
#pragma once

#include <vector>

#include "stabilizer/FootstepPlan.h"
#include "stabilizer/Pendulum.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct ComLiftConfig {
  // Delayed into the next single support, as the paper's mitigation says. An earlier window (1.0 s
  // before, 0.8 s after) climbs a higher rise but lifts before the step ends (defaults.md).
  double com_lift_before_s = 0.3;  // lift starts this long before the weight-moving double support [s]
  double com_lift_after_s = 0.6;   // and ends this long after it [s]
};

template <class V>
void visitFields(ComLiftConfig& c, V&& v) {
  v("com_lift_before_s", c.com_lift_before_s,
    FieldInfo{"s", nonNegative(10.0), "CoM lift starts this long before the double support that moves the weight up"});
  v("com_lift_after_s", c.com_lift_after_s, FieldInfo{"s", nonNegative(10.0), "CoM lift ends this long after that double support"});
}

struct ComLiftWindow {
  double start_s = 0.0;
  double end_s = 0.0;
  double delta_z_m = 0.0;  // surface height change (positive up)
};

struct ComHeightPlan {
  double com_height_m = 0.78;        // h [m]
  double initial_surface_z_m = 0.0;  // under the CoM at t = 0 (the lower start foot) [m]
  std::vector<ComLiftWindow> lifts;  // in time order
};

// Throws std::invalid_argument for negative window durations or h <= 0.
ComHeightPlan makeComHeightPlan(const FootstepPlan& plan, double com_height_m, const ComLiftConfig& config);

// Height in W [m], vertical velocity and acceleration at time t_s [s]. Allocation-free.
ComHeightReference comHeightAt(const ComHeightPlan& plan, double t_s);

}  // namespace stairlab
