// One row of the closed loop's trace (`stairlab run --trace`, one per control cycle) and its field
// list: the single description of the CSV's header, its rows and docs/outputs.md's trace table.
// Every scalar column carries its unit in its name (trace format 2: runner/common/TraceFormat.h
// lists format 1's names, which readers still accept).
// Precision in the CSV follows the unit: m 6 decimals, rad 5, s, N and N·m 3.
#pragma once

#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct ControllerDiagnostics;
struct GroundTruth;

struct TraceRow {
  double time_s = 0.0;
  const char* phase = "";
  int step = 0;
  double dcm_ref_x_m = 0.0, dcm_ref_y_m = 0.0, dcm_x_m = 0.0, dcm_y_m = 0.0;
  double zmp_ref_x_m = 0.0, zmp_ref_y_m = 0.0, zmp_cmd_x_m = 0.0, zmp_cmd_y_m = 0.0;
  double zmp_qp_x_m = 0.0, zmp_qp_y_m = 0.0, zmp_x_m = 0.0, zmp_y_m = 0.0;
  int zmp_valid = 0;
  double com_ref_x_m = 0.0, com_ref_y_m = 0.0, com_ref_z_m = 0.0, com_x_m = 0.0, com_y_m = 0.0, com_z_m = 0.0;
  double left_fz_target_n = 0.0, right_fz_target_n = 0.0, left_fz_n = 0.0, right_fz_n = 0.0;
  double left_fz_truth_n = 0.0, right_fz_truth_n = 0.0;
  double left_fx_truth_n = 0.0, left_fy_truth_n = 0.0, right_fx_truth_n = 0.0, right_fy_truth_n = 0.0;
  double base_tilt_rad = 0.0, commanded_base_tilt_rad = 0.0;
  double root_x_m = 0.0, root_y_m = 0.0, root_z_m = 0.0, root_roll_rad = 0.0, root_pitch_rad = 0.0, root_yaw_rad = 0.0;
  double left_sole_roll_rad = 0.0, left_sole_pitch_rad = 0.0, right_sole_roll_rad = 0.0, right_sole_pitch_rad = 0.0;
  double left_sole_x_m = 0.0, left_sole_z_m = 0.0, right_sole_x_m = 0.0, right_sole_z_m = 0.0;
  Eigen::VectorXd tau_nm;  // one column per joint, model order
  Eigen::VectorXd q_rad;   // one column per joint, model order
};

// All positions in the world frame W. `tau_` is one column `tau_<JOINT>` per joint.
template <class R>
  requires std::is_same_v<std::remove_const_t<R>, TraceRow>
void visitFields(R& r, auto&& v) {
  v("time_s", r.time_s, FieldInfo{"s", nonNegative(), "controller time of the cycle"});
  v("phase", r.phase, FieldInfo{"", {}, "gait phase: initial_double_support, single_support, double_support, final_double_support"});
  v("step", r.step, FieldInfo{"1", nonNegative(), "footstep plan step"});
  v("dcm_ref_x_m", r.dcm_ref_x_m, FieldInfo{"m", {}, "pattern DCM ξ_d, x"});
  v("dcm_ref_y_m", r.dcm_ref_y_m, FieldInfo{"m", {}, "pattern DCM ξ_d, y"});
  v("dcm_x_m", r.dcm_x_m, FieldInfo{"m", {}, "observer DCM ξ_m, x"});
  v("dcm_y_m", r.dcm_y_m, FieldInfo{"m", {}, "observer DCM ξ_m, y"});
  v("zmp_ref_x_m", r.zmp_ref_x_m, FieldInfo{"m", {}, "pattern ZMP z_d, x"});
  v("zmp_ref_y_m", r.zmp_ref_y_m, FieldInfo{"m", {}, "pattern ZMP z_d, y"});
  v("zmp_cmd_x_m", r.zmp_cmd_x_m, FieldInfo{"m", {}, "commanded ZMP z of the DCM feedback, x"});
  v("zmp_cmd_y_m", r.zmp_cmd_y_m, FieldInfo{"m", {}, "commanded ZMP z of the DCM feedback, y"});
  v("zmp_qp_x_m", r.zmp_qp_x_m, FieldInfo{"m", {}, "distributed ZMP z_qp, x"});
  v("zmp_qp_y_m", r.zmp_qp_y_m, FieldInfo{"m", {}, "distributed ZMP z_qp, y"});
  v("zmp_x_m", r.zmp_x_m, FieldInfo{"m", {}, "measured ZMP z_m (ankle sensors), x"});
  v("zmp_y_m", r.zmp_y_m, FieldInfo{"m", {}, "measured ZMP z_m (ankle sensors), y"});
  v("zmp_valid", r.zmp_valid, FieldInfo{"1", interval(0, 1), "1 when the sensed vertical force defines z_m"});
  v("com_ref_x_m", r.com_ref_x_m, FieldInfo{"m", {}, "CoM target c_d, x"});
  v("com_ref_y_m", r.com_ref_y_m, FieldInfo{"m", {}, "CoM target c_d, y"});
  v("com_ref_z_m", r.com_ref_z_m, FieldInfo{"m", {}, "CoM target c_d, z"});
  v("com_x_m", r.com_x_m, FieldInfo{"m", {}, "measured CoM c_m, x"});
  v("com_y_m", r.com_y_m, FieldInfo{"m", {}, "measured CoM c_m, y"});
  v("com_z_m", r.com_z_m, FieldInfo{"m", {}, "measured CoM c_m, z"});
  v("left_fz_target_n", r.left_fz_target_n, FieldInfo{"N", {}, "left foot vertical force from the wrench QP"});
  v("right_fz_target_n", r.right_fz_target_n, FieldInfo{"N", {}, "right foot vertical force from the wrench QP"});
  v("left_fz_n", r.left_fz_n, FieldInfo{"N", {}, "left foot vertical force, ankle sensor"});
  v("right_fz_n", r.right_fz_n, FieldInfo{"N", {}, "right foot vertical force, ankle sensor"});
  v("left_fz_truth_n", r.left_fz_truth_n, FieldInfo{"N", {}, "left foot vertical force, contact manifolds (truth)"});
  v("right_fz_truth_n", r.right_fz_truth_n, FieldInfo{"N", {}, "right foot vertical force, contact manifolds (truth)"});
  v("left_fx_truth_n", r.left_fx_truth_n, FieldInfo{"N", {}, "left foot contact force, x (truth)"});
  v("left_fy_truth_n", r.left_fy_truth_n, FieldInfo{"N", {}, "left foot contact force, y (truth)"});
  v("right_fx_truth_n", r.right_fx_truth_n, FieldInfo{"N", {}, "right foot contact force, x (truth)"});
  v("right_fy_truth_n", r.right_fy_truth_n, FieldInfo{"N", {}, "right foot contact force, y (truth)"});
  v("base_tilt_rad", r.base_tilt_rad, FieldInfo{"rad", interval(0, std::numbers::pi), "root link z axis from vertical (truth)"});
  v("commanded_base_tilt_rad", r.commanded_base_tilt_rad,
    FieldInfo{"rad", interval(0, std::numbers::pi), "the same in the IK's configuration"});
  v("root_x_m", r.root_x_m, FieldInfo{"m", {}, "root link origin, x (truth)"});
  v("root_y_m", r.root_y_m, FieldInfo{"m", {}, "root link origin, y (truth)"});
  v("root_z_m", r.root_z_m, FieldInfo{"m", {}, "root link origin, z (truth)"});
  v("root_roll_rad", r.root_roll_rad, FieldInfo{"rad", {}, "root link orientation R = Rz(yaw) Ry(pitch) Rx(roll), roll (truth)"});
  v("root_pitch_rad", r.root_pitch_rad, FieldInfo{"rad", {}, "root link orientation, pitch (truth)"});
  v("root_yaw_rad", r.root_yaw_rad, FieldInfo{"rad", {}, "root link orientation, yaw (truth)"});
  v("left_sole_roll_rad", r.left_sole_roll_rad,
    FieldInfo{"rad", interval(-std::numbers::pi, std::numbers::pi),
              "left sole frame orientation in W, Rz Ry Rx as root_*, roll (truth; > 0: left edge up)"});
  v("left_sole_pitch_rad", r.left_sole_pitch_rad,
    FieldInfo{"rad", interval(-std::numbers::pi / 2, std::numbers::pi / 2),
              "left sole frame orientation, pitch (truth; > 0: toe down, heel up; < 0: heel down, toe up)"});
  v("right_sole_roll_rad", r.right_sole_roll_rad,
    FieldInfo{"rad", interval(-std::numbers::pi, std::numbers::pi), "the same for the right sole, roll"});
  v("right_sole_pitch_rad", r.right_sole_pitch_rad,
    FieldInfo{"rad", interval(-std::numbers::pi / 2, std::numbers::pi / 2), "the same for the right sole, pitch"});
  v("left_sole_x_m", r.left_sole_x_m, FieldInfo{"m", {}, "left sole frame origin (sole centre, bottom surface), x (truth)"});
  v("left_sole_z_m", r.left_sole_z_m, FieldInfo{"m", {}, "left sole frame origin, z (truth): on a tread, the tread's height"});
  v("right_sole_x_m", r.right_sole_x_m, FieldInfo{"m", {}, "the same for the right sole, x"});
  v("right_sole_z_m", r.right_sole_z_m, FieldInfo{"m", {}, "the same for the right sole, z"});
  v("tau_", r.tau_nm, FieldInfo{"N·m", {}, "motor torque of each joint over the last physics step (truth)"});
  v("q_", r.q_rad, FieldInfo{"rad", {}, "angle of each joint (truth): with the root pose, the robot's configuration for replay"});
}

// Names of the trace's scalar columns in file order (the per-joint tau_/q_ families aside): what
// a file must carry to be a trace.
inline std::vector<std::string> scalarTraceColumns() {
  std::vector<std::string> names;
  TraceRow row;
  visitFields(row, [&](const char* key, const auto& value, const FieldInfo&) {
    if constexpr (!std::is_same_v<std::decay_t<decltype(value)>, Eigen::VectorXd>) names.emplace_back(key);
  });
  return names;
}

struct Configuration;
struct RobotModel;
class SimWorld;

// The simulated robot's sole frames (`l_sole`, `r_sole` of SimWorld::simModel(): on the realistic
// plant they sit on the foot below the ankle bush, the body that touches the ground).
struct TraceSoleFrames {
  int left = -1, right = -1;
};
TraceSoleFrames traceSoleFrames(const RobotModel& sim_model);

// Fills `row` (whose tau_nm and q_rad have one entry per joint) from one cycle of `world`;
// `truth_q` is the simulated robot's configuration (SimWorld::readConfiguration). Allocates nothing.
void fillTraceRow(const ControllerDiagnostics& d, const SimWorld& world, const TraceSoleFrames& soles,
                  const Configuration& truth_q, const Eigen::Quaterniond& commanded_base_orientation_W, TraceRow& row);

}  // namespace stairlab
