#include "runner/sim/JointSpaceInertia.h"

#include <cassert>
#include <cmath>

#include <BulletDynamics/Featherstone/btMultiBody.h>

namespace stairlab {
namespace {

Eigen::Vector3d toEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

Eigen::Matrix3d toEigen(const btMatrix3x3& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& c) {
  Eigen::Matrix3d s;
  s << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  return s;
}

// Spatial inertia about the W origin of a body of mass m, CoM c and rotational inertia I_c about
// its CoM (in W), mapping the twist [ω; v of the origin] to the momentum [L about the origin; p].
Eigen::Matrix<double, 6, 6> inertiaAboutOrigin(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_c) {
  const Eigen::Matrix3d C = skew(c);
  Eigen::Matrix<double, 6, 6> I;
  I.topLeftCorner<3, 3>() = I_c - m * C * C;
  I.topRightCorner<3, 3>() = m * C;
  I.bottomLeftCorner<3, 3>() = -m * C;
  I.bottomRightCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  return I;
}

}  // namespace

JointSpaceInertia::JointSpaceInertia(const btMultiBody& body)
    : size_(6 + body.getNumDofs()), num_links_(body.getNumLinks()) {
  parent_dof_.assign(size_, -1);
  dof_body_.assign(size_, 0);
  body_parent_.assign(num_links_ + 1, -1);
  for (int k = 1; k < 6; ++k) parent_dof_[k] = k - 1;
  // The last velocity coordinate on the path from the root to each body (5: the base's).
  std::vector<int> last_dof(num_links_ + 1, 5);
  for (int i = 0; i < num_links_; ++i) {
    const btMultibodyLink& link = body.getLink(i);
    body_parent_[i + 1] = link.m_parent + 1;
    int previous = last_dof[link.m_parent + 1];
    for (int d = 0; d < link.m_dofCount; ++d) {
      const int k = 6 + link.m_dofOffset + d;
      parent_dof_[k] = previous;
      dof_body_[k] = i + 1;
      previous = k;
    }
    last_dof[i + 1] = previous;
  }
  body_last_dof_ = last_dof;
  composite_.resize(num_links_ + 1);
  motion_.setZero(6, size_);
  mass_.setZero(size_, size_);
  factor_.setZero(size_, size_);
  factor_inverse_.setZero(size_, size_);
  inverse_.setZero(size_, size_);
}

void JointSpaceInertia::update(const btMultiBody& body) {
  // Each body's inertia about the W origin, then the composite inertia of its subtree (children
  // have larger link indices than their parents).
  for (int b = 0; b <= num_links_; ++b) {
    const btTransform T = b == 0 ? body.getBaseWorldTransform() : body.getLink(b - 1).m_cachedWorldTransform;
    const Eigen::Matrix3d R = toEigen(T.getBasis());
    const Eigen::Vector3d c = toEigen(T.getOrigin());
    const Eigen::Vector3d diagonal = toEigen(b == 0 ? body.getBaseInertia() : body.getLinkInertia(b - 1));
    const double m = b == 0 ? body.getBaseMass() : body.getLinkMass(b - 1);
    composite_[b] = inertiaAboutOrigin(m, c, R * diagonal.asDiagonal() * R.transpose());
  }
  for (int b = num_links_; b >= 1; --b) composite_[body_parent_[b]] += composite_[b];

  // Unit twists of the velocity coordinates: the base's angular velocity and CoM velocity in W,
  // then each link's dof axes (Bullet's, in the link's CoM frame) carried to W.
  const Eigen::Vector3d base_com = toEigen(body.getBaseWorldTransform().getOrigin());
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    motion_.col(k) << e, base_com.cross(e);
    motion_.col(3 + k) << Eigen::Vector3d::Zero(), e;
  }
  for (int i = 0; i < num_links_; ++i) {
    const btMultibodyLink& link = body.getLink(i);
    const Eigen::Matrix3d R = toEigen(link.m_cachedWorldTransform.getBasis());
    const Eigen::Vector3d c = toEigen(link.m_cachedWorldTransform.getOrigin());
    for (int d = 0; d < link.m_dofCount; ++d) {
      const Eigen::Vector3d omega = R * toEigen(link.getAxisTop(d));
      const Eigen::Vector3d velocity_com = R * toEigen(link.getAxisBottom(d));
      motion_.col(6 + link.m_dofOffset + d) << omega, velocity_com + c.cross(omega);
    }
  }

  // M_kj = s_kᵀ I^C_body(k) s_j for j on the path from k to the root (composite-rigid-body).
  for (int k = 0; k < size_; ++k) {
    const Vector6d force = composite_[dof_body_[k]] * motion_.col(k);
    for (int j = k; j != -1; j = parent_dof_[j]) mass_(k, j) = motion_.col(j).dot(force);
  }
  factorise();
  invert();
  current_ = true;
}

// Featherstone's LTL factorisation (Rigid Body Dynamics Algorithms, 6.5): M = Lᵀ L with L lower
// triangular and nonzero only where M is, i.e. along each coordinate's path to the root.
void JointSpaceInertia::factorise() {
  for (int k = 0; k < size_; ++k)
    for (int j = k; j != -1; j = parent_dof_[j]) factor_(k, j) = mass_(k, j);
  for (int k = size_ - 1; k >= 0; --k) {
    factor_(k, k) = std::sqrt(factor_(k, k));
    for (int i = parent_dof_[k]; i != -1; i = parent_dof_[i]) factor_(k, i) /= factor_(k, k);
    for (int i = parent_dof_[k]; i != -1; i = parent_dof_[i])
      for (int j = i; j != -1; j = parent_dof_[j]) factor_(i, j) -= factor_(k, i) * factor_(k, j);
  }
}

// M⁻¹ = L⁻¹ L⁻ᵀ. L⁻¹ first, entry by entry along each coordinate's path to the root (L L⁻¹ = I:
// L⁻¹_ij = −Σ L_im L⁻¹_mj / L_ii over m from i's parent up to j), then the lower triangle of M⁻¹,
// row k the sum over j on k's path of L⁻¹_kj times column j of L⁻¹ (nonzero from row j on) up to
// column k, and the upper triangle copied from it. A full row k summed the same way gives entry
// (k, i > k) the same nonzero terms L⁻¹_kj L⁻¹_ij in the same order (the common ancestors of k
// and i, deepest first) plus exact zeros: the copy is that row's entry bit for bit, at half the work.
void JointSpaceInertia::invert() {
  for (int i = 0; i < size_; ++i) {
    const double d = factor_(i, i);
    factor_inverse_(i, i) = 1.0 / d;
    for (int j = parent_dof_[i]; j != -1; j = parent_dof_[j]) {
      double sum = 0.0;
      for (int m = parent_dof_[i];; m = parent_dof_[m]) {
        sum += factor_(i, m) * factor_inverse_(m, j);
        if (m == j) break;
      }
      factor_inverse_(i, j) = -sum / d;
    }
  }
  for (int k = 0; k < size_; ++k) {
    inverse_.row(k).head(k + 1).setZero();
    for (int j = k; j != -1; j = parent_dof_[j])
      inverse_.row(k).segment(j, k + 1 - j) +=
          factor_inverse_(k, j) * factor_inverse_.col(j).segment(j, k + 1 - j).transpose();
  }
  for (int k = 0; k < size_; ++k)
    for (int i = k + 1; i < size_; ++i) inverse_(k, i) = inverse_(i, k);
}

// x ← M⁻¹ x = L⁻¹ L⁻ᵀ x.
void JointSpaceInertia::solveInPlace(double* x) const {
  for (int i = size_ - 1; i >= 0; --i) {
    x[i] /= factor_(i, i);
    for (int j = parent_dof_[i]; j != -1; j = parent_dof_[j]) x[j] -= factor_(i, j) * x[i];
  }
  for (int i = 0; i < size_; ++i) {
    for (int j = parent_dof_[i]; j != -1; j = parent_dof_[j]) x[i] -= factor_(i, j) * x[j];
    x[i] /= factor_(i, i);
  }
}

void JointSpaceInertia::unitResponse(int index, double* x) const {
  assert(index >= 0 && index < size_);
  for (int i = 0; i < size_; ++i) x[i] = inverse_(index, i);
}

void JointSpaceInertia::response(const double* force, double* x) const {
  for (int i = 0; i < size_; ++i) x[i] = force[i];
  solveInPlace(x);
}

void JointSpaceInertia::pointJacobian(int body, const double* point_W, const double* direction_W, double* jacobian) const {
  const Eigen::Map<const Eigen::Vector3d> p(point_W), n(direction_W);
  for (int i = 0; i < size_; ++i) jacobian[i] = 0.0;
  for (int k = body_last_dof_[body]; k != -1; k = parent_dof_[k]) {
    const Eigen::Vector3d omega = motion_.col(k).head<3>();
    const Eigen::Vector3d velocity = motion_.col(k).tail<3>() + omega.cross(p);
    jacobian[k] = n.dot(velocity);
  }
}

void JointSpaceInertia::responseFromRows(const double* force, double* x) const {
  Eigen::Map<Eigen::VectorXd> out(x, size_);
  out.setZero();
  for (int k = 0; k < size_; ++k) {
    if (force[k] != 0.0) out += force[k] * inverse_.row(k).transpose();
  }
}

}  // namespace stairlab
