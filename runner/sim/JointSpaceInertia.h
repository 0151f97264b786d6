// The joint-space inertia M of a btMultiBody in Bullet's own velocity coordinates (base angular
// velocity and CoM velocity in W, then the dofs in link order), built once per step by the
// composite-rigid-body algorithm, factorised as M = Lᵀ L along the tree (Featherstone's LTL), and
// M⁻¹ = L⁻¹ L⁻ᵀ formed with the tree's sparsity, so that every servo row's response M⁻¹ e_k is a
// row of one per-step inverse, and a contact row's M⁻¹ Jᵀ a sum of a few rows, instead of one
// articulated-body pass each (Bullet's calcAccelerationDeltasMultiDof), the dominant cost of the
// Bullet step (issue 21). Equal to Bullet's responses to round-off, not bit for bit.
#pragma once

#include <vector>

#include <Eigen/Dense>

class btMultiBody;

namespace stairlab {

class JointSpaceInertia {
 public:
  // Sized for `body` (finalized, fixed topology); nothing allocates afterwards.
  explicit JointSpaceInertia(const btMultiBody& body);

  // M and its factor for `body`'s current configuration (the links' cached world transforms, which
  // Bullet's forwardKinematics refreshes at the start of its constraint solve).
  void update(const btMultiBody& body);

  // Marks the factor stale (the configuration moved); `current()` is false until the next update.
  void invalidate() { current_ = false; }
  bool current() const { return current_; }

  // response = M⁻¹ e_index (row `index` of the inverse, M being symmetric), `index` over the
  // 6 + dofs velocity coordinates; `response` has 6 + dofs entries.
  void unitResponse(int index, double* response) const;

  // response = M⁻¹ force (dense, for tests and any row).
  void response(const double* force, double* response) const;

  // response = M⁻¹ force as the sum of the rows of M⁻¹ that force's nonzero entries pick (a
  // contact Jacobian's path to the root). Cheaper than `response` for a few nonzero entries;
  // equal to it to round-off.
  void responseFromRows(const double* force, double* response) const;

  // jacobian = the row J with J v = direction · (velocity of the point fixed to `body` (0 the base,
  // link + 1) at `point_W`), from the last update's unit twists: nonzero along the body's path to
  // the root only. Bullet's fillContactJacobianMultiDof to round-off.
  void pointJacobian(int body, const double* point_W, const double* direction_W, double* jacobian) const;

  int size() const { return size_; }
  // The lower triangle of M as last built (before factorising), for tests.
  const Eigen::MatrixXd& massMatrix() const { return mass_; }

 private:
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  void factorise();
  void invert();
  void solveInPlace(double* x) const;

  int size_ = 0;
  int num_links_ = 0;
  bool current_ = false;
  std::vector<int> parent_dof_;    // per velocity coordinate: its parent coordinate in the tree, -1 at the root
  std::vector<int> dof_body_;      // per velocity coordinate: the body (0 base, link + 1) it moves
  std::vector<int> body_parent_;   // per body: its parent body, -1 for the base
  std::vector<int> body_last_dof_; // per body: the last velocity coordinate on its path (5: the base's)
  std::vector<Matrix6d, Eigen::aligned_allocator<Matrix6d>> composite_;  // per body, about the W origin
  Eigen::Matrix<double, 6, Eigen::Dynamic> motion_;  // per coordinate: its unit twist [ω; v at the W origin]
  Eigen::MatrixXd mass_;    // lower triangle of M (entries along the tree only)
  Eigen::MatrixXd factor_;  // L, M = Lᵀ L, same sparsity
  Eigen::MatrixXd factor_inverse_;  // L⁻¹, lower triangular with L's sparsity (column j nonzero from row j)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> inverse_;  // M⁻¹, every row
};

}  // namespace stairlab
