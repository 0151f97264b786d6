// Seeded random QPs shaped like the three QPs of the controller (wrench distribution, MPC, IK)
// and plain random ones: shared by the QP solver's tests and its benchmark.
#pragma once

#include <random>

#include <Eigen/Dense>

#include "stabilizer/QpSolver.h"

namespace stairlab::qp_test_problems {

using Eigen::MatrixXd;
using Eigen::VectorXd;

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline MatrixXd gaussian(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> nd(0.0, 1.0);
  MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) m(i, j) = nd(rng);
  }
  return m;
}

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Wrench distribution in double support: w = [w_L; w_R], each [torque; force] in its sole frame
// about the sole center (n = 12).
// Costs: 1e4 |X_L w_L + X_R w_R - w_des|^2 (net wrench about the world origin),
//        1e2 (|w_L|^2_D + |w_R|^2_D), D = diag(1, 1, 1e-4, 1e-3, 1e-3, 1e-4),
//        1 ((1 - rho) fz_L - rho fz_R)^2 (pressure ratio).
// Constraints: 16 contact wrench cone rows per sole (Caron et al. 2015), fz >= 15 N per sole.
inline QpProblem wrenchProblem(std::mt19937& rng) {
  const double mu = 0.7, X = 0.112, Y = 0.065, fz_min = 15.0;
  MatrixXd cone(17, 6);
  int row = 0;
  cone.row(row++) << 0, 0, 0, 1, 0, -mu;
  cone.row(row++) << 0, 0, 0, -1, 0, -mu;
  cone.row(row++) << 0, 0, 0, 0, 1, -mu;
  cone.row(row++) << 0, 0, 0, 0, -1, -mu;
  cone.row(row++) << 1, 0, 0, 0, 0, -Y;
  cone.row(row++) << -1, 0, 0, 0, 0, -Y;
  cone.row(row++) << 0, 1, 0, 0, 0, -X;
  cone.row(row++) << 0, -1, 0, 0, 0, -X;
  for (double s1 : {-1.0, 1.0}) {
    for (double s2 : {-1.0, 1.0}) {
      // tau_z >= -mu (X + Y) fz + s1 (Y fx - mu tau_x) + s2 (X fy - mu tau_y)
      cone.row(row++) << -s1 * mu, -s2 * mu, -1, s1 * Y, s2 * X, -mu * (X + Y);
      // tau_z <= mu (X + Y) fz - s1 (Y fx + mu tau_x) - s2 (X fy + mu tau_y)
      cone.row(row++) << s1 * mu, s2 * mu, 1, s1 * Y, s2 * X, -mu * (X + Y);
    }
  }
  cone.row(row++) << 0, 0, 0, 0, 0, -1;  // -fz <= -fz_min
  QpProblem p;
  p.resize(12, 0, 34);
  MatrixXd Xnet(6, 12);
  for (int foot = 0; foot < 2; ++foot) {
    const double side = foot == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d pos(uniform(rng, -0.3, 0.3), side * 0.1 + uniform(rng, -0.03, 0.03),
                              uniform(rng, 0.0, 0.15));
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(uniform(rng, -0.4, 0.4), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(uniform(rng, -0.1, 0.1), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    Xnet.block(0, 6 * foot, 3, 3) = R;
    Xnet.block(0, 6 * foot + 3, 3, 3) = skew(pos) * R;
    Xnet.block(3, 6 * foot, 3, 3).setZero();
    Xnet.block(3, 6 * foot + 3, 3, 3) = R;
    p.A_in.block(17 * foot, 6 * foot, 17, 6) = cone;
    p.b_in.segment(17 * foot, 17).setZero();
    p.b_in(17 * foot + 16) = -fz_min;
  }
  const double mass_kg = 39.0;
  const Eigen::Vector3d com(uniform(rng, -0.3, 0.3), uniform(rng, -0.15, 0.15), 0.8);
  const Eigen::Vector3d f_des(uniform(rng, -60, 60), uniform(rng, -60, 60),
                              mass_kg * 9.81 + uniform(rng, -100, 100));
  VectorXd w_des(6);
  w_des << com.cross(f_des) + Eigen::Vector3d(uniform(rng, -5, 5), uniform(rng, -5, 5),
                                              uniform(rng, -5, 5)),
      f_des;
  Eigen::Matrix<double, 6, 1> D;
  D << 1, 1, 1e-4, 1e-3, 1e-3, 1e-4;
  const double rho = uniform(rng, 0.0, 1.0);
  VectorXd pressure = VectorXd::Zero(12);
  pressure(5) = 1.0 - rho;
  pressure(11) = -rho;
  p.H = 2.0 * (1e4 * Xnet.transpose() * Xnet + pressure * pressure.transpose());
  p.H.diagonal().head(6) += 2.0 * 1e2 * D;
  p.H.diagonal().tail(6) += 2.0 * 1e2 * D;
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  p.g = -2.0 * 1e4 * Xnet.transpose() * w_des;
  return p;
}

// MPC over 16 steps of T = 0.1 s, jerk inputs for x and y (n = 32), LIPM ZMP z = c - h/g c''.
// Costs: 1 |z - z_ref|^2 + 1e-2 |c' - v_ref|^2 + 1e-3 |jerk|^2 per axis.
// Constraints: 4 terminal equalities (DCM x, y; acceleration x, y); ZMP lower/upper bounds per
// step and axis (64), acceleration bounds on x (32), 4 coupled x/y ZMP rows (total 100).
// Bounds are planted around a random feasible trajectory, some with zero margin.
inline QpProblem mpcProblem(std::mt19937& rng) {
  constexpr int kSteps = 16;
  const double T = 0.1, h = 0.8, omega = std::sqrt(9.81 / h);
  Eigen::Matrix3d A;
  A << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  const Eigen::Vector3d B(T * T * T / 6, T * T / 2, T);
  // state_k = A^k s0 + sum_j A^(k-1-j) B u_j, k = 1..N; rows per step: pos, vel, acc.
  std::vector<MatrixXd> S(kSteps, MatrixXd::Zero(3, kSteps));
  std::vector<Eigen::Matrix3d> Ak(kSteps + 1);
  Ak[0].setIdentity();
  for (int k = 1; k <= kSteps; ++k) Ak[k] = A * Ak[k - 1];
  for (int k = 1; k <= kSteps; ++k) {
    for (int j = 0; j < k; ++j) S[k - 1].col(j) = Ak[k - 1 - j] * B;
  }
  const Eigen::RowVector3d zmp_row(1, 0, -h / 9.81);
  MatrixXd Pz(kSteps, kSteps), Pv(kSteps, kSteps), Pa(kSteps, kSteps);
  for (int k = 0; k < kSteps; ++k) {
    Pz.row(k) = zmp_row * S[k];
    Pv.row(k) = S[k].row(1);
    Pa.row(k) = S[k].row(2);
  }
  QpProblem p;
  p.resize(2 * kSteps, 4, 100);
  VectorXd u_feasible = 3.0 * gaussian(rng, 2 * kSteps, 1);
  int row = 0;
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3d s0(uniform(rng, -0.05, 0.05), uniform(rng, -0.2, 0.2), uniform(rng, -1, 1));
    const int off = axis * kSteps;
    const auto u = u_feasible.segment(off, kSteps);
    VectorXd z0(kSteps), v0(kSteps), a0(kSteps);
    for (int k = 0; k < kSteps; ++k) {
      z0(k) = zmp_row * Ak[k + 1] * s0;
      v0(k) = Ak[k + 1].row(1) * s0;
      a0(k) = Ak[k + 1].row(2) * s0;
    }
    VectorXd z_ref(kSteps);
    const double step = uniform(rng, -0.2, 0.2);
    for (int k = 0; k < kSteps; ++k) z_ref(k) = (k < kSteps / 2 ? 0.0 : step) + uniform(rng, -0.02, 0.02);
    const double v_ref = uniform(rng, -0.3, 0.3);
    p.H.block(off, off, kSteps, kSteps) =
        2.0 * (Pz.transpose() * Pz + 1e-2 * Pv.transpose() * Pv + 1e-3 * MatrixXd::Identity(kSteps, kSteps));
    p.g.segment(off, kSteps) = 2.0 * (Pz.transpose() * (z0 - z_ref) +
                                      1e-2 * Pv.transpose() * (v0 - VectorXd::Constant(kSteps, v_ref)));
    const VectorXd z_f = Pz * u + z0;
    const VectorXd a_f = Pa * u + a0;
    auto margin = [&]() { return uniform(rng, 0, 1) < 0.1 ? 0.0 : uniform(rng, 0.0, 0.08); };
    for (int k = 0; k < kSteps; ++k) {
      p.A_in.row(row).segment(off, kSteps) = Pz.row(k);
      p.b_in(row++) = z_f(k) - z0(k) + margin();
      p.A_in.row(row).segment(off, kSteps) = -Pz.row(k);
      p.b_in(row++) = -(z_f(k) - z0(k)) + margin();
    }
    if (axis == 0) {
      for (int k = 0; k < kSteps; ++k) {
        p.A_in.row(row).segment(off, kSteps) = Pa.row(k);
        p.b_in(row++) = a_f(k) - a0(k) + 10 * margin();
        p.A_in.row(row).segment(off, kSteps) = -Pa.row(k);
        p.b_in(row++) = -(a_f(k) - a0(k)) + 10 * margin();
      }
    }
    const Eigen::RowVectorXd dcm_row = S[kSteps - 1].row(0) + S[kSteps - 1].row(1) / omega;
    p.A_eq.row(2 * axis).segment(off, kSteps) = dcm_row;
    p.A_eq.row(2 * axis + 1).segment(off, kSteps) = S[kSteps - 1].row(2);
  }
  for (int c = 0; c < 4; ++c) {
    const int k = static_cast<int>(uniform(rng, 0, kSteps - 1e-9));
    const double sx = c % 2 == 0 ? 1.0 : -1.0, sy = c < 2 ? 1.0 : -1.0;
    p.A_in.row(row).segment(0, kSteps) = sx * Pz.row(k);
    p.A_in.row(row).segment(kSteps, kSteps) = sy * Pz.row(k);
    p.b_in(row) = p.A_in.row(row).dot(u_feasible) + uniform(rng, 0.0, 0.05);
    ++row;
  }
  p.b_eq = p.A_eq * u_feasible;
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  return p;
}

// Whole-body IK at the acceleration level, n = 36 (6 floating-base + 30 joints).
// Costs: 1e4 |J_c qdd - r_c|^2 (both feet, 12 rows; skipped if they are equalities), 1e3 CoM (3),
// 500 swing foot (6), 100 chest (3), 10 pelvis (3), 10 posture (30 joints), 1e-6 |qdd|^2.
// Constraints: optionally 6 contact equalities J_c qdd = J_c q_f; box bounds on the 30 joint
// accelerations as 60 inequality rows, some of zero width.
inline QpProblem ikProblem(std::mt19937& rng, bool contact_equalities) {
  constexpr int n = 36, joints = 30;
  QpProblem p;
  p.resize(n, contact_equalities ? 6 : 0, 2 * joints);
  VectorXd lo(joints), hi(joints);
  for (int j = 0; j < joints; ++j) {
    lo(j) = -uniform(rng, 0.0, 2.0);
    hi(j) = uniform(rng, 0.0, 2.0);
    if (uniform(rng, 0, 1) < 0.05) lo(j) = hi(j) = uniform(rng, -1.0, 1.0);
  }
  auto addTask = [&](double weight, const MatrixXd& J, const VectorXd& r) {
    p.H += 2.0 * weight * J.transpose() * J;
    p.g -= 2.0 * weight * J.transpose() * r;
  };
  const MatrixXd Jc = gaussian(rng, 12, n);
  if (contact_equalities) {
    VectorXd q_f = gaussian(rng, n, 1);
    for (int j = 0; j < joints; ++j) q_f(6 + j) = lo(j) + uniform(rng, 0, 1) * (hi(j) - lo(j));
    p.A_eq = Jc.topRows(6);
    p.b_eq = p.A_eq * q_f;
    addTask(1e4, Jc.bottomRows(6), 5.0 * gaussian(rng, 6, 1));
  } else {
    addTask(1e4, Jc, 5.0 * gaussian(rng, 12, 1));
  }
  addTask(1e3, gaussian(rng, 3, n), 5.0 * gaussian(rng, 3, 1));
  addTask(500, gaussian(rng, 6, n), 5.0 * gaussian(rng, 6, 1));
  addTask(100, gaussian(rng, 3, n), gaussian(rng, 3, 1));
  addTask(10, gaussian(rng, 3, n), gaussian(rng, 3, 1));
  addTask(10, MatrixXd::Identity(n, n).bottomRows(joints), 3.0 * gaussian(rng, joints, 1));
  p.H.diagonal().array() += 2e-6;
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  for (int j = 0; j < joints; ++j) {
    p.A_in(2 * j, 6 + j) = 1.0;
    p.b_in(2 * j) = hi(j);
    p.A_in(2 * j + 1, 6 + j) = -1.0;
    p.b_in(2 * j + 1) = -lo(j);
  }
  return p;
}

// Strictly convex random QP with planted feasible point (or none, when `feasible` is false).
inline QpProblem randomProblem(std::mt19937& rng, int n, int m_eq, int m_in) {
  QpProblem p;
  p.resize(n, m_eq, m_in);
  const MatrixXd M = gaussian(rng, n, n);
  p.H = M.transpose() * M + 0.1 * MatrixXd::Identity(n, n);
  p.g = 3.0 * gaussian(rng, n, 1);
  const VectorXd x_f = gaussian(rng, n, 1);
  if (m_eq > 0) {
    p.A_eq = gaussian(rng, m_eq, n);
    p.b_eq = p.A_eq * x_f;
  }
  if (m_in > 0) {
    p.A_in = gaussian(rng, m_in, n);
    p.b_in = p.A_in * x_f;
    for (int i = 0; i < m_in; ++i) p.b_in(i) += uniform(rng, 0.0, 1.0);
  }
  return p;
}

}  // namespace stairlab::qp_test_problems
