// QpSolver::solve() timings on the two shapes that run every control cycle: the double-support
// wrench distribution (n = 12, 34 inequalities) and an MPC-size problem (n = 32, 4 equalities,
// 100 inequalities). Problems are drawn once from a seeded RNG and cycled through.
#include "stabilizer/QpSolver.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace stairlab {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// Wrench distribution, w = [w_L; w_R] ([torque; force] per sole, sole frame).
// Costs: 1e4 |net wrench - desired|^2, 1e2 |w|^2_D with D = diag(1, 1, 1e-4, 1e-3, 1e-3, 1e-4),
//        1 ((1 - rho) fz_L - rho fz_R)^2.
// Constraints: 16 contact wrench cone rows and fz >= 15 N per sole.
QpProblem wrenchProblem(std::mt19937& rng) {
  const double mu = 0.7, X = 0.112, Y = 0.065;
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
      cone.row(row++) << -s1 * mu, -s2 * mu, -1, s1 * Y, s2 * X, -mu * (X + Y);
      cone.row(row++) << s1 * mu, s2 * mu, 1, s1 * Y, s2 * X, -mu * (X + Y);
    }
  }
  cone.row(row++) << 0, 0, 0, 0, 0, -1;
  QpProblem p;
  p.resize(12, 0, 34);
  MatrixXd net = MatrixXd::Zero(6, 12);
  for (int foot = 0; foot < 2; ++foot) {
    const Eigen::Vector3d pos(uniform(rng, -0.3, 0.3), (foot == 0 ? 0.1 : -0.1), uniform(rng, 0.0, 0.15));
    Eigen::Matrix3d skew;
    skew << 0, -pos.z(), pos.y(), pos.z(), 0, -pos.x(), -pos.y(), pos.x(), 0;
    net.block(0, 6 * foot, 3, 3).setIdentity();
    net.block(0, 6 * foot + 3, 3, 3) = skew;
    net.block(3, 6 * foot + 3, 3, 3).setIdentity();
    p.A_in.block(17 * foot, 6 * foot, 17, 6) = cone;
    p.b_in(17 * foot + 16) = -15.0;
  }
  const Eigen::Vector3d com(uniform(rng, -0.3, 0.3), uniform(rng, -0.15, 0.15), 0.8);
  const Eigen::Vector3d force(uniform(rng, -60, 60), uniform(rng, -60, 60), 39.0 * 9.81);
  VectorXd w_des(6);
  w_des << com.cross(force), force;
  Eigen::Matrix<double, 6, 1> D;
  D << 1, 1, 1e-4, 1e-3, 1e-3, 1e-4;
  const double rho = uniform(rng, 0.0, 1.0);
  VectorXd pressure = VectorXd::Zero(12);
  pressure(5) = 1.0 - rho;
  pressure(11) = -rho;
  p.H = 2.0 * (1e4 * net.transpose() * net + pressure * pressure.transpose());
  p.H.diagonal().head(6) += 2e2 * D;
  p.H.diagonal().tail(6) += 2e2 * D;
  p.g = -2e4 * net.transpose() * w_des;
  return p;
}

// MPC over 16 steps of T = 0.1 s, jerk inputs for x and y (n = 32), LIPM ZMP z = c - h/g c''.
// Costs: 1 |z - z_ref|^2 + 1e-2 |c' - v_ref|^2 + 1e-3 |jerk|^2 per axis.
// Constraints: 4 terminal equalities (DCM and acceleration, x and y); ZMP bounds per step and
// axis (64) and acceleration bounds on x (32) planted around a random feasible trajectory; 4
// coupled x/y ZMP rows.
QpProblem mpcProblem(std::mt19937& rng) {
  constexpr int kSteps = 16;
  const double T = 0.1, h = 0.8, omega = std::sqrt(9.81 / h);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::Matrix3d A;
  A << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  const Eigen::Vector3d B(T * T * T / 6, T * T / 2, T);
  std::vector<Eigen::Matrix3d> Ak(kSteps + 1);
  Ak[0].setIdentity();
  for (int k = 1; k <= kSteps; ++k) Ak[k] = A * Ak[k - 1];
  // Rows of state k+1 (pos, vel, acc) as functions of the jerks of one axis.
  std::vector<MatrixXd> S(kSteps, MatrixXd::Zero(3, kSteps));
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
  VectorXd u_f(2 * kSteps);
  for (int i = 0; i < 2 * kSteps; ++i) u_f(i) = 3.0 * nd(rng);
  int row = 0;
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3d s0(uniform(rng, -0.05, 0.05), uniform(rng, -0.2, 0.2), uniform(rng, -1, 1));
    const int off = axis * kSteps;
    VectorXd z0(kSteps), v0(kSteps);
    for (int k = 0; k < kSteps; ++k) {
      z0(k) = zmp_row * Ak[k + 1] * s0;
      v0(k) = Ak[k + 1].row(1) * s0;
    }
    const double step = uniform(rng, -0.2, 0.2);
    VectorXd z_ref(kSteps);
    for (int k = 0; k < kSteps; ++k) z_ref(k) = (k < kSteps / 2 ? 0.0 : step);
    const double v_ref = uniform(rng, -0.3, 0.3);
    p.H.block(off, off, kSteps, kSteps) =
        2.0 * (Pz.transpose() * Pz + 1e-2 * Pv.transpose() * Pv + 1e-3 * MatrixXd::Identity(kSteps, kSteps));
    p.g.segment(off, kSteps) = 2.0 * (Pz.transpose() * (z0 - z_ref) +
                                      1e-2 * Pv.transpose() * (v0 - VectorXd::Constant(kSteps, v_ref)));
    const VectorXd z_f = Pz * u_f.segment(off, kSteps);
    const VectorXd a_f = Pa * u_f.segment(off, kSteps);
    for (int k = 0; k < kSteps; ++k) {
      p.A_in.row(row).segment(off, kSteps) = Pz.row(k);
      p.b_in(row++) = z_f(k) + uniform(rng, 0.0, 0.08);
      p.A_in.row(row).segment(off, kSteps) = -Pz.row(k);
      p.b_in(row++) = -z_f(k) + uniform(rng, 0.0, 0.08);
    }
    if (axis == 0) {
      for (int k = 0; k < kSteps; ++k) {
        p.A_in.row(row).segment(off, kSteps) = Pa.row(k);
        p.b_in(row++) = a_f(k) + uniform(rng, 0.0, 0.8);
        p.A_in.row(row).segment(off, kSteps) = -Pa.row(k);
        p.b_in(row++) = -a_f(k) + uniform(rng, 0.0, 0.8);
      }
    }
    p.A_eq.row(2 * axis).segment(off, kSteps) = S[kSteps - 1].row(0) + S[kSteps - 1].row(1) / omega;
    p.A_eq.row(2 * axis + 1).segment(off, kSteps) = S[kSteps - 1].row(2);
  }
  for (int c = 0; c < 4; ++c) {
    const int k = 4 * c + 2;
    p.A_in.row(row).segment(0, kSteps) = (c % 2 == 0 ? 1.0 : -1.0) * Pz.row(k);
    p.A_in.row(row).segment(kSteps, kSteps) = (c < 2 ? 1.0 : -1.0) * Pz.row(k);
    p.b_in(row) = p.A_in.row(row).dot(u_f) + uniform(rng, 0.0, 0.05);
    ++row;
  }
  p.b_eq = p.A_eq * u_f;
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  return p;
}

void runSolves(benchmark::State& state, const std::vector<QpProblem>& problems, int n, int m_eq,
               int m_in) {
  QpSolver solver;
  solver.reserve(n, m_eq, m_in);
  QpSolution solution;
  solver.solve(problems[0], solution);  // warm-up: sizes the solution vectors
  std::size_t i = 0;
  int iterations = 0;
  for (auto _ : state) {
    const QpStatus status = solver.solve(problems[i], solution);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(solution.x.data());
    iterations += solution.iterations;
    i = (i + 1) % problems.size();
  }
  state.counters["active_set_changes"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

void BM_WrenchDistribution(benchmark::State& state) {
  std::mt19937 rng(1);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 64; ++i) problems.push_back(wrenchProblem(rng));
  runSolves(state, problems, 12, 0, 34);
}
BENCHMARK(BM_WrenchDistribution)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_MpcSize(benchmark::State& state) {
  std::mt19937 rng(2);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 64; ++i) problems.push_back(mpcProblem(rng));
  runSolves(state, problems, 32, 4, 100);
}
BENCHMARK(BM_MpcSize)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace stairlab
