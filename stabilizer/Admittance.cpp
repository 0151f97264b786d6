#include "stabilizer/Admittance.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {

const char* toString(ComAdmittanceMode mode) {
  switch (mode) {
    case ComAdmittanceMode::kAcceleration: return "acceleration";
    case ComAdmittanceMode::kLeakyVelocity: return "leaky_velocity";
    case ComAdmittanceMode::kIntegrated: return "integrated";
  }
  return nullptr;
}

bool parse(std::string_view text, ComAdmittanceMode& mode) {
  if (text == "acceleration") {
    mode = ComAdmittanceMode::kAcceleration;
    return true;
  }
  if (text == "leaky_velocity") {
    mode = ComAdmittanceMode::kLeakyVelocity;
    return true;
  }
  if (text == "integrated") {
    mode = ComAdmittanceMode::kIntegrated;
    return true;
  }
  return false;
}

Eigen::Vector2d footDampingVelocity(const Eigen::Vector2d& cop_target_m,
                                    const Eigen::Matrix<double, 6, 1>& measured_wrench,
                                    const AdmittanceConfig& config) {
  const Eigen::Vector3d torque = measured_wrench.head<3>();
  const Eigen::Vector3d force = measured_wrench.tail<3>();
  const Eigen::Vector3d cop_target(cop_target_m.x(), cop_target_m.y(), 0.0);
  const Eigen::Vector3d torque_error = torque - cop_target.cross(force);
  const double limit = config.damping_velocity_limit_rad_s;
  return Eigen::Vector2d(config.cop_y * torque_error.x(), config.cop_x * torque_error.y())
      .cwiseMax(-limit)
      .cwiseMin(limit);
}

FootVerticalVelocities footForceDifferenceVelocities(const FootForceDifferenceInput& in,
                                                     const AdmittanceConfig& config) {
  const double v_dfz = config.dfz * ((in.left_force_target_n - in.right_force_target_n) -
                                     (in.left_force_measured_n - in.right_force_measured_n));
  const double v_vdc = config.vdc_frequency_hz * ((in.left_height_ref_m + in.right_height_ref_m) -
                                                  (in.left_height_commanded_m +
                                                   in.right_height_commanded_m));
  FootVerticalVelocities out;
  out.left_mps = in.left_velocity_ref_mps - 0.5 * v_dfz + 0.5 * v_vdc;
  out.right_mps = in.right_velocity_ref_mps + 0.5 * v_dfz + 0.5 * v_vdc;
  return out;
}

Eigen::Vector3d comAdmittanceAcceleration(const Eigen::Vector3d& comdd_ref_W,
                                          const Eigen::Vector3d& zmp_measured_W,
                                          const Eigen::Vector3d& zmp_qp_W,
                                          const AdmittanceConfig& config) {
  Eigen::Vector3d comdd_W = comdd_ref_W;
  comdd_W.x() += config.com_x * (zmp_measured_W.x() - zmp_qp_W.x());
  comdd_W.y() += config.com_y * (zmp_measured_W.y() - zmp_qp_W.y());
  return comdd_W;
}

ComAdmittanceTargets updateComAdmittance(const ComAdmittanceInput& input, double dt_s,
                                         double offset_limit_m, const AdmittanceConfig& config,
                                         ComAdmittanceState& state) {
  const Eigen::Vector3d error_acceleration =
      input.zmp_measured_valid
          ? Eigen::Vector3d(comAdmittanceAcceleration(input.comdd_ref_W, input.zmp_measured_W, input.zmp_qp_W, config) -
                            input.comdd_ref_W)
          : Eigen::Vector3d::Zero();
  ComAdmittanceTargets out;
  out.acceleration_W = input.comdd_ref_W;
  if (config.com_mode == ComAdmittanceMode::kAcceleration) {
    state = ComAdmittanceState{};
    out.acceleration_W += error_acceleration;
    return out;
  }
  const bool integrated = config.com_mode == ComAdmittanceMode::kIntegrated;
  if (integrated) {
    out.acceleration_W += error_acceleration;
  } else {
    state.velocity_offset_W *= std::exp(-config.com_leak_rate_hz * dt_s);
  }
  if (integrated || input.double_support) state.velocity_offset_W += error_acceleration * dt_s;
  state.position_offset_W += state.velocity_offset_W * dt_s;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(state.position_offset_W[i]) > offset_limit_m) {
      state.position_offset_W[i] = std::clamp(state.position_offset_W[i], -offset_limit_m, offset_limit_m);
      state.velocity_offset_W[i] = 0.0;
    }
  }
  out.position_offset_W = state.position_offset_W;
  out.velocity_offset_W = state.velocity_offset_W;
  return out;
}

}  // namespace stairlab
