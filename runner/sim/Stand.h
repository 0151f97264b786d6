// `stairlab stand`: the robot held at a posture by its position servos on a scene, measured with
// its own sensors against ground truth. Checks the physics set-up before any controller runs.
#pragma once

#include <string>
#include <type_traits>

#include <Eigen/Dense>

#include "runner/sim/SimWorld.h"
#include "runner/common/Json.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct StandResult {
  double duration_s = 0.0;
  double base_drift_m = 0.0;
  double base_tilt_rad = 0.0;
  double force_ratio = 0.0;
  double truth_force_ratio = 0.0;
  Eigen::Vector2d cop_left_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_right_m = Eigen::Vector2d::Zero();
  double foot_slip_max_m = 0.0;
  double sensor_force_error_max_n = 0.0;
  double sensor_cop_error_max_m = 0.0;
  std::string non_foot_contact;
  double physics_step_median_us = 0.0;
  double realtime_factor = 0.0;
  double wall_time_s = 0.0;

  JsonObject toJson() const;
};

// "The second half" is the second half of the simulated time, once the robot has settled.
template <class R>
  requires std::is_same_v<std::remove_const_t<R>, StandResult>
void visitFields(R& r, auto&& v) {
  v("duration_s", r.duration_s, FieldInfo{"s", positive(), "simulated time"});
  v("base_drift_m", r.base_drift_m, FieldInfo{"m", nonNegative(), "distance between the root link's start and end positions"});
  v("base_tilt_rad", r.base_tilt_rad, FieldInfo{"rad", nonNegative(), "largest tilt of the root link's z axis from vertical"});
  v("force_ratio", r.force_ratio, FieldInfo{"1", nonNegative(), "Σ sensed vertical ankle forces / (m g), mean over the second half"});
  v("truth_force_ratio", r.truth_force_ratio, FieldInfo{"1", nonNegative(), "the same from the contact manifolds (ground truth)"});
  v("cop_left_m", r.cop_left_m, FieldInfo{"m", {}, "sensed CoP (x, y) in the left sole frame, mean over the second half"});
  v("cop_right_m", r.cop_right_m, FieldInfo{"m", {}, "sensed CoP (x, y) in the right sole frame, mean over the second half"});
  v("foot_slip_max_m", r.foot_slip_max_m, FieldInfo{"m", nonNegative(), "largest horizontal displacement of a sole frame from its start"});
  v("sensor_force_error_max_n", r.sensor_force_error_max_n,
    FieldInfo{"N", nonNegative(), "max ‖sensed − manifold‖ foot force over the second half"});
  v("sensor_cop_error_max_m", r.sensor_cop_error_max_m,
    FieldInfo{"m", nonNegative(), "max ‖sensed − manifold‖ CoP over the second half"});
  v("non_foot_contact", r.non_foot_contact, FieldInfo{"", {}, "a non-foot link that touched the world, or empty"});
  v("physics_step_median_us", r.physics_step_median_us, FieldInfo{"µs", nonNegative(), "median wall time of one physics step"});
  v("realtime_factor", r.realtime_factor, FieldInfo{"1", nonNegative(), "simulated time / wall time"});
  v("wall_time_s", r.wall_time_s, FieldInfo{"s", nonNegative(), "wall time of the simulation loop"});
}

// Holds `q0` (servo targets fixed) for `duration_s` on the world's scene, from rest.
StandResult runStand(SimWorld& world, const Configuration& q0, double duration_s);

// CoP in a sole frame from a wrench [torque; force] about the sole origin in that frame.
Eigen::Vector2d copOf(const Vector6d& wrench_sole);

}  // namespace stairlab
