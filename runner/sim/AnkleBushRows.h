// The implicit ankle bush in Bullet (AnkleBush.h): three soft velocity rows on the foot's
// spherical joint, one per sole axis, solved by Bullet's multibody solver with the servos and the
// contacts. Each row is the backward-Euler spring-damper τ = −K (θ + dt θ̇⁺) − D θ̇⁺ as a soft
// constraint (implicitPdRow with target 0: θ̇⁺ = v_target − c λ), stable at any step and
// stiffness. The rows start from the last step's impulses (warm start), so that at rest the
// static torque −K θ accumulates over steps instead of depending on 10 Gauss-Seidel iterations.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <Eigen/Dense>

namespace stairlab {

class AnkleBushRows : public btMultiBodyConstraint {
 public:
  // `foot_link`: Bullet index of the foot link on a spherical joint; `R_sole_dof`: rotation from
  // the joint's velocity coordinates to the sole axes; K and D per sole axis.
  AnkleBushRows(btMultiBody* body, int foot_link, const Eigen::Matrix3d& R_sole_dof,
                const Eigen::Vector3d& stiffness_nm_rad, const Eigen::Vector3d& damping_nms_rad, double dt_s);
  // The deflection θ at the start of the coming step, sole axes [rad].
  void setDeflection(const Eigen::Vector3d& deflection_rad) { deflection_rad_ = deflection_rad; }
  void finalizeMultiDof() override;
  int getIslandIdA() const override;
  int getIslandIdB() const override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;
  void debugDraw(class btIDebugDraw*) override {}
  // The rows' impulses of the last step, sole axes [N m s].
  Eigen::Vector3d impulse() const;
  // Forgets the last step's impulses (a world reset).
  void reset();

 private:
  Eigen::Matrix3d R_sole_dof_;
  Eigen::Vector3d stiffness_, damping_;
  double dt_s_;
  Eigen::Vector3d deflection_rad_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d warm_start_ = Eigen::Vector3d::Zero();  // impulse applied before the iterations
};

}  // namespace stairlab
