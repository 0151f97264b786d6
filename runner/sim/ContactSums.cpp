#include "runner/sim/ContactSums.h"

namespace stairlab {

void clearContacts(GroundTruth& truth) {
  truth.left_contact_wrench_W.setZero();
  truth.right_contact_wrench_W.setZero();
  truth.left_contact_points = truth.right_contact_points = 0;
  truth.non_foot_contact.clear();
}

void addContact(GroundTruth& truth, const RobotModel& sim_model, const SimFrames& frames,
                const Eigen::Vector3d& left_sole_W, const Eigen::Vector3d& right_sole_W, int sim_body,
                const Eigen::Vector3d& point_W, const Eigen::Vector3d& force_W) {
  if (sim_body == frames.left_foot_body || sim_body == frames.right_foot_body) {
    const bool left = sim_body == frames.left_foot_body;
    Vector6d& wrench = left ? truth.left_contact_wrench_W : truth.right_contact_wrench_W;
    wrench.head<3>() += (point_W - (left ? left_sole_W : right_sole_W)).cross(force_W);
    wrench.tail<3>() += force_W;
    (left ? truth.left_contact_points : truth.right_contact_points)++;
  } else if (force_W.norm() > 0.0 && truth.non_foot_contact.empty()) {
    truth.non_foot_contact = sim_model.bodies[sim_body].name;
    truth.non_foot_contact_point_W = point_W;
  }
}

}  // namespace stairlab
