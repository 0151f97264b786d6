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

}  // namespace stairlab
