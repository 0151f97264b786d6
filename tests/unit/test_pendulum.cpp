#include "stabilizer/Pendulum.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>

namespace stairlab {
namespace {

constexpr double kHeight_m = 0.78;

PendulumState randomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-0.3, 0.3);
  std::uniform_real_distribution<double> vel(-0.5, 0.5);
  PendulumState s;
  s.com_W = Eigen::Vector3d(pos(rng), pos(rng), kHeight_m + 0.1 * pos(rng));
  s.comd_W = Eigen::Vector3d(vel(rng), vel(rng), 0.2 * vel(rng));
  s.comdd_W = Eigen::Vector3d(vel(rng), vel(rng), vel(rng));
  return s;
}

// State x = (c, ċ) in R^6 with a given acceleration field; classical RK4.
using Vector6 = Eigen::Matrix<double, 6, 1>;
Vector6 rk4(const std::function<Vector6(const Vector6&)>& f, Vector6 x, double T, int steps) {
  const double h = T / steps;
  for (int i = 0; i < steps; ++i) {
    const Vector6 k1 = f(x);
    const Vector6 k2 = f(x + 0.5 * h * k1);
    const Vector6 k3 = f(x + 0.5 * h * k2);
    const Vector6 k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

TEST(Pendulum, OmegaIsSqrtGravityOverHeight) {
  EXPECT_DOUBLE_EQ(lipmOmega(kHeight_m), std::sqrt(9.81 / 0.78));
  EXPECT_DOUBLE_EQ(lipmOmega(1.0, 4.0), 2.0);
}

TEST(Pendulum, OmegaRejectsNonPositiveHeight) {
  try {
    lipmOmega(-0.5);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "lipmOmega: com_height_m = -0.500000");
  }
  EXPECT_THROW(lipmOmega(0.0), std::invalid_argument);
}

// Eq. (lipm): the closed form under a constant ZMP matches RK4 integration of c̈ = ω²(c − z)
// horizontally, c̈_z = const vertically.
TEST(Pendulum, ConstantZmpClosedFormMatchesRk4) {
  // RK4 with h = 1e-4 s: global error ~ T (ωh)^4 |c| ≈ 1e-14 m here; round-off over 4000 steps
  // ~ 4000 * 1e-16 * 1 m. 1e-10 m leaves margin over both and is far below any modeling effect.
  constexpr double kTol = 1e-10;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-0.2, 0.2);
  const double omega = lipmOmega(kHeight_m);
  for (int trial = 0; trial < 20; ++trial) {
    const PendulumState s0 = randomState(rng);
    const Eigen::Vector3d zmp_W(pos(rng), pos(rng), 0.0);
    const double T = 0.4;
    const double zdd = s0.comdd_W.z();
    auto field = [&](const Vector6& x) {
      Vector6 dx;
      dx.head<3>() = x.tail<3>();
      dx(3) = omega * omega * (x(0) - zmp_W.x());
      dx(4) = omega * omega * (x(1) - zmp_W.y());
      dx(5) = zdd;
      return dx;
    };
    Vector6 x0;
    x0 << s0.com_W, s0.comd_W;
    const Vector6 x = rk4(field, x0, T, 4000);
    const PendulumState s = integrateConstantZmp(s0, zmp_W, omega, T);
    EXPECT_LT((s.com_W - x.head<3>()).cwiseAbs().maxCoeff(), kTol);
    EXPECT_LT((s.comd_W - x.tail<3>()).cwiseAbs().maxCoeff(), kTol);
    EXPECT_LT((s.comdd_W - field(x).tail<3>()).cwiseAbs().maxCoeff(), kTol);
  }
}

TEST(Pendulum, ConstantZmpZeroDurationKeepsPositionAndVelocity) {
  std::mt19937 rng(3);
  const PendulumState s0 = randomState(rng);
  const PendulumState s = integrateConstantZmp(s0, Eigen::Vector3d(0.05, -0.02, 0.0), 3.0, 0.0);
  EXPECT_EQ(s.com_W, s0.com_W);
  EXPECT_EQ(s.comd_W, s0.comd_W);
}

// Eq. (decoupled-1): ξ̇ = ω (ξ − z), checked by central differences along the closed form, and
// its solution ξ(t) = z + e^{ωt} (ξ0 − z); eq. (decoupled-2): ċ = ω (ξ − c).
TEST(Pendulum, DcmDivergesFromZmpAtRateOmega) {
  // Central difference with h = 1e-5 s: truncation h² |ξ'''| / 6 ~ 1e-10 * ω³ ~ 5e-9 m/s, plus
  // round-off eps / h ~ 1e-11. 1e-7 m/s covers both.
  constexpr double kFdTol = 1e-7;
  // Closed forms evaluated two ways: a few ulps of the ~1 m magnitudes.
  constexpr double kExactTol = 1e-12;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-0.2, 0.2);
  const double omega = lipmOmega(kHeight_m);
  const double h = 1e-5;
  for (int trial = 0; trial < 20; ++trial) {
    const PendulumState s0 = randomState(rng);
    const Eigen::Vector3d zmp_W(pos(rng), pos(rng), 0.0);
    const double t = 0.3;
    const PendulumState s = integrateConstantZmp(s0, zmp_W, omega, t);
    const Eigen::Vector3d xi = dcm(s, omega);
    const Eigen::Vector2d xid_fd = (dcm(integrateConstantZmp(s0, zmp_W, omega, t + h), omega) -
                                    dcm(integrateConstantZmp(s0, zmp_W, omega, t - h), omega))
                                       .head<2>() /
                                   (2.0 * h);
    EXPECT_LT((xid_fd - omega * (xi - zmp_W).head<2>()).cwiseAbs().maxCoeff(), kFdTol);
    const Eigen::Vector2d xi_exact =
        zmp_W.head<2>() + std::exp(omega * t) * (dcm(s0, omega) - zmp_W).head<2>();
    EXPECT_LT((xi.head<2>() - xi_exact).cwiseAbs().maxCoeff(), kExactTol);
    EXPECT_LT((s.comd_W - omega * (xi - s.com_W)).cwiseAbs().maxCoeff(), kExactTol);
  }
}

TEST(Pendulum, LipmZmpIsTheZmpThatDrivesTheState) {
  constexpr double kTol = 1e-12;  // round-off on ~1 m magnitudes
  std::mt19937 rng(5);
  const double omega = lipmOmega(kHeight_m);
  const double surface_z = 0.185;
  PendulumState s0 = randomState(rng);
  s0.com_W.z() = surface_z + kHeight_m;  // the LIPM proper: CoM at constant height h
  s0.comd_W.z() = 0.0;
  s0.comdd_W.z() = 0.0;
  const Eigen::Vector3d zmp_W(0.04, -0.03, surface_z);
  const PendulumState s = integrateConstantZmp(s0, zmp_W, omega, 0.2);
  EXPECT_LT((lipmZmp(s, omega) - zmp_W).cwiseAbs().maxCoeff(), kTol);
}

// The MPC's open-loop integration: constant jerk. RK4 is exact on the cubic c(t) (the local error
// involves the fifth derivative, zero here), so only round-off separates the two.
TEST(Pendulum, ConstantJerkClosedFormMatchesRk4) {
  constexpr double kTol = 1e-12;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> jerk(-5.0, 5.0);
  for (int trial = 0; trial < 20; ++trial) {
    const PendulumState s0 = randomState(rng);
    const Eigen::Vector3d j(jerk(rng), jerk(rng), jerk(rng));
    const double T = 0.1;
    // RK4 on (c, ċ) with the time-dependent field c̈ = c̈0 + j t, evaluated at each stage time.
    double t_stage = 0.0;
    auto field = [&](const Vector6& x) {
      Vector6 dx;
      dx.head<3>() = x.tail<3>();
      dx.tail<3>() = s0.comdd_W + j * t_stage;
      return dx;
    };
    Vector6 x;
    x << s0.com_W, s0.comd_W;
    const int steps = 10;
    const double h = T / steps;
    for (int i = 0; i < steps; ++i) {
      const double t0 = i * h;
      t_stage = t0;
      const Vector6 k1 = field(x);
      t_stage = t0 + 0.5 * h;
      const Vector6 k2 = field(x + 0.5 * h * k1);
      const Vector6 k3 = field(x + 0.5 * h * k2);
      t_stage = t0 + h;
      const Vector6 k4 = field(x + h * k3);
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    const PendulumState s = integrateConstantJerk(s0, j, T);
    EXPECT_LT((s.com_W - x.head<3>()).cwiseAbs().maxCoeff(), kTol);
    EXPECT_LT((s.comd_W - x.tail<3>()).cwiseAbs().maxCoeff(), kTol);
    EXPECT_LT((s.comdd_W - (s0.comdd_W + j * T)).cwiseAbs().maxCoeff(), kTol);
  }
}

// Integrating 0.1 s at once equals 20 control periods of 5 ms (what the MPC playback does).
TEST(Pendulum, ConstantJerkComposesOverControlPeriods) {
  constexpr double kTol = 1e-12;  // round-off of 20 polynomial evaluations
  std::mt19937 rng(17);
  const PendulumState s0 = randomState(rng);
  const Eigen::Vector3d j(1.5, -2.0, 0.3);
  PendulumState s = s0;
  for (int i = 0; i < 20; ++i) {
    s = integrateConstantJerk(s, j, 0.005);
  }
  const PendulumState once = integrateConstantJerk(s0, j, 0.1);
  EXPECT_LT((s.com_W - once.com_W).cwiseAbs().maxCoeff(), kTol);
  EXPECT_LT((s.comd_W - once.comd_W).cwiseAbs().maxCoeff(), kTol);
  EXPECT_LT((s.comdd_W - once.comdd_W).cwiseAbs().maxCoeff(), kTol);
}

}  // namespace
}  // namespace stairlab
