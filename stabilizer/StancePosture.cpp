#include "stabilizer/StancePosture.h"

#include <algorithm>
#include <cmath>

namespace stairlab {
namespace {

Eigen::Vector3d rotationError(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_target) {
  const Eigen::AngleAxisd aa(R_target * R.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace

StanceResult solveStance(const RobotModel& model, const std::vector<StanceTarget>& targets,
                         const Eigen::Vector2d& com_xy_W, Configuration& q, int max_iterations, double com_z_W) {
  const int nv = model.numVelocities();
  const int com_rows = std::isfinite(com_z_W) ? 3 : 2;
  const int rows = 6 * static_cast<int>(targets.size()) + com_rows + 3;
  KinematicsData data(model);
  Eigen::MatrixXd A(rows, nv), J6(6, nv), Jc(3, nv);
  Eigen::VectorXd e(rows);
  const double damping = 1e-6;  // Levenberg damping: small steps in directions the tasks leave free
  StanceResult result;
  for (int it = 0; it < max_iterations; ++it) {
    forwardKinematics(model, q, data);
    int r = 0;
    double frame_error = 0.0;
    for (const auto& t : targets) {
      const Eigen::Isometry3d X = framePose(model, data, t.frame);
      frameJacobian(model, data, t.frame, J6);
      A.middleRows(r, 6) = J6;
      e.segment<3>(r) = rotationError(X.linear(), t.pose_W.linear());
      e.segment<3>(r + 3) = t.pose_W.translation() - X.translation();
      frame_error = std::max(frame_error, e.segment<6>(r).cwiseAbs().maxCoeff());
      r += 6;
    }
    comJacobian(model, data, Jc);
    A.middleRows(r, com_rows) = Jc.topRows(com_rows);
    e.segment<2>(r) = com_xy_W - centerOfMass(data).head<2>();
    if (com_rows == 3) e[r + 2] = com_z_W - centerOfMass(data).z();
    const int com_row = r;
    r += com_rows;
    A.middleRows(r, 3).setZero();
    A.middleRows(r, 3).leftCols<3>().setIdentity();
    e.segment<3>(r) = rotationError(q.base_orientation_W.toRotationMatrix(), Eigen::Matrix3d::Identity());
    result.iterations = it;
    result.residual = e.norm();
    if (frame_error < 1e-9 && e.segment(com_row, com_rows).norm() < 1e-9) {
      result.converged = true;
      break;
    }
    Eigen::MatrixXd H = A.transpose() * A;
    Eigen::VectorXd g = A.transpose() * e;
    H.diagonal().array() += damping;
    const Eigen::VectorXd dv = H.ldlt().solve(g);
    integrateConfiguration(q, dv, 1.0, q);
    for (int j = 0; j < model.numJoints(); ++j)
      q.joints_rad[j] = std::clamp(q.joints_rad[j], model.joints[j].lower_rad, model.joints[j].upper_rad);
  }
  return result;
}

}  // namespace stairlab
