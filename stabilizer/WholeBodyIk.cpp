#include "stabilizer/WholeBodyIk.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stairlab {

namespace {

constexpr int kMaxTaskRows = 6 * 4 + 3;  // left foot, right foot, chest, pelvis (6 each), CoM (3)

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// Rotation vector of R_target R^T, in W.
Eigen::Vector3d rotationError(const Eigen::Matrix3d& R_target, const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R_target * R.transpose());
  return aa.angle() * aa.axis();
}

void requireNonNegative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("WholeBodyIk: ") + name + " = " + std::to_string(value));
}

}  // namespace

const char* toString(IkStatus status) {
  switch (status) {
    case IkStatus::kSolved: return "solved";
    case IkStatus::kSolverFailed: return "solver_failed";
  }
  return "unknown";
}

VelocityKinematicsData::VelocityKinematicsData(const RobotModel& model)
    : omega_W(model.bodies.size(), Eigen::Vector3d::Zero()),
      velocity_W(model.bodies.size(), Eigen::Vector3d::Zero()),
      alpha_bias_W(model.bodies.size(), Eigen::Vector3d::Zero()),
      accel_bias_W(model.bodies.size(), Eigen::Vector3d::Zero()) {}

void velocityKinematics(const RobotModel& model, const KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& v,
                        VelocityKinematicsData& vel) {
  assert(v.size() == model.numVelocities());
  // Root: v = [omega; origin velocity] in W, whose time derivatives are vdot itself (no bias).
  // Child c of p, joint axis a (W) at c's origin o_c (fixed in p), rate qd:
  //   omega_c = omega_p + a qd,            alpha_c = alpha_p + omega_p x a qd  (+ a qdd)
  //   v_c = v_p + omega_p x d,             acc_c = acc_p + alpha_p x d + omega_p x (omega_p x d)
  // with d = o_c - o_p; the bias terms are these accelerations at vdot = 0.
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const RobotModel::Body& body = model.bodies[b];
    if (body.parent < 0) {
      vel.omega_W[b] = v.head<3>();
      vel.velocity_W[b] = v.segment<3>(3);
      vel.alpha_bias_W[b].setZero();
      vel.accel_bias_W[b].setZero();
      continue;
    }
    const int p = body.parent;
    const Eigen::Vector3d d = data.X_W_body[b].translation() - data.X_W_body[p].translation();
    const Eigen::Vector3d& w_p = vel.omega_W[p];
    vel.velocity_W[b] = vel.velocity_W[p] + w_p.cross(d);
    vel.accel_bias_W[b] = vel.accel_bias_W[p] + vel.alpha_bias_W[p].cross(d) + w_p.cross(w_p.cross(d));
    if (body.joint >= 0) {
      const Eigen::Vector3d a_qd = (data.X_W_body[b].linear() * body.axis) * v[6 + body.joint];
      vel.omega_W[b] = w_p + a_qd;
      vel.alpha_bias_W[b] = vel.alpha_bias_W[p] + w_p.cross(a_qd);
    } else {
      vel.omega_W[b] = w_p;
      vel.alpha_bias_W[b] = vel.alpha_bias_W[p];
    }
  }
}

namespace {

// Classical acceleration bias of a point p_W fixed on body b.
Eigen::Vector3d pointAccelerationBias(const KinematicsData& data, const VelocityKinematicsData& vel, int b,
                                      const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d r = p_W - data.X_W_body[b].translation();
  const Eigen::Vector3d& w = vel.omega_W[b];
  return vel.accel_bias_W[b] + vel.alpha_bias_W[b].cross(r) + w.cross(w.cross(r));
}

}  // namespace

Vector6d frameAccelerationBias(const RobotModel& model, const KinematicsData& data, const VelocityKinematicsData& vel,
                               int frame) {
  const RobotModel::Frame& f = model.frames[frame];
  Vector6d bias;
  bias.head<3>() = vel.alpha_bias_W[f.body];
  bias.tail<3>() = pointAccelerationBias(data, vel, f.body, data.X_W_body[f.body] * f.X_body_frame.translation());
  return bias;
}

Eigen::Vector3d comAccelerationBias(const RobotModel& model, const KinematicsData& data,
                                    const VelocityKinematicsData& vel) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const double m = model.bodies[b].mass_kg;
    if (m <= 0.0) continue;
    sum += m * pointAccelerationBias(data, vel, static_cast<int>(b), data.com_W[b]);
  }
  return sum / model.mass_kg;
}

WholeBodyIk::WholeBodyIk(const RobotModel& model, const IkConfig& config, const Configuration& q0)
    : model_(model),
      config_(config),
      nv_(model.numVelocities()),
      nj_(model.numJoints()),
      q_(model),
      q_next_(model),
      v_(Eigen::VectorXd::Zero(nv_)),
      vdot_(Eigen::VectorXd::Zero(nv_)),
      data_(model),
      vel_(model),
      vmax_(nj_),
      q_lo_(nj_),
      q_hi_(nj_),
      J_(6, nv_),
      A_(kMaxTaskRows, nv_),
      b_(kMaxTaskRows) {
  if (!(config.ik_dt_s > 0.0) || !std::isfinite(config.ik_dt_s))
    throw std::invalid_argument("WholeBodyIk: ik_dt_s = " + std::to_string(config.ik_dt_s));
  requireNonNegative(config.contact_weight, "contact_weight");
  requireNonNegative(config.com_weight, "com_weight");
  requireNonNegative(config.swing_foot_weight, "swing_foot_weight");
  requireNonNegative(config.chest_weight, "chest_weight");
  requireNonNegative(config.pelvis_weight, "pelvis_weight");
  requireNonNegative(config.posture_weight, "posture_weight");
  requireNonNegative(config.ik_joint_limit_margin_rad, "ik_joint_limit_margin_rad");
  if (!(config.ik_regularization_weight > 0.0) || !std::isfinite(config.ik_regularization_weight))
    throw std::invalid_argument("WholeBodyIk: ik_regularization_weight = " +
                                std::to_string(config.ik_regularization_weight));
  if (!(config.ik_velocity_limit_ratio > 0.0) || !std::isfinite(config.ik_velocity_limit_ratio))
    throw std::invalid_argument("WholeBodyIk: ik_velocity_limit_ratio = " +
                                std::to_string(config.ik_velocity_limit_ratio));
  if (q0.joints_rad.size() != nj_)
    throw std::invalid_argument("WholeBodyIk: q0 has " + std::to_string(q0.joints_rad.size()) + " joints, model " +
                                std::to_string(nj_));
  left_foot_.frame = model.requireFrame(config.ik_left_foot_frame);
  right_foot_.frame = model.requireFrame(config.ik_right_foot_frame);
  chest_.frame = model.requireFrame(config.ik_chest_frame);
  pelvis_.frame = model.requireFrame(model.bodies[0].name);

  for (int j = 0; j < nj_; ++j) {
    const RobotModel::Joint& joint = model.joints[j];
    const double limit = joint.velocity_limit_rad_s;
    vmax_[j] = limit > 0.0 ? config.ik_velocity_limit_ratio * limit : std::numeric_limits<double>::infinity();
    q_lo_[j] = joint.lower_rad + config.ik_joint_limit_margin_rad;
    q_hi_[j] = joint.upper_rad - config.ik_joint_limit_margin_rad;
    if (q_lo_[j] > q_hi_[j]) q_lo_[j] = q_hi_[j] = 0.5 * (joint.lower_rad + joint.upper_rad);
  }

  reset(q0);

  for (Foot f : {Foot::kLeft, Foot::kRight}) {
    setFootContact(f, framePose(model, data_, foot(f).frame), Vector6d::Zero(), false);
  }
  const Vector6d angular_only = (Vector6d() << 1, 1, 1, 0, 0, 0).finished();
  chest_.active = true;
  chest_.yaw_mode = YawMode::kFeetMean;
  chest_.weight = config.chest_weight * angular_only;
  chest_.stiffness.setConstant(config.chest_stiffness);
  chest_.damping.setConstant(2.0 * std::sqrt(config.chest_stiffness));
  setChestPitch(0.0);
  pelvis_.active = true;
  pelvis_.yaw_mode = YawMode::kFeetMean;
  pelvis_.weight = config.pelvis_weight * angular_only;
  pelvis_.stiffness.setConstant(config.pelvis_stiffness);
  pelvis_.damping.setConstant(2.0 * std::sqrt(config.pelvis_stiffness));
  pelvis_.target_pose_W = Eigen::Isometry3d::Identity();
  pelvis_.target_pose_W.translation() = q0.base_position_W;

  com_.active = true;
  com_.weight.setConstant(config.com_weight);
  com_.stiffness << config.com_stiffness_xy, config.com_stiffness_xy, config.com_stiffness_z;
  com_.damping = 2.0 * com_.stiffness.cwiseSqrt();
  com_.target_position_W = centerOfMass(data_);
  if (config.com_joints == "legs") {
    com_.active_columns =
        chainColumns(model, left_foot_.frame).cwiseMax(chainColumns(model, right_foot_.frame));
  } else if (config.com_joints == "all") {
    com_.active_columns = Eigen::VectorXd::Ones(nv_);
  } else {
    throw std::invalid_argument("WholeBodyIk: com_joints = " + config.com_joints + " (expected all or legs)");
  }

  posture_.active = true;
  posture_.weight = Eigen::VectorXd::Constant(nj_, config.posture_weight);
  posture_.stiffness = Eigen::VectorXd::Constant(nj_, config.posture_stiffness);
  posture_.damping = Eigen::VectorXd::Constant(nj_, 2.0 * std::sqrt(config.posture_stiffness));
  posture_.target_rad = q0.joints_rad;
  posture_.target_velocity_rad_s = Eigen::VectorXd::Zero(nj_);
  posture_.target_acceleration_rad_s2 = Eigen::VectorXd::Zero(nj_);

  // Joint bound rows are constant (+-e_j on the joint columns); only b_in changes per cycle.
  qp_.resize(nv_, 0, 2 * nj_);
  for (int j = 0; j < nj_; ++j) {
    qp_.A_in(2 * j, 6 + j) = 1.0;
    qp_.A_in(2 * j + 1, 6 + j) = -1.0;
  }
  solver_.reserve(nv_, 0, 2 * nj_);
  solution_.x = Eigen::VectorXd::Zero(nv_);
  solution_.lambda_eq = Eigen::VectorXd::Zero(0);
  solution_.lambda_in = Eigen::VectorXd::Zero(2 * nj_);
}

void WholeBodyIk::reset(const Configuration& q, const Eigen::VectorXd& v) {
  if (q.joints_rad.size() != nj_ || (v.size() != 0 && v.size() != nv_))
    throw std::invalid_argument("WholeBodyIk::reset: state of size (" + std::to_string(q.joints_rad.size()) + ", " +
                                std::to_string(v.size()) + ")");
  q_.base_position_W = q.base_position_W;
  q_.base_orientation_W = q.base_orientation_W.normalized();
  q_.joints_rad = q.joints_rad;
  if (v.size() == nv_) v_ = v;
  else v_.setZero();
  vdot_.setZero();
  updateKinematics();
}

void WholeBodyIk::setBaseState(const Eigen::Isometry3d& X_W_base, const Vector6d& twist_W) {
  q_.base_position_W = X_W_base.translation();
  q_.base_orientation_W = Eigen::Quaterniond(X_W_base.linear()).normalized();
  v_.head<6>() = twist_W;
  updateKinematics();
}

void WholeBodyIk::setFootContact(Foot f, const Eigen::Isometry3d& pose_W, const Vector6d& velocity_W,
                                 bool single_support) {
  FrameTask& task = foot(f);
  task.active = true;
  task.yaw_mode = YawMode::kTarget;
  task.weight.setConstant(config_.contact_weight);
  task.stiffness.setConstant(config_.foot_contact_stiffness);
  if (single_support) task.stiffness.tail<3>().setConstant(config_.support_foot_linear_stiffness);
  task.damping.setConstant(config_.foot_contact_damping);
  task.target_pose_W = pose_W;
  task.target_velocity_W = velocity_W;
  task.target_acceleration_W.setZero();
}

void WholeBodyIk::setFootSwing(Foot f, const Eigen::Isometry3d& pose_W, const Vector6d& velocity_W,
                               const Vector6d& acceleration_W) {
  FrameTask& task = foot(f);
  task.active = true;
  task.yaw_mode = YawMode::kTarget;
  task.weight.setConstant(config_.swing_foot_weight);
  task.stiffness.setConstant(config_.swing_foot_stiffness);
  task.damping.setConstant(2.0 * std::sqrt(config_.swing_foot_stiffness));
  task.target_pose_W = pose_W;
  task.target_velocity_W = velocity_W;
  task.target_acceleration_W = acceleration_W;
}

void WholeBodyIk::setChestPitch(double pitch_rad) {
  chest_.target_pose_W.linear() = Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

void WholeBodyIk::updateKinematics() {
  forwardKinematics(model_, q_, data_);
  velocityKinematics(model_, data_, v_, vel_);
}

Eigen::VectorXd WholeBodyIk::chainColumns(const RobotModel& model, int frame) {
  Eigen::VectorXd columns = Eigen::VectorXd::Zero(model.numVelocities());
  columns.head<6>().setOnes();
  for (int b = model.frames[frame].body; b >= 0; b = model.bodies[b].parent) {
    if (model.bodies[b].joint >= 0) columns[6 + model.bodies[b].joint] = 1.0;
  }
  return columns;
}

void WholeBodyIk::jointVelocityBounds(int j, double& lo, double& hi) const {
  const double dt = config_.ik_dt_s;
  const double q = q_.joints_rad[j];
  lo = std::max(-vmax_[j], (q_lo_[j] - q) / dt);
  hi = std::min(vmax_[j], (q_hi_[j] - q) / dt);
  if (lo > hi) {
    // Beyond the range by more than vmax dt: return at full speed.
    lo = hi = q < q_lo_[j] ? vmax_[j] : -vmax_[j];
    if (!std::isfinite(lo)) lo = hi = (q < q_lo_[j] ? q_lo_[j] - q : q_hi_[j] - q) / dt;
  }
}

Eigen::Matrix3d WholeBodyIk::orientationTarget(const FrameTask& task, const Eigen::Matrix3d& R_current) const {
  const Eigen::Matrix3d& R_given = task.target_pose_W.linear();
  double yaw = 0.0;
  switch (task.yaw_mode) {
    case YawMode::kTarget: return R_given;
    case YawMode::kCurrent: yaw = yawOf(R_current); break;
    case YawMode::kFeetMean: {
      const double yl = yawOf(left_foot_.target_pose_W.linear());
      const double yr = yawOf(right_foot_.target_pose_W.linear());
      yaw = std::atan2(std::sin(yl) + std::sin(yr), std::cos(yl) + std::cos(yr));
      break;
    }
  }
  return Eigen::AngleAxisd(yaw - yawOf(R_given), Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_given;
}

void WholeBodyIk::addFrameTask(const FrameTask& task, int& row) {
  if (!task.active) return;
  const Eigen::Isometry3d X = framePose(model_, data_, task.frame);
  frameJacobian(model_, data_, task.frame, J_);
  Vector6d error;
  error.head<3>() = rotationError(orientationTarget(task, X.linear()), X.linear());
  error.tail<3>() = task.target_pose_W.translation() - X.translation();
  Vector6d xd;
  xd.noalias() = J_ * v_;
  const Vector6d xdd = task.stiffness.cwiseProduct(error) + task.damping.cwiseProduct(task.target_velocity_W - xd) +
                       task.target_acceleration_W;
  const Vector6d rhs = xdd - frameAccelerationBias(model_, data_, vel_, task.frame);
  for (int k = 0; k < 6; ++k) {
    if (task.weight[k] <= 0.0) continue;
    const double s = std::sqrt(task.weight[k]);
    A_.row(row) = s * J_.row(k);
    b_[row] = s * rhs[k];
    ++row;
  }
}

IkStatus WholeBodyIk::solve() {
  const double dt = config_.ik_dt_s;
  // QP of Sec. III-D, one per control cycle.
  // Variables: vdot (6 + n), generalized acceleration [base angular (W); base origin linear (W);
  //   joints].
  // Costs, each  w_i || J_i vdot + J̇_i v - xdd_i ||^2  per axis, with the tracking law
  //   xdd_i = K (x_c - x) + B (xd_c - xd) + xdd_c  of Sec. III-D, in this order:
  //   left foot, right foot (contact 10000 / swing 500), chest orientation (100), pelvis
  //   orientation (10), CoM (1000; Jacobian columns outside com_joints zeroed), posture (10,
  //   J = [0 I], J̇ = 0), regularization ik_regularization_weight ||vdot||^2.
  //   Stacked as || A vdot - b ||^2 + (posture) + eps ||vdot||^2: H = A'A + diag, g = -A'b - ...
  // Constraints (inequalities, two per joint j, in joint order):
  //   vdot_j <= (v+_max_j - v_j)/dt,   -vdot_j <= -(v+_min_j - v_j)/dt
  //   with v+ bounds from joint position and velocity limits (class comment). No equalities.
  int rows = 0;
  addFrameTask(left_foot_, rows);
  addFrameTask(right_foot_, rows);
  addFrameTask(chest_, rows);
  addFrameTask(pelvis_, rows);
  if (com_.active) {
    auto Jc = J_.topRows<3>();
    comJacobian(model_, data_, Jc);
    Eigen::Vector3d xd;
    xd.noalias() = Jc * v_;
    const Eigen::Vector3d xdd = com_.stiffness.cwiseProduct(com_.target_position_W - centerOfMass(data_)) +
                                com_.damping.cwiseProduct(com_.target_velocity_W - xd) + com_.target_acceleration_W;
    const Eigen::Vector3d rhs = xdd - comAccelerationBias(model_, data_, vel_);
    for (int col = 0; col < nv_; ++col) {
      if (com_.active_columns[col] == 0.0) Jc.col(col).setZero();
    }
    for (int k = 0; k < 3; ++k) {
      if (com_.weight[k] <= 0.0) continue;
      const double s = std::sqrt(com_.weight[k]);
      A_.row(rows) = s * J_.row(k);
      b_[rows] = s * rhs[k];
      ++rows;
    }
  }

  qp_.H.setZero();
  qp_.H.diagonal().setConstant(config_.ik_regularization_weight);
  if (rows > 0) {
    qp_.H.selfadjointView<Eigen::Lower>().rankUpdate(A_.topRows(rows).transpose());
    qp_.g.noalias() = -A_.topRows(rows).transpose() * b_.head(rows);
  } else {
    qp_.g.setZero();
  }
  if (posture_.active) {
    for (int j = 0; j < nj_; ++j) {
      const double w = posture_.weight[j];
      if (w <= 0.0) continue;
      const double xdd = posture_.stiffness[j] * (posture_.target_rad[j] - q_.joints_rad[j]) +
                         posture_.damping[j] * (posture_.target_velocity_rad_s[j] - v_[6 + j]) +
                         posture_.target_acceleration_rad_s2[j];
      qp_.H(6 + j, 6 + j) += w;
      qp_.g[6 + j] -= w * xdd;
    }
  }
  for (int c = 1; c < nv_; ++c)
    for (int r = 0; r < c; ++r) qp_.H(r, c) = qp_.H(c, r);

  for (int j = 0; j < nj_; ++j) {
    double lo, hi;
    jointVelocityBounds(j, lo, hi);
    const double vj = v_[6 + j];
    qp_.b_in[2 * j] = (hi - vj) / dt;
    qp_.b_in[2 * j + 1] = -(lo - vj) / dt;
  }

  qp_status_ = solver_.solve(qp_, solution_);
  if (qp_status_ != QpStatus::kSolved) {
    // Keep the previous joint targets: the servos hold them, so the commanded joint velocity is 0.
    ++failure_count_;
    vdot_.setZero();
    v_.tail(nj_).setZero();
    updateKinematics();
    return IkStatus::kSolverFailed;
  }
  vdot_ = solution_.x;
  v_ += vdot_ * dt;
  integrateConfiguration(q_, v_, dt, q_next_);
  std::swap(q_, q_next_);
  updateKinematics();
  return IkStatus::kSolved;
}

}  // namespace stairlab
