// Wrench distribution QP of the paper (Sec. II-C): splits the net contact wrench from DCM feedback
// among the feet in contact and saturates it into their contact wrench cones.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "stabilizer/Contact.h"
#include "stabilizer/ContactWrenchCone.h"
#include "stabilizer/QpSolver.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct WrenchDistributionConfig {
  double net_wrench_weight = 10000.0;   // eq. (qp-cost-1)
  double ankle_torque_weight = 100.0;   // eq. (qp-cost-2)
  double pressure_ratio_weight = 1.0;   // eq. (qp-cost-3)
  double min_pressure_n = 15.0;         // p_min of eq. (qp-cons-2)
  double friction = 0.7;                // mu of the contact wrench cone
  // Diagonal of W_ankle over (tau_x, tau_y, tau_z, f_x, f_y, f_z) of the ankle-frame wrench. The
  // paper puts 1 on the ankle torques (roll and pitch, tau_x and tau_y: the torques the ankle
  // joint produces) and a small epsilon elsewhere; the epsilons are the paper's code values.
  double ankle_weight_torque_xy = 1.0;
  double ankle_weight_torque_z = 1e-4;
  double ankle_weight_force_xy = 1e-3;
  double ankle_weight_force_z = 1e-4;
};

template <class V>
void visitFields(WrenchDistributionConfig& c, V&& v) {
  v("net_wrench_weight", c.net_wrench_weight, FieldInfo{"1", nonNegative(1e8), "weight of the net wrench error (qp-cost-1)"});
  v("ankle_torque_weight", c.ankle_torque_weight, FieldInfo{"1", nonNegative(1e8), "weight of the ankle torques (qp-cost-2)"});
  v("pressure_ratio_weight", c.pressure_ratio_weight, FieldInfo{"1", nonNegative(1e8), "weight of the pressure ratio (qp-cost-3)"});
  v("min_pressure_n", c.min_pressure_n, FieldInfo{"N", nonNegative(1000.0), "minimum normal force p_min of a foot in contact (qp-cons-2)"});
  // `scene.friction` is the simulated one.
  v("wrench_friction", c.friction, FieldInfo{"1", positive(2.0), "friction coefficient mu of the controller's contact wrench cones"});
  v("ankle_weight_torque_xy", c.ankle_weight_torque_xy, FieldInfo{"1", nonNegative(1e8), "W_ankle on the roll and pitch torques"});
  v("ankle_weight_torque_z", c.ankle_weight_torque_z, FieldInfo{"1", nonNegative(1e8), "W_ankle on the yaw torque"});
  v("ankle_weight_force_xy", c.ankle_weight_force_xy, FieldInfo{"1", nonNegative(1e8), "W_ankle on the horizontal forces"});
  v("ankle_weight_force_z", c.ankle_weight_force_z, FieldInfo{"1", nonNegative(1e8), "W_ankle on the vertical force"});
}

enum class WrenchDistributionStatus {
  kSolved,         // QP solved; targets are its optimum
  kInvalidInput,   // non-finite desired wrench, reference point, pose or rho outside [0, 1]
  kSolverFailed,   // QP solver returned anything but kSolved (see qp_status)
};

// What the targets are when status != kSolved.
enum class WrenchDistributionFallback {
  kNone,        // status == kSolved
  kLastValid,   // sole-frame wrenches of the last solved call with the same support feet
  kRatioSplit,  // pure pressures at the sole centres: desired vertical force split by rho, each
                // at least p_min (p_min alone when the desired wrench is not finite)
};

const char* toString(WrenchDistributionStatus status);

// Target of one foot. Zero (cop at the centre, zero pressure) for a foot not in contact.
struct FootWrenchTarget {
  Wrench w_C = Wrench::Zero();      // in the sole-centre frame C, about C's origin
  Wrench w_W = Wrench::Zero();      // same wrench in world orientation, about the sole centre
  Eigen::Vector2d cop_C = Eigen::Vector2d::Zero();  // p_qp: CoP (x, y) in C, m
  double pressure_n = 0.0;          // f_z in C, N
};

struct WrenchDistributionResult {
  WrenchDistributionStatus status = WrenchDistributionStatus::kSolved;
  WrenchDistributionFallback fallback = WrenchDistributionFallback::kNone;
  QpStatus qp_status = QpStatus::kSolved;
  FootWrenchTarget left;
  FootWrenchTarget right;
  Wrench net_Z = Wrench::Zero();  // distributed net wrench, world orientation, about p_ref_W
  // z_qp: ZMP of net_Z on the horizontal plane through p_ref_W (m, W); p_ref_W itself if the net
  // pressure is not positive.
  Eigen::Vector3d zmp_W = Eigen::Vector3d::Zero();
  int failure_count = 0;          // calls so far with status != kSolved
};

// ZMP of a wrench w (world orientation, about point o_W) on the plane z = plane_z_W. Returns o_W
// projected on the plane when f_z <= 0.
Eigen::Vector3d zmpOfWrench(const Wrench& w, const Eigen::Vector3d& o_W, double plane_z_W);

// Holds the QP solver and the constant parts of both QPs (cones, p_min rows, ankle cost), so
// that each call only refills the pose-dependent blocks: no allocation after construction.
//
// Frames: C = sole centre (z = contact normal), A = ankle frame of the paper (sole frame closest
// to the ankle joint), fixed in C by X_C_A. Z = world orientation with origin at the caller's
// reference point p_ref_W (e.g. the reference ZMP): the desired and distributed net wrenches are
// taken about Z's origin, never about the world origin, so results do not degrade far from it.
class WrenchDistributor {
 public:
  // half_length_m, half_width_m: sole half extents along the sole-centre x and y axes (both feet).
  // Throws std::invalid_argument on bad sole geometry, negative friction, weights or p_min.
  WrenchDistributor(const WrenchDistributionConfig& config, double half_length_m, double half_width_m,
                    const Eigen::Isometry3d& X_C_A_left = Eigen::Isometry3d::Identity(),
                    const Eigen::Isometry3d& X_C_A_right = Eigen::Isometry3d::Identity());

  // Double support. w_des_Z: desired net wrench (6, world orientation, about p_ref_W).
  // X_W_LC, X_W_RC: sole-centre poses in W. rho in [0, 1]: prescribed share of the left foot in
  // the total pressure (cost (1 - rho) f_Lz - rho f_Rz): rho = 0 loads the right foot.
  WrenchDistributionStatus distributeDoubleSupport(const Wrench& w_des_Z, const Eigen::Vector3d& p_ref_W,
                                                   const Eigen::Isometry3d& X_W_LC,
                                                   const Eigen::Isometry3d& X_W_RC, double rho,
                                                   WrenchDistributionResult& result);

  // Single support on `foot` with sole-centre pose X_W_C: the closest wrench to w_des_Z (in
  // the Euclidean norm of Z coordinates) inside the foot's cone with f_z >= p_min. p_min is kept
  // here, unlike the paper's double-support-only statement, so that the CoP target p_qp = tau/f_z
  // handed to foot damping control is always defined.
  WrenchDistributionStatus distributeSingleSupport(Foot foot, const Wrench& w_des_Z,
                                                   const Eigen::Vector3d& p_ref_W,
                                                   const Eigen::Isometry3d& X_W_C,
                                                   WrenchDistributionResult& result);

  // Half-lengths of the two soles' supports from now on [m] (a sole whose heel overhangs a tread's
  // edge is supported on less than its length: Contact::half_length_m); the half-width stays the
  // constructor's. Allocation-free; throws std::invalid_argument for a half-length not positive.
  void setHalfLengths(double left_m, double right_m);

  const ContactWrenchConeMatrix& cone() const { return U_; }
  const WrenchDistributionConfig& config() const { return config_; }
  int failureCount() const { return failure_count_; }

 private:
  enum class Support { kNone, kDouble, kLeft, kRight };

  void fillTarget(const Wrench& w_C, const Eigen::Isometry3d& X_W_C, FootWrenchTarget& target) const;
  // Net wrench about p_ref_W (relative positions only, for precision far from the origin), ZMP and
  // failure count from the feet targets already filled in.
  void finish(Support support, const Eigen::Vector3d& p_ref_W, const Eigen::Isometry3d& X_W_LC,
              const Eigen::Isometry3d& X_W_RC, WrenchDistributionResult& result) const;
  WrenchDistributionStatus fail(WrenchDistributionStatus status, Support support, const Wrench& w_des_Z,
                                double rho, const Eigen::Vector3d& p_ref_W, const Eigen::Isometry3d& X_W_LC,
                                const Eigen::Isometry3d& X_W_RC, WrenchDistributionResult& result);

  WrenchDistributionConfig config_;
  ContactWrenchConeMatrix U_;
  double half_width_m_ = 0.0;
  double left_half_length_m_ = 0.0, right_half_length_m_ = 0.0;
  ContactWrenchConeMatrix U_left_, U_right_;  // U_ unless setHalfLengths changed them
  Eigen::Matrix<double, 6, 6> H_ankle_left_;   // ankle_torque_weight * T_AC' W_ankle T_AC
  Eigen::Matrix<double, 6, 6> H_ankle_right_;
  QpSolver solver_;
  QpProblem double_qp_;   // 12 variables [w_LC; w_RC], 34 inequalities
  QpProblem single_qp_;   // 6 variables w_C, 17 inequalities
  QpSolution double_solution_;
  QpSolution single_solution_;
  Eigen::Matrix<double, 6, 12> J_net_;   // net wrench in Z = J_net_ [w_LC; w_RC]
  Support last_valid_support_ = Support::kNone;
  Wrench last_valid_left_C_ = Wrench::Zero();
  Wrench last_valid_right_C_ = Wrench::Zero();
  int failure_count_ = 0;
};

}  // namespace stairlab
