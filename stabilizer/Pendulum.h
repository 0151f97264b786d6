// Linear inverted pendulum (paper eq. lipm): c̈ = ω² (c − z) horizontally, ω = √(g / h), its
// divergent component of motion, the exact integrators used by the stabilizer (constant ZMP) and
// by the MPC playback (constant CoM jerk), and the CoM height reference of a step up with the
// paper's "CoM lift delayed towards the end of the step".
#pragma once

#include <Eigen/Core>

namespace stairlab {

// |g| [m/s²]; gravity in W is (0, 0, −kGravity_mps2).
inline constexpr double kGravity_mps2 = 9.81;

// ω = √(g / h) [1/s] for a CoM height h [m] above the contact surface. Throws
// std::invalid_argument unless h > 0 and g > 0 (both finite).
double lipmOmega(double com_height_m, double gravity_mps2 = kGravity_mps2);

// CoM position [m], velocity [m/s] and acceleration [m/s²], all in W.
struct PendulumState {
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d comd_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d comdd_W = Eigen::Vector3d::Zero();
};

// DCM ξ = c + ċ / ω in W [m] (eq. decoupled-1: ξ̇ = ω (ξ − z)). All three coordinates are
// returned; the LIPM only uses x and y.
Eigen::Vector3d dcm(const PendulumState& state, double omega);

// ZMP of the LIPM in W [m]: (c − c̈ / ω²) horizontally; vertical coordinate c_z − g / ω², i.e. the
// contact surface height when the CoM is at h = g / ω² above it.
Eigen::Vector3d lipmZmp(const PendulumState& state, double omega,
                        double gravity_mps2 = kGravity_mps2);

// Exact state after dt_s [s] of c̈_xy = ω² (c_xy − z_xy) under a constant ZMP z (x, y of zmp_W):
//   c(t) = z + (c0 − z) cosh ωt + (ċ0 / ω) sinh ωt
//   ċ(t) = ω (c0 − z) sinh ωt + ċ0 cosh ωt,     c̈(t) = ω² (c(t) − z).
// The LIPM has no vertical dynamics: the vertical coordinate moves with its constant acceleration
// c̈_z (exact kinematics; zero for a CoM at constant height). dt_s >= 0, omega > 0 (asserted).
PendulumState integrateConstantZmp(const PendulumState& state, const Eigen::Vector3d& zmp_W,
                                   double omega, double dt_s);

// Exact state after dt_s [s] under a constant CoM jerk j [m/s³] in W (all three coordinates):
//   c(t) = c0 + ċ0 t + c̈0 t²/2 + j t³/6,  ċ(t) = ċ0 + c̈0 t + j t²/2,  c̈(t) = c̈0 + j t.
// This is the MPC's open-loop integration of its first jerk input at the control rate.
PendulumState integrateConstantJerk(const PendulumState& state, const Eigen::Vector3d& jerk_W,
                                    double dt_s);

// CoM height reference in W: height [m], vertical velocity [m/s], vertical acceleration [m/s²].
struct ComHeightReference {
  double height_W_m = 0.0;
  double velocity_mps = 0.0;
  double acceleration_mps2 = 0.0;
};

}  // namespace stairlab
