// Touchdown of the swing foot detected from the sensors, as the paper's code does: the sole
// within a distance of its planned contact and the foot's sensed vertical force above a
// threshold, in the last third of single support (the code's window). The controller ends single support
// on it instead of waiting for the timed end, so an early contact is not pressed on as a swing.
#pragma once

#include <Eigen/Core>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct TouchdownConfig {
  double touchdown_distance_m = 0.03;   // controller-facts: sole within 3 cm of its target, per axis
  double touchdown_force_n = 50.0;      // controller-facts: F_z > 50 N
  double touchdown_min_progress = 2.0 / 3.0;  // controller-facts: only in the last third of SS
  // Window after a touchdown over which its vertical force peak is taken (project choice: the
  // impact of a 39 kg robot's foot is over within tens of ms; 0.1 s is the paper's landing phase).
  double touchdown_force_window_s = 0.1;
  bool touchdown_switches_phase = true; // false: single support always lasts its planned time
};

template <class V>
void visitFields(TouchdownConfig& c, V&& v) {
  v("touchdown_distance_m", c.touchdown_distance_m,
    FieldInfo{"m", positive(1.0), "touchdown: the sole within this distance of its planned contact on each axis"});
  v("touchdown_force_n", c.touchdown_force_n,
    FieldInfo{"N", nonNegative(1e4), "touchdown: and the foot's sensed vertical force above this"});
  v("touchdown_min_progress", c.touchdown_min_progress,
    FieldInfo{"1", interval(0.0, 1.0), "touchdown is looked for from this fraction of single support on"});
  v("touchdown_force_window_s", c.touchdown_force_window_s,
    FieldInfo{"s", positive(10.0), "the vertical force peak after a touchdown is taken over this window"});
  v("touchdown_switches_phase", c.touchdown_switches_phase,
    FieldInfo{"", Domain{}, "a detected touchdown ends single support (false: timed phases only)"});
}

// What the detector reads in one cycle, all in W.
struct TouchdownInput {
  double single_support_progress = 0.0;                    // (t − start) / duration, in [0, 1]
  Eigen::Vector3d sole_position_W = Eigen::Vector3d::Zero();   // estimated (observer) [m]
  Eigen::Vector3d target_position_W = Eigen::Vector3d::Zero(); // planned landing contact [m]
  double vertical_force_n = 0.0;                           // sensed, ground on the foot [N]
};

// True when progress >= touchdown_min_progress, |sole − target| <= touchdown_distance_m on each
// axis (the paper's code) and
// F_z > touchdown_force_n.
bool touchdownDetected(const TouchdownInput& input, const TouchdownConfig& config);

}  // namespace stairlab
