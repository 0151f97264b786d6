#include "stabilizer/Pendulum.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {

double lipmOmega(double com_height_m, double gravity_mps2) {
  if (!(com_height_m > 0.0) || !std::isfinite(com_height_m)) {
    throw std::invalid_argument("lipmOmega: com_height_m = " + std::to_string(com_height_m));
  }
  if (!(gravity_mps2 > 0.0) || !std::isfinite(gravity_mps2)) {
    throw std::invalid_argument("lipmOmega: gravity_mps2 = " + std::to_string(gravity_mps2));
  }
  return std::sqrt(gravity_mps2 / com_height_m);
}

Eigen::Vector3d dcm(const PendulumState& state, double omega) {
  assert(omega > 0.0);
  return state.com_W + state.comd_W / omega;
}

Eigen::Vector3d lipmZmp(const PendulumState& state, double omega, double gravity_mps2) {
  assert(omega > 0.0);
  const double omega2 = omega * omega;
  Eigen::Vector3d zmp_W = state.com_W - state.comdd_W / omega2;
  zmp_W.z() = state.com_W.z() - gravity_mps2 / omega2;
  return zmp_W;
}

PendulumState integrateConstantZmp(const PendulumState& state, const Eigen::Vector3d& zmp_W,
                                   double omega, double dt_s) {
  assert(omega > 0.0);
  assert(dt_s >= 0.0);
  const double ch = std::cosh(omega * dt_s);
  const double sh = std::sinh(omega * dt_s);
  PendulumState next;
  const Eigen::Vector2d offset = state.com_W.head<2>() - zmp_W.head<2>();
  const Eigen::Vector2d comd = state.comd_W.head<2>();
  const Eigen::Vector2d next_offset = offset * ch + comd * (sh / omega);
  next.com_W.head<2>() = zmp_W.head<2>() + next_offset;
  next.comd_W.head<2>() = offset * (omega * sh) + comd * ch;
  next.comdd_W.head<2>() = omega * omega * next_offset;

  const double z = state.com_W.z(), zd = state.comd_W.z(), zdd = state.comdd_W.z();
  next.com_W.z() = z + zd * dt_s + 0.5 * zdd * dt_s * dt_s;
  next.comd_W.z() = zd + zdd * dt_s;
  next.comdd_W.z() = zdd;
  return next;
}

PendulumState integrateConstantJerk(const PendulumState& state, const Eigen::Vector3d& jerk_W,
                                    double dt_s) {
  assert(dt_s >= 0.0);
  const double t = dt_s, t2 = t * t, t3 = t2 * t;
  PendulumState next;
  next.com_W = state.com_W + state.comd_W * t + state.comdd_W * (t2 / 2.0) + jerk_W * (t3 / 6.0);
  next.comd_W = state.comd_W + state.comdd_W * t + jerk_W * (t2 / 2.0);
  next.comdd_W = state.comdd_W + jerk_W * t;
  return next;
}

ComHeightReference comLiftReference(double time_s, double single_support_duration_s,
                                    double from_surface_z_W_m, double to_surface_z_W_m,
                                    double com_height_m, const ComLiftConfig& config) {
  const double T = single_support_duration_s;
  if (!(T > 0.0) || !std::isfinite(T)) {
    throw std::invalid_argument("comLiftReference: single_support_duration_s = " +
                                std::to_string(T));
  }
  const double f = config.com_lift_start_fraction;
  if (!(f >= 0.0 && f < 1.0)) {
    throw std::invalid_argument("comLiftReference: com_lift_start_fraction = " +
                                std::to_string(f));
  }
  const double t_start = f * T;
  const double lift_duration = T - t_start;
  const double t = std::clamp(time_s, 0.0, T);
  const double rise = to_surface_z_W_m - from_surface_z_W_m;

  ComHeightReference ref;
  ref.height_W_m = from_surface_z_W_m + com_height_m;
  if (t <= t_start) {
    return ref;
  }
  // Quintic smoothstep s(u) = 10u³ − 15u⁴ + 6u⁵: s, s' and s'' are 0 at u = 0, s = 1 and
  // s' = s'' = 0 at u = 1.
  const double u = (t - t_start) / lift_duration;
  const double u2 = u * u, u3 = u2 * u;
  const double s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
  const double ds = 30.0 * u2 * (1.0 - u) * (1.0 - u);
  const double dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);
  ref.height_W_m += rise * s;
  ref.velocity_mps = rise * ds / lift_duration;
  ref.acceleration_mps2 = rise * dds / (lift_duration * lift_duration);
  return ref;
}

}  // namespace stairlab
