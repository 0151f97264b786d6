#include "stabilizer/WrenchDistribution.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {

namespace {

constexpr int kFz = 5;  // index of f_z in a wrench [tau; f]
constexpr int kConeRows = 16;

bool isFinite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

// Pose of the sole-centre frame C in Z (world orientation, origin p_ref_W).
Eigen::Isometry3d poseInZ(const Eigen::Isometry3d& X_W_C, const Eigen::Vector3d& p_ref_W) {
  Eigen::Isometry3d X_Z_C = X_W_C;
  X_Z_C.translation() = X_W_C.translation() - p_ref_W;
  return X_Z_C;
}

void requireNonNegative(const char* key, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw std::invalid_argument(std::string("WrenchDistributor: ") + key + " = " + std::to_string(value));
  }
}

}  // namespace

const char* toString(WrenchDistributionStatus status) {
  switch (status) {
    case WrenchDistributionStatus::kSolved:
      return "solved";
    case WrenchDistributionStatus::kInvalidInput:
      return "invalid_input";
    case WrenchDistributionStatus::kSolverFailed:
      return "solver_failed";
  }
  return "unknown";
}

Eigen::Vector3d zmpOfWrench(const Wrench& w, const Eigen::Vector3d& o_W, double plane_z_W) {
  const double fz = w(kFz);
  if (!(fz > 0.0)) return {o_W.x(), o_W.y(), plane_z_W};
  const double dz = plane_z_W - o_W.z();
  // Point p = o + d on the plane where the horizontal moment tau - d x f vanishes.
  const double dx = (dz * w(3) - w(1)) / fz;
  const double dy = (w(0) + dz * w(4)) / fz;
  return {o_W.x() + dx, o_W.y() + dy, plane_z_W};
}

WrenchDistributor::WrenchDistributor(const WrenchDistributionConfig& config, double half_length_m, double half_width_m,
                                     const Eigen::Isometry3d& X_C_A_left, const Eigen::Isometry3d& X_C_A_right)
    : config_(config),
      U_(contactWrenchCone(half_length_m, half_width_m, config.friction)),
      half_width_m_(half_width_m),
      left_half_length_m_(half_length_m),
      right_half_length_m_(half_length_m),
      U_left_(U_),
      U_right_(U_) {
  requireNonNegative("net_wrench_weight", config.net_wrench_weight);
  requireNonNegative("ankle_torque_weight", config.ankle_torque_weight);
  requireNonNegative("pressure_ratio_weight", config.pressure_ratio_weight);
  requireNonNegative("min_pressure_n", config.min_pressure_n);
  requireNonNegative("ankle_weight_torque_xy", config.ankle_weight_torque_xy);
  requireNonNegative("ankle_weight_torque_z", config.ankle_weight_torque_z);
  requireNonNegative("ankle_weight_force_xy", config.ankle_weight_force_xy);
  requireNonNegative("ankle_weight_force_z", config.ankle_weight_force_z);
  if (!isFinite(X_C_A_left) || !isFinite(X_C_A_right)) {
    throw std::invalid_argument("WrenchDistributor: X_C_A: non-finite ankle pose");
  }

  Eigen::Matrix<double, 6, 1> w_ankle;
  w_ankle << config.ankle_weight_torque_xy, config.ankle_weight_torque_xy, config.ankle_weight_torque_z,
      config.ankle_weight_force_xy, config.ankle_weight_force_xy, config.ankle_weight_force_z;
  const WrenchTransform T_AL = wrenchTransform(X_C_A_left.inverse());
  const WrenchTransform T_AR = wrenchTransform(X_C_A_right.inverse());
  H_ankle_left_ = config.ankle_torque_weight * T_AL.transpose() * w_ankle.asDiagonal() * T_AL;
  H_ankle_right_ = config.ankle_torque_weight * T_AR.transpose() * w_ankle.asDiagonal() * T_AR;

  // Constant constraint blocks of both QPs (sole-frame variables make them pose-independent).
  double_qp_.resize(12, 0, 2 * kConeRows + 2);
  double_qp_.A_in.block<kConeRows, 6>(0, 0) = U_;
  double_qp_.A_in.block<kConeRows, 6>(kConeRows, 6) = U_;
  double_qp_.A_in(2 * kConeRows, kFz) = -1.0;
  double_qp_.A_in(2 * kConeRows + 1, 6 + kFz) = -1.0;
  double_qp_.b_in.setZero();
  double_qp_.b_in.tail<2>().setConstant(-config.min_pressure_n);

  single_qp_.resize(6, 0, kConeRows + 1);
  single_qp_.A_in.topRows<kConeRows>() = U_;
  single_qp_.A_in(kConeRows, kFz) = -1.0;
  single_qp_.b_in.setZero();
  single_qp_.b_in(kConeRows) = -config.min_pressure_n;

  solver_.reserve(12, 0, 2 * kConeRows + 2);
  // Solutions sized exactly as their problems so that the solver never resizes them.
  double_solution_.x.setZero(12);
  double_solution_.lambda_in.setZero(2 * kConeRows + 2);
  single_solution_.x.setZero(6);
  single_solution_.lambda_in.setZero(kConeRows + 1);
  J_net_.setZero();
}

// Variables:   x = [w_LC; w_RC] (12): left and right contact wrenches, each in its sole-centre
//              frame about the sole centre.
// Costs (1/2 x'Hx + g'x, each c ||A x - b||^2 entered as H += c A'A, g -= c A'b):
//   (qp-cost-1) net_wrench_weight (1e4) * ||T_ZL w_LC + T_ZR w_RC - w_des_Z||^2, in Z
//   (qp-cost-2) ankle_torque_weight (100) * (||T_AL w_LC||^2_W + ||T_AR w_RC||^2_W), W = W_ankle
//   (qp-cost-3) pressure_ratio_weight (1) * ((1 - rho) f_Lz - rho f_Rz)^2
// Constraints (A_in x <= b_in, rows in this order):
//   (qp-cons-1) U w_LC <= 0 (16 rows), U w_RC <= 0 (16 rows)
//   (qp-cons-2) -f_Lz <= -p_min, -f_Rz <= -p_min
WrenchDistributionStatus WrenchDistributor::distributeDoubleSupport(const Wrench& w_des_Z,
                                                                    const Eigen::Vector3d& p_ref_W,
                                                                    const Eigen::Isometry3d& X_W_LC,
                                                                    const Eigen::Isometry3d& X_W_RC, double rho,
                                                                    WrenchDistributionResult& result) {
  if (!w_des_Z.allFinite() || !p_ref_W.allFinite() || !isFinite(X_W_LC) || !isFinite(X_W_RC) ||
      !(rho >= 0.0 && rho <= 1.0)) {
    return fail(WrenchDistributionStatus::kInvalidInput, Support::kDouble, w_des_Z, rho, p_ref_W, X_W_LC, X_W_RC,
                result);
  }
  J_net_.leftCols<6>() = wrenchTransform(poseInZ(X_W_LC, p_ref_W));
  J_net_.rightCols<6>() = wrenchTransform(poseInZ(X_W_RC, p_ref_W));

  const double w_net = config_.net_wrench_weight;
  Eigen::MatrixXd& H = double_qp_.H;
  H.noalias() = w_net * J_net_.transpose() * J_net_;
  H.topLeftCorner<6, 6>() += H_ankle_left_;
  H.bottomRightCorner<6, 6>() += H_ankle_right_;
  const double a_L = 1.0 - rho;
  const double a_R = -rho;
  const double w_p = config_.pressure_ratio_weight;
  H(kFz, kFz) += w_p * a_L * a_L;
  H(kFz, 6 + kFz) += w_p * a_L * a_R;
  H(6 + kFz, kFz) += w_p * a_L * a_R;
  H(6 + kFz, 6 + kFz) += w_p * a_R * a_R;
  double_qp_.g.noalias() = -w_net * J_net_.transpose() * w_des_Z;

  result.qp_status = solver_.solve(double_qp_, double_solution_);
  if (result.qp_status != QpStatus::kSolved) {
    return fail(WrenchDistributionStatus::kSolverFailed, Support::kDouble, w_des_Z, rho, p_ref_W, X_W_LC, X_W_RC,
                result);
  }
  last_valid_support_ = Support::kDouble;
  last_valid_left_C_ = double_solution_.x.head<6>();
  last_valid_right_C_ = double_solution_.x.segment<6>(6);
  fillTarget(last_valid_left_C_, X_W_LC, result.left);
  fillTarget(last_valid_right_C_, X_W_RC, result.right);
  result.status = WrenchDistributionStatus::kSolved;
  result.fallback = WrenchDistributionFallback::kNone;
  finish(Support::kDouble, p_ref_W, X_W_LC, X_W_RC, result);
  return result.status;
}

// Variables:   x = w_C (6): contact wrench of the support foot in its sole-centre frame.
// Costs:       (qp-cost-1) net_wrench_weight * ||T_ZC w_C - w_des_Z||^2, in Z (the paper omits
//              qp-cost-2 and qp-cost-3 in single support).
// Constraints: (qp-cons-1) U w_C <= 0 (16 rows); (qp-cons-2) -f_z <= -p_min (1 row).
void WrenchDistributor::setHalfLengths(double left_m, double right_m) {
  if (left_m != left_half_length_m_) {
    U_left_ = contactWrenchCone(left_m, half_width_m_, config_.friction);
    left_half_length_m_ = left_m;
    double_qp_.A_in.block<kConeRows, 6>(0, 0) = U_left_;
  }
  if (right_m != right_half_length_m_) {
    U_right_ = contactWrenchCone(right_m, half_width_m_, config_.friction);
    right_half_length_m_ = right_m;
    double_qp_.A_in.block<kConeRows, 6>(kConeRows, 6) = U_right_;
  }
}

WrenchDistributionStatus WrenchDistributor::distributeSingleSupport(Foot foot, const Wrench& w_des_Z,
                                                                    const Eigen::Vector3d& p_ref_W,
                                                                    const Eigen::Isometry3d& X_W_C,
                                                                    WrenchDistributionResult& result) {
  const bool left = foot == Foot::kLeft;
  const Support support = left ? Support::kLeft : Support::kRight;
  if (!w_des_Z.allFinite() || !p_ref_W.allFinite() || !isFinite(X_W_C)) {
    return fail(WrenchDistributionStatus::kInvalidInput, support, w_des_Z, 1.0, p_ref_W, X_W_C, X_W_C, result);
  }
  single_qp_.A_in.topRows<kConeRows>() = left ? U_left_ : U_right_;
  J_net_.leftCols<6>() = wrenchTransform(poseInZ(X_W_C, p_ref_W));
  const auto T = J_net_.leftCols<6>();
  const double w_net = config_.net_wrench_weight;
  single_qp_.H.noalias() = w_net * T.transpose() * T;
  single_qp_.g.noalias() = -w_net * T.transpose() * w_des_Z;

  result.qp_status = solver_.solve(single_qp_, single_solution_);
  if (result.qp_status != QpStatus::kSolved) {
    return fail(WrenchDistributionStatus::kSolverFailed, support, w_des_Z, 1.0, p_ref_W, X_W_C, X_W_C, result);
  }
  last_valid_support_ = support;
  const Wrench w_C = single_solution_.x.head<6>();
  (left ? last_valid_left_C_ : last_valid_right_C_) = w_C;
  fillTarget(w_C, X_W_C, left ? result.left : result.right);
  (left ? result.right : result.left) = FootWrenchTarget{};
  result.status = WrenchDistributionStatus::kSolved;
  result.fallback = WrenchDistributionFallback::kNone;
  finish(support, p_ref_W, X_W_C, X_W_C, result);
  return result.status;
}

void WrenchDistributor::fillTarget(const Wrench& w_C, const Eigen::Isometry3d& X_W_C,
                                   FootWrenchTarget& target) const {
  target.w_C = w_C;
  target.w_W = rotateWrench(X_W_C.linear(), w_C);
  target.pressure_n = w_C(kFz);
  // tau = p x f at the sole centre with p = (p_x, p_y, 0): tau_x = p_y f_z, tau_y = -p_x f_z.
  if (w_C(kFz) > 0.0) {
    target.cop_C = Eigen::Vector2d(-w_C(1) / w_C(kFz), w_C(0) / w_C(kFz));
  } else {
    target.cop_C.setZero();
  }
}

void WrenchDistributor::finish(Support support, const Eigen::Vector3d& p_ref_W, const Eigen::Isometry3d& X_W_LC,
                               const Eigen::Isometry3d& X_W_RC, WrenchDistributionResult& result) const {
  result.net_Z.setZero();
  if (support != Support::kRight) {
    result.net_Z += shiftWrench(result.left.w_W, X_W_LC.translation() - p_ref_W, Eigen::Vector3d::Zero());
  }
  if (support != Support::kLeft) {
    result.net_Z += shiftWrench(result.right.w_W, X_W_RC.translation() - p_ref_W, Eigen::Vector3d::Zero());
  }
  result.zmp_W = zmpOfWrench(result.net_Z, p_ref_W, p_ref_W.z());
  result.failure_count = failure_count_;
}

WrenchDistributionStatus WrenchDistributor::fail(WrenchDistributionStatus status, Support support,
                                                 const Wrench& w_des_Z, double rho, const Eigen::Vector3d& p_ref_W,
                                                 const Eigen::Isometry3d& X_W_LC, const Eigen::Isometry3d& X_W_RC,
                                                 WrenchDistributionResult& result) {
  ++failure_count_;
  result.status = status;
  if (status == WrenchDistributionStatus::kInvalidInput) result.qp_status = QpStatus::kInvalidInput;
  Wrench w_L = Wrench::Zero();
  Wrench w_R = Wrench::Zero();
  if (last_valid_support_ == support) {
    result.fallback = WrenchDistributionFallback::kLastValid;
    if (support != Support::kRight) w_L = last_valid_left_C_;
    if (support != Support::kLeft) w_R = last_valid_right_C_;
  } else {
    result.fallback = WrenchDistributionFallback::kRatioSplit;
    const double share_L = support == Support::kDouble ? (rho >= 0.0 && rho <= 1.0 ? rho : 0.5)
                                                       : (support == Support::kLeft ? 1.0 : 0.0);
    const double fz = std::isfinite(w_des_Z(kFz)) ? w_des_Z(kFz) : 0.0;
    if (support != Support::kRight) w_L(kFz) = std::max(config_.min_pressure_n, share_L * fz);
    if (support != Support::kLeft) w_R(kFz) = std::max(config_.min_pressure_n, (1.0 - share_L) * fz);
  }
  if (support == Support::kRight) {
    result.left = FootWrenchTarget{};
  } else {
    fillTarget(w_L, X_W_LC, result.left);
  }
  if (support == Support::kLeft) {
    result.right = FootWrenchTarget{};
  } else {
    fillTarget(w_R, X_W_RC, result.right);
  }
  finish(support, p_ref_W, X_W_LC, X_W_RC, result);
  return status;
}

}  // namespace stairlab
