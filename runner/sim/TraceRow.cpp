#include "runner/sim/TraceRow.h"

#include <algorithm>
#include <cmath>

#include "runner/sim/SimWorld.h"
#include "stabilizer/WalkingController.h"

namespace stairlab {
namespace {

// Roll and pitch of R = Rz(yaw) Ry(pitch) Rx(roll).
void rollPitch(const Eigen::Matrix3d& R, double& roll, double& pitch) {
  pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  roll = std::atan2(R(2, 1), R(2, 2));
}

Eigen::Matrix3d soleRotation_W(const SimWorld& world, int frame) {
  const RobotModel::Frame& f = world.simModel().frames[frame];
  return world.bodyPose(f.body).linear() * f.X_body_frame.linear();
}

Eigen::Vector3d solePosition_W(const SimWorld& world, int frame) {
  const RobotModel::Frame& f = world.simModel().frames[frame];
  return world.bodyPose(f.body) * f.X_body_frame.translation();
}

}  // namespace

TraceSoleFrames traceSoleFrames(const RobotModel& sim_model) {
  return {sim_model.requireFrame("l_sole"), sim_model.requireFrame("r_sole")};
}

void fillTraceRow(const ControllerDiagnostics& d, const SimWorld& world, const TraceSoleFrames& soles,
                  const Configuration& truth_q, const Eigen::Quaterniond& commanded_base_orientation_W, TraceRow& row) {
  const GroundTruth& truth = world.truth();
  row.time_s = d.time_s;
  row.phase = toString(d.phase);
  row.step = d.step;
  row.dcm_ref_x_m = d.dcm_ref_W.x();
  row.dcm_ref_y_m = d.dcm_ref_W.y();
  row.dcm_x_m = d.dcm_measured_W.x();
  row.dcm_y_m = d.dcm_measured_W.y();
  row.zmp_ref_x_m = d.zmp_ref_W.x();
  row.zmp_ref_y_m = d.zmp_ref_W.y();
  row.zmp_cmd_x_m = d.zmp_commanded_W.x();
  row.zmp_cmd_y_m = d.zmp_commanded_W.y();
  row.zmp_qp_x_m = d.zmp_qp_W.x();
  row.zmp_qp_y_m = d.zmp_qp_W.y();
  row.zmp_x_m = d.zmp_measured_W.x();
  row.zmp_y_m = d.zmp_measured_W.y();
  row.zmp_valid = d.zmp_measured_valid ? 1 : 0;
  row.com_ref_x_m = d.com_ref_W.x();
  row.com_ref_y_m = d.com_ref_W.y();
  row.com_ref_z_m = d.com_ref_W.z();
  row.com_x_m = d.com_measured_W.x();
  row.com_y_m = d.com_measured_W.y();
  row.com_z_m = d.com_measured_W.z();
  row.left_fz_target_n = d.left_wrench_target_W[5];
  row.right_fz_target_n = d.right_wrench_target_W[5];
  row.left_fz_n = d.left_wrench_measured_W[5];
  row.right_fz_n = d.right_wrench_measured_W[5];
  row.left_fz_truth_n = truth.left_contact_wrench_W[5];
  row.right_fz_truth_n = truth.right_contact_wrench_W[5];
  row.left_fx_truth_n = truth.left_contact_wrench_W[3];
  row.left_fy_truth_n = truth.left_contact_wrench_W[4];
  row.right_fx_truth_n = truth.right_contact_wrench_W[3];
  row.right_fy_truth_n = truth.right_contact_wrench_W[4];
  row.base_tilt_rad = tiltFromVertical(truth.base_orientation_W);
  row.commanded_base_tilt_rad = tiltFromVertical(commanded_base_orientation_W);
  row.tau_nm = truth.joint_torques_nm;
  row.root_x_m = truth_q.base_position_W.x();
  row.root_y_m = truth_q.base_position_W.y();
  row.root_z_m = truth_q.base_position_W.z();
  const Eigen::Matrix3d R = truth_q.base_orientation_W.toRotationMatrix();
  row.root_yaw_rad = std::atan2(R(1, 0), R(0, 0));
  row.root_pitch_rad = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  row.root_roll_rad = std::atan2(R(2, 1), R(2, 2));
  rollPitch(soleRotation_W(world, soles.left), row.left_sole_roll_rad, row.left_sole_pitch_rad);
  rollPitch(soleRotation_W(world, soles.right), row.right_sole_roll_rad, row.right_sole_pitch_rad);
  const Eigen::Vector3d left_sole = solePosition_W(world, soles.left), right_sole = solePosition_W(world, soles.right);
  row.left_sole_x_m = left_sole.x();
  row.left_sole_z_m = left_sole.z();
  row.right_sole_x_m = right_sole.x();
  row.right_sole_z_m = right_sole.z();
  row.q_rad = truth_q.joints_rad;
}

}  // namespace stairlab
