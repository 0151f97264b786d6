#include "stabilizer/Kinematics.h"

#include <cassert>

namespace stairlab {

void forwardKinematics(const RobotModel& model, const Configuration& q, KinematicsData& data) {
  assert(q.joints_rad.size() == model.numJoints());
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const RobotModel::Body& body = model.bodies[b];
    Eigen::Isometry3d& X = data.X_W_body[b];
    if (body.parent < 0) {
      X.linear() = q.base_orientation_W.normalized().toRotationMatrix();
      X.translation() = q.base_position_W;
    } else {
      X = data.X_W_body[body.parent] * body.X_parent_body;
      if (body.joint >= 0) X.linear() = X.linear() * Eigen::AngleAxisd(q.joints_rad[body.joint], body.axis).toRotationMatrix();
    }
    data.com_W[b] = X * body.com_B;
    weighted += body.mass_kg * data.com_W[b];
  }
  data.com_total_W = weighted / model.mass_kg;
}

Eigen::Isometry3d framePose(const RobotModel& model, const KinematicsData& data, int frame) {
  const RobotModel::Frame& f = model.frames[frame];
  return data.X_W_body[f.body] * f.X_body_frame;
}

namespace {

// Adds `scale` times the Jacobian of point p_W fixed on `body` to the 3-row block `linear`.
template <class Rows>
void accumulatePoint(const RobotModel& model, const KinematicsData& data, int body, const Eigen::Vector3d& p_W,
                     double scale, Rows&& linear) {
  // v_p = v_base + w_base x (p - p_base) + sum_j axis_j x (p - o_j) qdot_j
  const Eigen::Vector3d r = p_W - data.X_W_body[0].translation();
  Eigen::Matrix3d skew_r;
  skew_r << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  linear.template leftCols<3>() -= scale * skew_r;
  linear.template middleCols<3>(3) += scale * Eigen::Matrix3d::Identity();
  for (int j : model.bodies[body].joint_path) {
    const int jb = model.joints[j].body;
    const Eigen::Isometry3d& X = data.X_W_body[jb];
    linear.col(6 + j) += scale * (X.linear() * model.bodies[jb].axis).cross(p_W - X.translation());
  }
}

}  // namespace

void pointJacobian(const RobotModel& model, const KinematicsData& data, int body, const Eigen::Vector3d& p_W,
                   Eigen::Ref<Eigen::MatrixXd> J) {
  assert(J.rows() == 3 && J.cols() == model.numVelocities());
  J.setZero();
  accumulatePoint(model, data, body, p_W, 1.0, J);
}

void frameJacobian(const RobotModel& model, const KinematicsData& data, int frame, Eigen::Ref<Eigen::MatrixXd> J) {
  assert(J.rows() == 6 && J.cols() == model.numVelocities());
  J.setZero();
  const int body = model.frames[frame].body;
  const Eigen::Vector3d p_W = framePose(model, data, frame).translation();
  J.block<3, 3>(0, 0).setIdentity();
  for (int j : model.bodies[body].joint_path) {
    const int jb = model.joints[j].body;
    J.block<3, 1>(0, 6 + j) = data.X_W_body[jb].linear() * model.bodies[jb].axis;
  }
  auto linear = J.bottomRows<3>();
  accumulatePoint(model, data, body, p_W, 1.0, linear);
}

void comJacobian(const RobotModel& model, const KinematicsData& data, Eigen::Ref<Eigen::MatrixXd> J) {
  assert(J.rows() == 3 && J.cols() == model.numVelocities());
  J.setZero();
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    if (model.bodies[b].mass_kg <= 0.0) continue;
    accumulatePoint(model, data, static_cast<int>(b), data.com_W[b], model.bodies[b].mass_kg / model.mass_kg, J);
  }
}

void integrateConfiguration(const Configuration& q, const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                            Configuration& out) {
  const Eigen::Vector3d w = v.head<3>() * dt;
  const double angle = w.norm();
  const Eigen::Quaterniond dq =
      angle > 1e-15 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) : Eigen::Quaterniond::Identity();
  out.base_orientation_W = (dq * q.base_orientation_W).normalized();
  out.base_position_W = q.base_position_W + v.segment<3>(3) * dt;
  out.joints_rad = q.joints_rad + v.tail(q.joints_rad.size()) * dt;
}

}  // namespace stairlab
