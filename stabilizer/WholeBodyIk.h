// Whole-body inverse kinematics of the paper (Sec. III-D): weighted acceleration-level tasks (feet,
// CoM, chest, pelvis, posture) solved as one QP per control cycle, integrated into the joint
// position targets sent to the robot's position servos.
//
// Frames and units: twists are [angular; linear] in W (CONVENTIONS.md); a frame task's linear
// part is the velocity/acceleration of the frame origin; every per-axis vector (weights,
// stiffnesses, dampings) is over the axes of W. Positions in m, angles in rad, time in s.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "stabilizer/Contact.h"
#include "stabilizer/Kinematics.h"
#include "stabilizer/QpSolver.h"
#include "stabilizer/RobotModel.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// Task weights w, stiffnesses K (Hz^2) and dampings B (Hz) of Sec. III-D. B = 2 sqrt(K) (critical)
// wherever the paper gives no value. The weights, the contact gains and the support-foot translation
// stiffness are the paper's; the other stiffnesses, which the paper does not give, are
// controller-facts values.
struct IkConfig {
  double contact_weight = 10000.0;               // foot contact tasks
  // K and B of foot contact tasks ("foot_" because the scene's Bullet contact already owns the
  // keys contact_stiffness / contact_damping, and leaf keys are unique across the config).
  double foot_contact_stiffness = 1.0;
  double foot_contact_damping = 300.0;
  double support_foot_linear_stiffness = 1000.0; // translation K of the support foot in single support
  double com_weight = 1000.0;
  double com_stiffness_xy = 1000.0;
  double com_stiffness_z = 100.0;
  // Generalized velocities the CoM task may move: "all" (every joint), or "legs": the floating base
  // and the joints on the chains from the root to the two sole frames, as the paper's code
  // (lipm_walking_controller, com active_joints = Root + the twelve leg joints).
  // Default "all", against the paper's code's "legs": measured in stairlab (docs/findings/defaults.md)
  // "legs" leans the root link more, tracks the DCM slightly worse and stops the climb a rise lower
  // (the shank meets the next nosing at 0.21 m).
  std::string com_joints = "all";
  double swing_foot_weight = 500.0;
  double swing_foot_stiffness = 2000.0;
  double chest_weight = 100.0;                   // on the three angular axes
  double chest_stiffness = 10.0;
  // Every released version of the paper's code uses 100 (the paper's text prints 10, with which
  // the base rotation is the IK's cheapest lever and the root link leans back on stairs).
  double pelvis_weight = 100.0;                  // on the three angular axes
  double pelvis_stiffness = 10.0;
  double posture_weight = 10.0;                  // per joint
  double posture_stiffness = 1.0;
  // Weight of the regularization ||vdot||^2: keeps H positive definite whatever tasks are active;
  // small enough (1e-7 of the posture weight) to leave task tracking unchanged.
  double ik_regularization_weight = 1e-6;
  double ik_joint_limit_margin_rad = 0.01;  // commanded joints stay this far inside their range
  double ik_velocity_limit_ratio = 0.95;    // commanded |qdot| <= ratio * URDF velocity limit
  double ik_dt_s = 0.005;                   // control period (HRP-4); set by WalkingController, not a key
  std::string ik_left_foot_frame = "l_sole";
  std::string ik_right_foot_frame = "r_sole";
  std::string ik_chest_frame = "torso";
};

template <class V>
void visitFields(IkConfig& c, V&& v) {
  // Plausibility bounds: weights up to 1e8 (the contact weight is 1e4), stiffnesses up to 1e6 /s^2
  // (a 1 kHz natural frequency, past what a 5 ms loop can follow), dampings up to 1e4 /s.
  constexpr Domain kWeight = nonNegative(1e8), kStiffness = nonNegative(1e6), kDamping = nonNegative(1e4);
  v("contact_weight", c.contact_weight, FieldInfo{"1", kWeight, "weight w of the foot contact tasks"});
  v("foot_contact_stiffness", c.foot_contact_stiffness, FieldInfo{"1/s^2", kStiffness, "stiffness K of the foot contact tasks"});
  v("foot_contact_damping", c.foot_contact_damping, FieldInfo{"1/s", kDamping, "damping B of the foot contact tasks"});
  v("support_foot_linear_stiffness", c.support_foot_linear_stiffness,
    FieldInfo{"1/s^2", kStiffness, "translation stiffness K of the support foot in single support"});
  v("com_weight", c.com_weight, FieldInfo{"1", kWeight, "weight w of the CoM task"});
  v("com_stiffness_xy", c.com_stiffness_xy, FieldInfo{"1/s^2", kStiffness, "horizontal stiffness K of the CoM task"});
  v("com_stiffness_z", c.com_stiffness_z, FieldInfo{"1/s^2", kStiffness, "vertical stiffness K of the CoM task"});
  v("com_joints", c.com_joints,
    FieldInfo{"", oneOf("all|legs"), "'all': the CoM task may move every joint; 'legs': only the floating base and the leg chains to the soles (paper's code)"});
  v("swing_foot_weight", c.swing_foot_weight, FieldInfo{"1", kWeight, "weight w of the swing foot task"});
  v("swing_foot_stiffness", c.swing_foot_stiffness, FieldInfo{"1/s^2", kStiffness, "stiffness K of the swing foot task"});
  v("chest_weight", c.chest_weight, FieldInfo{"1", kWeight, "weight w of the chest orientation task"});
  v("chest_stiffness", c.chest_stiffness, FieldInfo{"1/s^2", kStiffness, "stiffness K of the chest orientation task"});
  v("pelvis_weight", c.pelvis_weight, FieldInfo{"1", kWeight, "weight w of the pelvis-upright task"});
  v("pelvis_stiffness", c.pelvis_stiffness, FieldInfo{"1/s^2", kStiffness, "stiffness K of the pelvis-upright task"});
  v("posture_weight", c.posture_weight, FieldInfo{"1", kWeight, "weight w of the posture task, per joint"});
  v("posture_stiffness", c.posture_stiffness, FieldInfo{"1/s^2", kStiffness, "stiffness K of the posture task"});
  v("ik_regularization_weight", c.ik_regularization_weight,
    FieldInfo{"1", positive(1.0), "weight of ||vdot||^2, keeps the IK QP positive definite"});
  v("ik_joint_limit_margin_rad", c.ik_joint_limit_margin_rad,
    FieldInfo{"rad", nonNegative(0.5), "commanded joints stay this far inside their range"});
  v("ik_velocity_limit_ratio", c.ik_velocity_limit_ratio,
    FieldInfo{"1", fraction(), "commanded |qdot| <= ratio * URDF velocity limit"});
  // ik_dt_s is no key: the controller sets it to simulation.control_period_s.
  v("ik_left_foot_frame", c.ik_left_foot_frame, FieldInfo{"", frameName(), "model frame of the left sole (foot tasks)"});
  v("ik_right_foot_frame", c.ik_right_foot_frame, FieldInfo{"", frameName(), "model frame of the right sole (foot tasks)"});
  v("ik_chest_frame", c.ik_chest_frame, FieldInfo{"", frameName(), "model frame of the chest orientation task"});
}

// How an orientation target's yaw (rotation about the z axis of W) is chosen each cycle.
enum class YawMode {
  kTarget,    // target_pose_W as given
  kCurrent,   // yaw replaced by the frame's current yaw: roll and pitch tracked, yaw free
  kFeetMean,  // yaw replaced by the mean yaw of the two foot task target poses
};

// 6D task on a model frame: error [log(R_c R^T); p_c - p] (rotation vector and position, in W).
// Tracking law: xdd = K (x_c - x) + B (xd_c - xd) + xdd_c, per axis.
struct FrameTask {
  bool active = false;
  int frame = -1;  // model frame index, set by WholeBodyIk's constructor
  YawMode yaw_mode = YawMode::kTarget;
  Vector6d weight = Vector6d::Zero();
  Vector6d stiffness = Vector6d::Zero();
  Vector6d damping = Vector6d::Zero();
  Eigen::Isometry3d target_pose_W = Eigen::Isometry3d::Identity();
  Vector6d target_velocity_W = Vector6d::Zero();      // [angular velocity; origin velocity]
  Vector6d target_acceleration_W = Vector6d::Zero();  // [angular accel.; origin acceleration]
};

// CoM task (3D, W). Columns of the CoM Jacobian whose `active_columns` entry is 0 are zeroed: the
// task neither moves those velocities nor counts them (their motion still enters x, xd and J̇v).
struct ComTask {
  bool active = false;
  Eigen::Vector3d weight = Eigen::Vector3d::Zero();
  Eigen::Vector3d stiffness = Eigen::Vector3d::Zero();
  Eigen::Vector3d damping = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_position_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_velocity_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_acceleration_W = Eigen::Vector3d::Zero();
  Eigen::VectorXd active_columns;  // 6 + n entries in {0, 1}; sized at construction (do not resize)
};

// Joint-space task (n joints, model order), e.g. towards the half-sitting posture.
struct PostureTask {
  bool active = false;
  Eigen::VectorXd weight;
  Eigen::VectorXd stiffness;
  Eigen::VectorXd damping;
  Eigen::VectorXd target_rad;
  Eigen::VectorXd target_velocity_rad_s;
  Eigen::VectorXd target_acceleration_rad_s2;
};

enum class IkStatus {
  kSolved,        // QP solved; the state advanced by one cycle
  kSolverFailed,  // QP status != kSolved (see qpStatus()): joint targets kept, failure counted
};

const char* toString(IkStatus status);

// Exact J̇(q, v) v of every body, from one forward pass over the tree (no finite differences).
// For each body b: angular velocity omega_W[b], velocity of its origin velocity_W[b], and the
// parts of its angular and origin accelerations not proportional to vdot: the "bias"
// accelerations, alpha_bias_W[b] and accel_bias_W[b] (classical, not spatial, accelerations).
struct VelocityKinematicsData {
  std::vector<Eigen::Vector3d> omega_W;
  std::vector<Eigen::Vector3d> velocity_W;
  std::vector<Eigen::Vector3d> alpha_bias_W;
  std::vector<Eigen::Vector3d> accel_bias_W;
  explicit VelocityKinematicsData(const RobotModel& model);
};

// Fills `vel` for generalized velocity v (6 + n) at the configuration of `data`
// (forwardKinematics already run). Allocation-free.
void velocityKinematics(const RobotModel& model, const KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& v,
                        VelocityKinematicsData& vel);
// J̇ v of a frame (6: [angular; origin linear], W), so that d/dt (J v) = J vdot + J̇ v.
Vector6d frameAccelerationBias(const RobotModel& model, const KinematicsData& data, const VelocityKinematicsData& vel,
                               int frame);
// J̇_com v (3, W).
Eigen::Vector3d comAccelerationBias(const RobotModel& model, const KinematicsData& data,
                                    const VelocityKinematicsData& vel);

// The IK and its own ("commanded") state q, v. Each solve():
//   1. reads the tasks (fixed slots, edited in place by the caller between cycles),
//   2. solves the QP below for vdot,
//   3. integrates semi-implicitly:  v+ = v + vdot dt,  q+ = q (+) v+ dt  (base rotation by the
//      exponential map of the W angular velocity, integrateConfiguration), so that
//      q+_j = q_j + v_j dt + vdot_j dt^2 for every joint.
// The joint part of q+ is the position target of the servos. The floating-base part of the state
// is the observer's business: the caller overwrites it with setBaseState() before each solve()
// (if it never does, the IK integrates its own base, as in the tests).
//
// Joint limits (hard): with q_lo = lower + margin, q_hi = upper - margin, vmax = ratio * URDF
// velocity limit (none if the URDF gives <= 0), the next velocity is kept in
//   max(-vmax, (q_lo - q)/dt) <= v+ <= min(vmax, (q_hi - q)/dt),
// i.e. q+ in [q_lo, q_hi] and |v+| <= vmax. If q is already so far outside [q_lo, q_hi] that the
// interval is empty, v+ = +-vmax back towards the range. The floating base is unconstrained.
class WholeBodyIk {
 public:
  // Tasks start with the gains of `config` (feet as contact tasks, chest and pelvis with yaw
  // kFeetMean and zero roll / pitch targets, posture towards q0's joints), targets at q0, all
  // active; v = 0. Throws std::invalid_argument ("WholeBodyIk: ...") on a missing frame, a
  // non-positive dt, negative weights or margins, or a q0 of the wrong size.
  WholeBodyIk(const RobotModel& model, const IkConfig& config, const Configuration& q0);

  // Overwrites the state (v: 6 + n, zero if empty) and sets no task.
  void reset(const Configuration& q, const Eigen::VectorXd& v = Eigen::VectorXd());
  // Floating-base part of the state, from the observer: root pose in W and twist
  // [angular velocity; root origin velocity] in W.
  void setBaseState(const Eigen::Isometry3d& X_W_base, const Vector6d& twist_W);

  // Task slots. Editing them never allocates (posture vectors are sized n at construction: do not
  // resize them).
  FrameTask& foot(Foot f) { return f == Foot::kLeft ? left_foot_ : right_foot_; }
  FrameTask& leftFoot() { return left_foot_; }
  FrameTask& rightFoot() { return right_foot_; }
  ComTask& com() { return com_; }
  FrameTask& chest() { return chest_; }
  FrameTask& pelvis() { return pelvis_; }
  PostureTask& posture() { return posture_; }

  // Phase helpers: gains from the config, targets as given, task active.
  // Contact: K = foot_contact_stiffness (translation K = support_foot_linear_stiffness when
  // single_support), B = foot_contact_damping, w = contact_weight; target acceleration zero (paper).
  void setFootContact(Foot f, const Eigen::Isometry3d& pose_W, const Vector6d& velocity_W, bool single_support);
  // Swing: K = swing_foot_stiffness, B = 2 sqrt(K), w = swing_foot_weight.
  void setFootSwing(Foot f, const Eigen::Isometry3d& pose_W, const Vector6d& velocity_W,
                    const Vector6d& acceleration_W);
  // Chest orientation target: pitch about the y axis of its (feet-mean) yaw frame.
  void setChestPitch(double pitch_rad);

  // One control cycle. Allocation-free.
  IkStatus solve();

  const Configuration& configuration() const { return q_; }  // commanded q (joint targets)
  const Eigen::VectorXd& velocity() const { return v_; }     // commanded v (6 + n)
  const Eigen::VectorXd& acceleration() const { return vdot_; }  // last solution vdot (6 + n)
  // Kinematics at the current state (updated at the end of each solve() and by reset()).
  const KinematicsData& kinematics() const { return data_; }
  const VelocityKinematicsData& velocityKinematicsData() const { return vel_; }
  QpStatus qpStatus() const { return qp_status_; }
  int failureCount() const { return failure_count_; }
  const IkConfig& config() const { return config_; }
  const RobotModel& model() const { return model_; }
  // Columns (of v) on the chain from the root to `frame`'s body: the base's 6, then the joints.
  static Eigen::VectorXd chainColumns(const RobotModel& model, int frame);
  // Bounds on v+ of joint j for the current state (see the class comment).
  void jointVelocityBounds(int j, double& lo, double& hi) const;

 private:
  void updateKinematics();
  // Appends the weighted rows sqrt(w) J, sqrt(w) (xdd - J̇v) of a frame task to A_, b_.
  void addFrameTask(const FrameTask& task, int& row);
  Eigen::Matrix3d orientationTarget(const FrameTask& task, const Eigen::Matrix3d& R_current) const;

  const RobotModel& model_;
  IkConfig config_;
  int nv_ = 0;
  int nj_ = 0;
  Configuration q_, q_next_;
  Eigen::VectorXd v_, vdot_;
  KinematicsData data_;
  VelocityKinematicsData vel_;
  Eigen::VectorXd vmax_, q_lo_, q_hi_;

  FrameTask left_foot_, right_foot_, chest_, pelvis_;
  ComTask com_;
  PostureTask posture_;

  Eigen::MatrixXd J_;  // 6 x nv scratch
  Eigen::MatrixXd A_;  // 27 x nv: stacked weighted task rows
  Eigen::VectorXd b_;  // 27
  QpSolver solver_;
  QpProblem qp_;
  QpSolution solution_;
  QpStatus qp_status_ = QpStatus::kSolved;
  int failure_count_ = 0;
};

}  // namespace stairlab
