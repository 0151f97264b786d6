// Contact wrench cone of a rectangular sole (closed form of Caron, Pham, Nakamura, ICRA 2015) and
// the spatial-force transforms needed to move wrenches and cones between frames.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace stairlab {

// Wrench [torque (N m); force (N)], about the origin of the frame it is expressed in.
using Wrench = Eigen::Matrix<double, 6, 1>;
// 6 x 6 map between wrench coordinates of two frames.
using WrenchTransform = Eigen::Matrix<double, 6, 6>;
// 16 x 6 halfspace matrix of a contact wrench cone: a wrench w is contact-stable iff U w <= 0.
using ContactWrenchConeMatrix = Eigen::Matrix<double, 16, 6>;

// U for a sole of half-length X = half_length_m (along the sole's x axis) and half-width
// Y = half_width_m (along y), friction coefficient mu = friction, acting on wrenches [tau; f] taken at the sole centre, in the sole frame (z = contact normal, into
// the robot). Rows, all of the form (row . w <= 0):
//   0-3   friction      +-fx <= mu fz, +-fy <= mu fz
//   4-7   CoP           +-tau_x <= Y fz, +-tau_y <= X fz
//   8-11  yaw minimum   tau_min <= tau_z, tau_min = -mu (X+Y) fz + |Y fx - mu tau_x| + |X fy - mu tau_y|
//   12-15 yaw maximum   tau_z <= tau_max, tau_max = mu (X+Y) fz - |Y fx + mu tau_x| - |X fy + mu tau_y|
// (each absolute-value pair expands into 4 sign combinations). Throws std::invalid_argument on
// non-positive or non-finite dimensions or a negative friction coefficient.
ContactWrenchConeMatrix contactWrenchCone(double half_length_m, double half_width_m, double friction);

// Wrench transform of the pose X_A_B (frame B in frame A): w_A = wrenchTransform(X_A_B) * w_B,
// i.e. f_A = R f_B, tau_A = R tau_B + p x (R f_B) with (R, p) = X_A_B. Featherstone's X^*.
WrenchTransform wrenchTransform(const Eigen::Isometry3d& X_A_B);

// Same wrench about another point, orientation unchanged: tau_to = tau_from + (from - to) x f.
Wrench shiftWrench(const Wrench& w, const Eigen::Vector3d& from_point, const Eigen::Vector3d& to_point);

// Same wrench, same point, coordinates rotated: [R tau; R f] with R = R_A_B.
Wrench rotateWrench(const Eigen::Matrix3d& R_A_B, const Wrench& w_B);

// Cone of frame C (U_C, acting on w_C) re-expressed for wrenches in frame A: U_A w_A <= 0 iff
// U_C w_C <= 0, where w_C = wrenchTransform(X_A_C^-1) w_A. Returns U_C * wrenchTransform(X_A_C^-1).
ContactWrenchConeMatrix transformCone(const ContactWrenchConeMatrix& U_C, const Eigen::Isometry3d& X_A_C);

}  // namespace stairlab
