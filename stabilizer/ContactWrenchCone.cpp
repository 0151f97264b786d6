#include "stabilizer/ContactWrenchCone.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

}  // namespace

ContactWrenchConeMatrix contactWrenchCone(double half_length_m, double half_width_m, double friction) {
  const double X = half_length_m;
  const double Y = half_width_m;
  const double mu = friction;
  if (!(std::isfinite(X) && X > 0.0)) {
    throw std::invalid_argument("contactWrenchCone: half_length_m = " + std::to_string(X));
  }
  if (!(std::isfinite(Y) && Y > 0.0)) {
    throw std::invalid_argument("contactWrenchCone: half_width_m = " + std::to_string(Y));
  }
  if (!(std::isfinite(mu) && mu >= 0.0)) {
    throw std::invalid_argument("contactWrenchCone: friction = " + std::to_string(mu));
  }
  ContactWrenchConeMatrix U = ContactWrenchConeMatrix::Zero();
  // Columns: tau_x, tau_y, tau_z, f_x, f_y, f_z.
  U.row(0) << 0, 0, 0, +1, 0, -mu;
  U.row(1) << 0, 0, 0, -1, 0, -mu;
  U.row(2) << 0, 0, 0, 0, +1, -mu;
  U.row(3) << 0, 0, 0, 0, -1, -mu;
  U.row(4) << +1, 0, 0, 0, 0, -Y;
  U.row(5) << -1, 0, 0, 0, 0, -Y;
  U.row(6) << 0, +1, 0, 0, 0, -X;
  U.row(7) << 0, -1, 0, 0, 0, -X;
  int row = 8;
  for (const double s1 : {+1.0, -1.0}) {
    for (const double s2 : {+1.0, -1.0}) {
      // -mu (X+Y) fz + s1 (Y fx - mu tau_x) + s2 (X fy - mu tau_y) - tau_z <= 0
      U.row(row++) << -s1 * mu, -s2 * mu, -1, s1 * Y, s2 * X, -mu * (X + Y);
    }
  }
  for (const double s1 : {+1.0, -1.0}) {
    for (const double s2 : {+1.0, -1.0}) {
      // tau_z - mu (X+Y) fz + s1 (Y fx + mu tau_x) + s2 (X fy + mu tau_y) <= 0
      U.row(row++) << s1 * mu, s2 * mu, +1, s1 * Y, s2 * X, -mu * (X + Y);
    }
  }
  return U;
}

WrenchTransform wrenchTransform(const Eigen::Isometry3d& X_A_B) {
  const Eigen::Matrix3d R = X_A_B.linear();
  WrenchTransform T = WrenchTransform::Zero();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 3>() = skew(X_A_B.translation()) * R;
  T.bottomRightCorner<3, 3>() = R;
  return T;
}

Wrench shiftWrench(const Wrench& w, const Eigen::Vector3d& from_point, const Eigen::Vector3d& to_point) {
  Wrench out = w;
  out.head<3>() += (from_point - to_point).cross(w.tail<3>());
  return out;
}

Wrench rotateWrench(const Eigen::Matrix3d& R_A_B, const Wrench& w_B) {
  Wrench out;
  out.head<3>() = R_A_B * w_B.head<3>();
  out.tail<3>() = R_A_B * w_B.tail<3>();
  return out;
}

ContactWrenchConeMatrix transformCone(const ContactWrenchConeMatrix& U_C, const Eigen::Isometry3d& X_A_C) {
  return U_C * wrenchTransform(X_A_C.inverse());
}

}  // namespace stairlab
