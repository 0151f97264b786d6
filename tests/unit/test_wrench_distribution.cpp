#include "stabilizer/WrenchDistribution.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace stairlab {
namespace {

// HRP-4 sole half extents (controller-facts) and a mass close to HRP-4's.
constexpr double kX = 0.112;
constexpr double kY = 0.065;
constexpr double kMassKg = 39.0;
constexpr double kGravity = 9.81;
constexpr double kWeightN = kMassKg * kGravity;
// Solver optimality tolerance on pressures and CoPs: the QP's multipliers and residuals are
// resolved to ~1e-9 relative on a ~400 N problem; 1e-6 leaves three orders of magnitude.
constexpr double kSolveTolN = 1e-6;
constexpr double kSolveTolM = 1e-7;

using Vec12 = Eigen::Matrix<double, 12, 1>;

Eigen::Vector3d cross(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.cross(b); }

// The scene of a double support: sole centres in W, ankle frames in the sole frames, reference
// point of the net wrench.
struct Scene {
  Eigen::Isometry3d X_W_LC = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_W_RC = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_C_AL = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_C_AR = Eigen::Isometry3d::Identity();
  Eigen::Vector3d p_ref_W = Eigen::Vector3d::Zero();
};

// Flat feet 18 cm apart laterally, ankles offset inside the soles (back and towards the middle).
Scene flatScene() {
  Scene s;
  s.X_W_LC.translation() = Eigen::Vector3d(0.0, 0.09, 0.0);
  s.X_W_RC.translation() = Eigen::Vector3d(0.0, -0.09, 0.0);
  s.X_C_AL.translation() = Eigen::Vector3d(-0.015, -0.01, 0.0);
  s.X_C_AR.translation() = Eigen::Vector3d(-0.015, 0.01, 0.0);
  return s;
}

Eigen::Isometry3d yawTilt(double yaw, double tilt, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = p;
  return X;
}

// Feet at different heights (a stair step) and yawed/tilted, reference point between them.
Scene randomScene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s = flatScene();
  s.X_W_LC = yawTilt(0.2 * u(rng), 0.05 * u(rng), Eigen::Vector3d(0.12 * u(rng), 0.1 + 0.02 * u(rng), 0.0));
  s.X_W_RC = yawTilt(0.2 * u(rng), 0.05 * u(rng), Eigen::Vector3d(0.24 + 0.12 * u(rng), -0.1 + 0.02 * u(rng), 0.185));
  s.p_ref_W = 0.5 * (s.X_W_LC.translation() + s.X_W_RC.translation());
  return s;
}

// Net wrench of a weight-supporting pendulum: vertical force m g through the ZMP `zmp_W`,
// expressed about `p_ref_W` (eq. wrench-pi with c - z vertical).
Wrench verticalForceAt(const Eigen::Vector3d& zmp_W, const Eigen::Vector3d& p_ref_W, double force_n) {
  const Eigen::Vector3d f(0.0, 0.0, force_n);
  Wrench w;
  w << cross(zmp_W - p_ref_W, f), f;
  return w;
}

// Independent evaluation of the sole-frame wrench in the Z frame (world orientation, about p_ref):
// rotate both parts, then add the moment of the force about p_ref.
Wrench inZ(const Wrench& w_C, const Eigen::Isometry3d& X_W_C, const Eigen::Vector3d& p_ref_W) {
  const Eigen::Matrix3d R = X_W_C.linear();
  const Eigen::Vector3d f = R * w_C.tail<3>();
  Wrench w;
  w << R * w_C.head<3>() + cross(X_W_C.translation() - p_ref_W, f), f;
  return w;
}

// Sole-frame wrench moved to the ankle frame A (pose X_C_A in C).
Wrench inAnkle(const Wrench& w_C, const Eigen::Isometry3d& X_C_A) {
  const Eigen::Matrix3d R_AC = X_C_A.linear().transpose();
  const Eigen::Vector3d tau_at_A_C = w_C.head<3>() + cross(-X_C_A.translation(), w_C.tail<3>());
  Wrench w;
  w << R_AC * tau_at_A_C, R_AC * w_C.tail<3>();
  return w;
}

bool inCone(const Wrench& w, double mu, double slack) {
  const double tx = w(0), ty = w(1), tz = w(2), fx = w(3), fy = w(4), fz = w(5);
  const double tau_min = -mu * (kX + kY) * fz + std::abs(kY * fx - mu * tx) + std::abs(kX * fy - mu * ty);
  const double tau_max = mu * (kX + kY) * fz - std::abs(kY * fx + mu * tx) - std::abs(kX * fy + mu * ty);
  return std::abs(fx) <= mu * fz + slack && std::abs(fy) <= mu * fz + slack && std::abs(tx) <= kY * fz + slack &&
         std::abs(ty) <= kX * fz + slack && tau_min <= tz + slack && tz <= tau_max + slack;
}

bool feasible(const Wrench& w, const WrenchDistributionConfig& c, double slack) {
  return inCone(w, c.friction, slack) && w(5) >= c.min_pressure_n - slack;
}

Eigen::Matrix<double, 6, 1> ankleDiagonal(const WrenchDistributionConfig& c) {
  Eigen::Matrix<double, 6, 1> d;
  d << c.ankle_weight_torque_xy, c.ankle_weight_torque_xy, c.ankle_weight_torque_z, c.ankle_weight_force_xy,
      c.ankle_weight_force_xy, c.ankle_weight_force_z;
  return d;
}

// Costs (qp-cost-1)..(qp-cost-3) written from the paper, independently of the distributor.
double netCost(const Vec12& x, const Wrench& w_des_Z, const Scene& s, const WrenchDistributionConfig& c) {
  const Wrench r = inZ(x.head<6>(), s.X_W_LC, s.p_ref_W) + inZ(x.tail<6>(), s.X_W_RC, s.p_ref_W) - w_des_Z;
  return c.net_wrench_weight * r.squaredNorm();
}

double secondaryCost(const Vec12& x, double rho, const Scene& s, const WrenchDistributionConfig& c) {
  const Eigen::Matrix<double, 6, 1> d = ankleDiagonal(c);
  const Wrench a_L = inAnkle(x.head<6>(), s.X_C_AL);
  const Wrench a_R = inAnkle(x.tail<6>(), s.X_C_AR);
  const double ankle = a_L.dot(d.asDiagonal() * a_L) + a_R.dot(d.asDiagonal() * a_R);
  const double ratio = (1.0 - rho) * x(5) - rho * x(11);
  return c.ankle_torque_weight * ankle + c.pressure_ratio_weight * ratio * ratio;
}

double totalCost(const Vec12& x, const Wrench& w_des_Z, double rho, const Scene& s, const WrenchDistributionConfig& c) {
  return netCost(x, w_des_Z, s, c) + secondaryCost(x, rho, s, c);
}

Vec12 stacked(const WrenchDistributionResult& r) {
  Vec12 x;
  x << r.left.w_C, r.right.w_C;
  return x;
}

class WrenchDistributionTest : public ::testing::Test {
 protected:
  WrenchDistributionTest() : scene_(flatScene()), distributor_(config_, kX, kY, scene_.X_C_AL, scene_.X_C_AR) {}

  WrenchDistributionResult solveDouble(const Wrench& w_des_Z, double rho) {
    WrenchDistributionResult r;
    distributor_.distributeDoubleSupport(w_des_Z, scene_.p_ref_W, scene_.X_W_LC, scene_.X_W_RC, rho, r);
    return r;
  }

  WrenchDistributionConfig config_;
  Scene scene_;
  WrenchDistributor distributor_;
};

TEST(WrenchDistributionConfig, DefaultsAreThePapersValues) {
  const WrenchDistributionConfig c;
  EXPECT_EQ(c.net_wrench_weight, 10000.0);
  EXPECT_EQ(c.ankle_torque_weight, 100.0);
  EXPECT_EQ(c.pressure_ratio_weight, 1.0);
  EXPECT_EQ(c.min_pressure_n, 15.0);
  EXPECT_EQ(c.friction, 0.7);
  EXPECT_EQ(c.ankle_weight_torque_xy, 1.0);
  // Paper: "a small value epsilon for all other components".
  EXPECT_LT(c.ankle_weight_torque_z, 0.01);
  EXPECT_LT(c.ankle_weight_force_xy, 0.01);
  EXPECT_LT(c.ankle_weight_force_z, 0.01);
  WrenchDistributionConfig m;
  std::vector<std::string> keys;
  visitFields(m, [&](const char* key, double& value, const FieldInfo&) {
    keys.emplace_back(key);
    value = -1.0;
  });
  EXPECT_EQ(keys.size(), 9u);
  EXPECT_EQ(m.net_wrench_weight, -1.0);
  EXPECT_EQ(m.ankle_weight_force_z, -1.0);
  EXPECT_EQ(std::count(keys.begin(), keys.end(), "min_pressure_n"), 1);
}

// Claim (qp-cost-1, weight 1e4): with the ZMP between the feet the distribution realises the
// desired wrench. The residual r is not zero: at an interior optimum stationarity gives
// 2 w_net J' r = -grad(secondary costs), so |r| <= |grad secondary| / (2 w_net sigma_min(J)),
// the tolerance tied to the weights. J is rebuilt here column by column from `inZ`.
TEST_F(WrenchDistributionTest, DoubleSupportSumsToDesiredWrench) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d zmp(0.05 * u(rng), 0.06 * u(rng), 0.0);
    const double rho = 0.5 + 0.3 * u(rng);
    const Wrench w_des = verticalForceAt(zmp, scene_.p_ref_W, kWeightN);
    const WrenchDistributionResult r = solveDouble(w_des, rho);
    ASSERT_EQ(r.status, WrenchDistributionStatus::kSolved);
    const Vec12 x = stacked(r);

    Eigen::Matrix<double, 6, 12> J;
    Vec12 grad;
    const double h = 1e-3;  // secondary costs are quadratic: central differences are exact
    for (int k = 0; k < 12; ++k) {
      Vec12 e = Vec12::Zero();
      e(k) = 1.0;
      J.col(k) = k < 6 ? inZ(e.head<6>(), scene_.X_W_LC, scene_.p_ref_W) : inZ(e.tail<6>(), scene_.X_W_RC, scene_.p_ref_W);
      grad(k) = (secondaryCost(x + h * e, rho, scene_, config_) - secondaryCost(x - h * e, rho, scene_, config_)) / (2 * h);
    }
    // Dynamic sizes: fixed-size decompositions trip GCC 12 -Wmaybe-uninitialized false positives.
    const Eigen::MatrixXd JJt = J * J.transpose();
    const Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::NoQRPreconditioner> svd(JJt, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double sigma_min = std::sqrt(svd.singularValues().minCoeff());
    const double bound = grad.norm() / (2.0 * config_.net_wrench_weight * sigma_min);
    const Wrench residual = r.net_Z - w_des;
    EXPECT_LE(residual.norm(), 1.01 * bound + kSolveTolN) << "trial " << trial;
    // Stationarity itself: the residual is the least-squares solution of 2 w_net J' r = -grad.
    const Wrench predicted = svd.solve(Eigen::VectorXd(-J * grad / (2.0 * config_.net_wrench_weight)));
    EXPECT_LT((residual - predicted).norm(), 1e-6 + 1e-3 * bound);
    // Independent net wrench from the foot targets agrees with the reported one.
    EXPECT_LT((J * x - r.net_Z).norm(), 1e-9);
    // Secondary costs are small here, so the ZMP of the distribution is the desired one.
    EXPECT_LT((r.zmp_W - zmp).head<2>().norm(), 1e-3);
  }
}

// A random contact-stable wrench of a sole with f_z >= p_min: forces inside the friction pyramid
// applied at random points of the sole, plus p_min at the centre.
Wrench randomFeasibleWrench(std::mt19937& rng, const WrenchDistributionConfig& c) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Wrench w = Wrench::Zero();
  w(5) = c.min_pressure_n;
  for (int k = 0; k < 4; ++k) {
    const double fz = 200.0 * std::abs(u(rng));
    const Eigen::Vector3d f(c.friction * fz * u(rng), c.friction * fz * u(rng), fz);
    const Eigen::Vector3d p(kX * u(rng), kY * u(rng), 0.0);
    w.head<3>() += cross(p, f);
    w.tail<3>() += f;
  }
  return w;
}

// Claim: the QP solution minimises the paper's cost over the feasible set. Points on segments
// from the optimum to random feasible points (feasible by convexity), from 1e-6 to the whole
// segment, never do better: this covers every feasible direction, including along active faces.
TEST_F(WrenchDistributionTest, DoubleSupportIsOptimalAmongFeasiblePoints) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    scene_ = randomScene(rng);
    WrenchDistributor d(config_, kX, kY, scene_.X_C_AL, scene_.X_C_AR);
    Wrench w_des;
    w_des << 40 * u(rng), 40 * u(rng), 10 * u(rng), 100 * u(rng), 100 * u(rng), kWeightN * (1.0 + 0.5 * u(rng));
    if (trial % 4 == 0) w_des(0) += 300.0;  // unrealisable roll moment: saturated optimum
    const double rho = 0.5 + 0.5 * u(rng);
    WrenchDistributionResult r;
    ASSERT_EQ(d.distributeDoubleSupport(w_des, scene_.p_ref_W, scene_.X_W_LC, scene_.X_W_RC, rho, r),
              WrenchDistributionStatus::kSolved);
    const Vec12 x = stacked(r);
    ASSERT_TRUE(feasible(x.head<6>(), config_, 1e-6) && feasible(x.tail<6>(), config_, 1e-6));
    const double best = totalCost(x, w_des, rho, scene_, config_);
    for (int k = 0; k < 2000; ++k) {
      Vec12 z;
      z << randomFeasibleWrench(rng, config_), randomFeasibleWrench(rng, config_);
      const double t = std::pow(10.0, -6.0 * std::abs(u(rng)));
      const Vec12 y = x + t * (z - x);
      // Relative 1e-9 of the cost: rounding of the ~1e4-weighted sum, plus the solver's
      // feasibility tolerance times the cost gradient (~1e-9 m-scale moves of a 1e6 cost).
      EXPECT_GE(totalCost(y, w_des, rho, scene_, config_), best - 1e-9 * (1.0 + best)) << "trial " << trial;
    }
  }
}

// Claim (qp-cons-2): each foot keeps at least p_min = 15 N, even when the whole weight could go
// to one foot (ZMP on the right sole centre, rho = 0 asking for an unloaded left foot).
TEST_F(WrenchDistributionTest, MinimumPressureHonoured) {
  const Wrench w_des = verticalForceAt(scene_.X_W_RC.translation(), scene_.p_ref_W, kWeightN);
  const WrenchDistributionResult r = solveDouble(w_des, 0.0);
  ASSERT_EQ(r.status, WrenchDistributionStatus::kSolved);
  EXPECT_NEAR(r.left.pressure_n, config_.min_pressure_n, kSolveTolN);
  EXPECT_GE(r.right.pressure_n, config_.min_pressure_n);
  // Even a ZMP beyond the right foot cannot unload the left one below p_min.
  const Wrench beyond = verticalForceAt(Eigen::Vector3d(0.0, -0.2, 0.0), scene_.p_ref_W, kWeightN);
  const WrenchDistributionResult s = solveDouble(beyond, 0.5);
  ASSERT_EQ(s.status, WrenchDistributionStatus::kSolved);
  EXPECT_GE(s.left.pressure_n, config_.min_pressure_n - kSolveTolN);
  EXPECT_GE(s.right.pressure_n, config_.min_pressure_n - kSolveTolN);
}

// Claim (qp-cost-3): rho is the left foot's share, (1 - rho) f_Lz = rho f_Rz. Ramping rho from 0
// to 1 with the ZMP moving along with it (as the walking pattern does) moves the load from the
// right foot (left at p_min) to the left foot (right at p_min), monotonically; with the ZMP held
// in the middle, rho alone still shifts load towards the left foot.
TEST_F(WrenchDistributionTest, PressureRatioRampMovesLoadBetweenFeet) {
  const Eigen::Vector3d p_L = scene_.X_W_LC.translation();
  const Eigen::Vector3d p_R = scene_.X_W_RC.translation();
  double previous_left = -1.0;
  double previous_left_fixed = -1.0;
  for (int i = 0; i <= 10; ++i) {
    const double rho = 0.1 * i;
    const WrenchDistributionResult r = solveDouble(verticalForceAt(rho * p_L + (1 - rho) * p_R, scene_.p_ref_W, kWeightN), rho);
    ASSERT_EQ(r.status, WrenchDistributionStatus::kSolved);
    EXPECT_GT(r.left.pressure_n, previous_left) << "rho " << rho;
    previous_left = r.left.pressure_n;
    if (i == 0) {
      EXPECT_NEAR(r.left.pressure_n, config_.min_pressure_n, kSolveTolN);
    }
    if (i == 10) {
      EXPECT_NEAR(r.right.pressure_n, config_.min_pressure_n, kSolveTolN);
    }
    if (i == 5) {
      EXPECT_NEAR(r.left.pressure_n, r.right.pressure_n, 1e-3);  // mirrored scene
    }

    const WrenchDistributionResult m = solveDouble(verticalForceAt(0.5 * (p_L + p_R), scene_.p_ref_W, kWeightN), rho);
    ASSERT_EQ(m.status, WrenchDistributionStatus::kSolved);
    EXPECT_GT(m.left.pressure_n, previous_left_fixed) << "rho " << rho;
    previous_left_fixed = m.left.pressure_n;
  }
}

// Claim: in single support the QP is a saturation, the closest wrench (Euclidean norm in Z) of
// the cone with f_z >= p_min. Checked by the projection's variational inequality
// <T x* - w_des, T (y - x*)> >= 0 on random feasible y, and by x* = T^-1 w_des when feasible.
TEST_F(WrenchDistributionTest, SingleSupportReturnsClosestFeasibleWrench) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int saturated = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Isometry3d X_W_C = yawTilt(0.3 * u(rng), 0.1 * u(rng), Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 0.3 * u(rng)));
    const Eigen::Vector3d p_ref = X_W_C.translation() + Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.0);
    Wrench w_des;
    w_des << 30 * u(rng), 30 * u(rng), 10 * u(rng), 150 * u(rng), 150 * u(rng), kWeightN * (1.0 + 0.8 * u(rng));
    const Foot foot = trial % 2 ? Foot::kLeft : Foot::kRight;
    WrenchDistributionResult r;
    ASSERT_EQ(distributor_.distributeSingleSupport(foot, w_des, p_ref, X_W_C, r), WrenchDistributionStatus::kSolved);
    const FootWrenchTarget& t = foot == Foot::kLeft ? r.left : r.right;
    const FootWrenchTarget& other = foot == Foot::kLeft ? r.right : r.left;
    EXPECT_EQ(other.pressure_n, 0.0);
    ASSERT_TRUE(feasible(t.w_C, config_, 1e-6));
    const Wrench residual = inZ(t.w_C, X_W_C, p_ref) - w_des;
    EXPECT_LT((r.net_Z - inZ(t.w_C, X_W_C, p_ref)).norm(), 1e-9);

    // The desired wrench in sole coordinates: inverse of inZ.
    const Eigen::Matrix3d R = X_W_C.linear();
    Wrench w_des_C;
    w_des_C << R.transpose() * (w_des.head<3>() - cross(X_W_C.translation() - p_ref, w_des.tail<3>())),
        R.transpose() * w_des.tail<3>();
    if (feasible(w_des_C, config_, 0.0)) {
      EXPECT_LT(residual.norm(), kSolveTolN);
      continue;
    }
    ++saturated;
    for (int k = 0; k < 3000; ++k) {
      Wrench y;
      const double fz = config_.min_pressure_n + 800.0 * std::abs(u(rng));
      y << kY * fz * u(rng), kX * fz * u(rng), 0.2 * (kX + kY) * fz * u(rng), 0.7 * fz * u(rng), 0.7 * fz * u(rng), fz;
      if (k % 2) y = t.w_C + std::pow(10.0, 2.0 * u(rng)) * (y / y.norm());  // near the optimum
      if (!feasible(y, config_, 0.0)) continue;
      const double vi = residual.dot(inZ(y, X_W_C, p_ref) - inZ(t.w_C, X_W_C, p_ref));
      // Rounding of products of ~1e3 N residuals and ~1e3 N displacements.
      EXPECT_GE(vi, -1e-6 * (1.0 + residual.norm() * 1e3)) << "trial " << trial;
    }
  }
  EXPECT_GT(saturated, 10);
}

// Claim: a desired ZMP outside the support area is saturated onto the sole edge (the ZMP
// support-area component of the cone), in single and in double support.
TEST_F(WrenchDistributionTest, OutsideDesiredZmpSaturatesCopOnSoleEdge) {
  const Eigen::Isometry3d X_W_C = scene_.X_W_LC;
  const Eigen::Vector3d zmp_ahead = X_W_C.translation() + Eigen::Vector3d(0.2, 0.0, 0.0);
  WrenchDistributionResult r;
  ASSERT_EQ(distributor_.distributeSingleSupport(Foot::kLeft, verticalForceAt(zmp_ahead, zmp_ahead, kWeightN),
                                                 zmp_ahead, X_W_C, r),
            WrenchDistributionStatus::kSolved);
  EXPECT_NEAR(r.left.cop_C.x(), kX, kSolveTolM);
  EXPECT_NEAR(r.left.cop_C.y(), 0.0, kSolveTolM);
  // z_qp of a single flat foot is its CoP.
  EXPECT_LT((r.zmp_W - (X_W_C.translation() + Eigen::Vector3d(kX, 0.0, 0.0))).norm(), kSolveTolM);

  const Eigen::Vector3d zmp_side = scene_.X_W_RC.translation() + Eigen::Vector3d(0.0, -0.2, 0.0);
  ASSERT_EQ(distributor_.distributeSingleSupport(Foot::kRight, verticalForceAt(zmp_side, zmp_side, kWeightN),
                                                 zmp_side, scene_.X_W_RC, r),
            WrenchDistributionStatus::kSolved);
  EXPECT_NEAR(r.right.cop_C.y(), -kY, kSolveTolM);

  const Eigen::Vector3d zmp_front(0.3, 0.0, 0.0);
  const WrenchDistributionResult d = solveDouble(verticalForceAt(zmp_front, scene_.p_ref_W, kWeightN), 0.5);
  ASSERT_EQ(d.status, WrenchDistributionStatus::kSolved);
  EXPECT_NEAR(d.left.cop_C.x(), kX, kSolveTolM);
  EXPECT_NEAR(d.right.cop_C.x(), kX, kSolveTolM);
  // z_qp of two flat feet on one plane is their pressure-weighted CoP.
  const Eigen::Vector3d cop_L = scene_.X_W_LC * Eigen::Vector3d(d.left.cop_C.x(), d.left.cop_C.y(), 0.0);
  const Eigen::Vector3d cop_R = scene_.X_W_RC * Eigen::Vector3d(d.right.cop_C.x(), d.right.cop_C.y(), 0.0);
  const Eigen::Vector3d weighted =
      (d.left.pressure_n * cop_L + d.right.pressure_n * cop_R) / (d.left.pressure_n + d.right.pressure_n);
  EXPECT_LT((d.zmp_W - weighted).norm(), kSolveTolM);
}

// A sole supported on less than its length (its heel over a tread's edge: setHalfLengths) has its
// CoP saturated on that shorter support, per foot, in single and double support; back to the full
// sole, the full one.
TEST_F(WrenchDistributionTest, ShorterSupportSaturatesCopThere) {
  const double left_half = 0.05, right_half = 0.08;
  distributor_.setHalfLengths(left_half, right_half);
  WrenchDistributionResult r;
  for (const Foot foot : {Foot::kLeft, Foot::kRight}) {
    const Eigen::Isometry3d X_W_C = foot == Foot::kLeft ? scene_.X_W_LC : scene_.X_W_RC;
    const Eigen::Vector3d behind = X_W_C.translation() - Eigen::Vector3d(0.2, 0.0, 0.0);
    ASSERT_EQ(distributor_.distributeSingleSupport(foot, verticalForceAt(behind, behind, kWeightN), behind, X_W_C, r),
              WrenchDistributionStatus::kSolved);
    const FootWrenchTarget& t = foot == Foot::kLeft ? r.left : r.right;
    EXPECT_NEAR(t.cop_C.x(), foot == Foot::kLeft ? -left_half : -right_half, kSolveTolM);
  }
  const Eigen::Vector3d zmp_front(0.3, 0.0, 0.0);
  const WrenchDistributionResult d = solveDouble(verticalForceAt(zmp_front, scene_.p_ref_W, kWeightN), 0.5);
  ASSERT_EQ(d.status, WrenchDistributionStatus::kSolved);
  EXPECT_NEAR(d.left.cop_C.x(), left_half, kSolveTolM);
  EXPECT_NEAR(d.right.cop_C.x(), right_half, kSolveTolM);
  distributor_.setHalfLengths(kX, kX);
  const WrenchDistributionResult full = solveDouble(verticalForceAt(zmp_front, scene_.p_ref_W, kWeightN), 0.5);
  EXPECT_NEAR(full.left.cop_C.x(), kX, kSolveTolM);
  EXPECT_NEAR(full.right.cop_C.x(), kX, kSolveTolM);
}

// Claim: invalid input or a failed solve is a status with a documented fallback, counted, and
// returns (the original code looped on infeasible wrench QPs).
TEST_F(WrenchDistributionTest, InvalidInputGivesStatusAndFallback) {
  Wrench nan_wrench = Wrench::Zero();
  nan_wrench(5) = std::numeric_limits<double>::quiet_NaN();
  WrenchDistributionResult r = solveDouble(nan_wrench, 0.5);
  EXPECT_EQ(r.status, WrenchDistributionStatus::kInvalidInput);
  EXPECT_EQ(r.fallback, WrenchDistributionFallback::kRatioSplit);
  EXPECT_EQ(r.failure_count, 1);
  EXPECT_EQ(distributor_.failureCount(), 1);
  EXPECT_EQ(r.left.pressure_n, config_.min_pressure_n);
  EXPECT_EQ(r.right.pressure_n, config_.min_pressure_n);
  EXPECT_EQ(r.left.cop_C, Eigen::Vector2d::Zero());

  const Wrench w_des = verticalForceAt(Eigen::Vector3d(0.02, 0.03, 0.0), scene_.p_ref_W, kWeightN);
  const WrenchDistributionResult good = solveDouble(w_des, 0.3);
  ASSERT_EQ(good.status, WrenchDistributionStatus::kSolved);
  EXPECT_EQ(good.failure_count, 1);

  r = solveDouble(w_des, 1.5);  // rho outside [0, 1]
  EXPECT_EQ(r.status, WrenchDistributionStatus::kInvalidInput);
  EXPECT_EQ(r.fallback, WrenchDistributionFallback::kLastValid);
  EXPECT_EQ(r.left.w_C, good.left.w_C);
  EXPECT_EQ(r.right.w_C, good.right.w_C);
  EXPECT_EQ(r.failure_count, 2);

  // Single support after a double support: no last valid of that kind, split of the desired
  // vertical force onto the support foot at its centre.
  WrenchDistributionResult s;
  Eigen::Isometry3d bad_pose = scene_.X_W_LC;
  bad_pose.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(distributor_.distributeSingleSupport(Foot::kLeft, w_des, scene_.p_ref_W, bad_pose, s),
            WrenchDistributionStatus::kInvalidInput);
  EXPECT_EQ(s.fallback, WrenchDistributionFallback::kRatioSplit);
  EXPECT_EQ(s.left.pressure_n, kWeightN);
  EXPECT_EQ(s.right.pressure_n, 0.0);
  EXPECT_EQ(s.failure_count, 3);
}

// A Hessian that is not positive definite (no secondary costs, so 6 of the 12 directions are
// free) is reported by the solver; the distributor falls back instead of using its output.
TEST(WrenchDistribution, SolverFailureGivesStatusAndFallback) {
  WrenchDistributionConfig c;
  c.ankle_torque_weight = 0.0;
  c.pressure_ratio_weight = 0.0;
  const Scene s = flatScene();
  WrenchDistributor d(c, kX, kY, s.X_C_AL, s.X_C_AR);
  WrenchDistributionResult r;
  const Wrench w_des = verticalForceAt(Eigen::Vector3d::Zero(), s.p_ref_W, kWeightN);
  EXPECT_EQ(d.distributeDoubleSupport(w_des, s.p_ref_W, s.X_W_LC, s.X_W_RC, 0.25, r),
            WrenchDistributionStatus::kSolverFailed);
  EXPECT_NE(r.qp_status, QpStatus::kSolved);
  EXPECT_EQ(r.fallback, WrenchDistributionFallback::kRatioSplit);
  EXPECT_NEAR(r.left.pressure_n, 0.25 * kWeightN, 1e-9);
  EXPECT_NEAR(r.right.pressure_n, 0.75 * kWeightN, 1e-9);
  EXPECT_EQ(r.failure_count, 1);
  EXPECT_STREQ(toString(r.status), "solver_failed");
}

// Claim (controller-facts, known bug not reproduced): moments are taken about the reference point,
// so moving the whole scene 10 km away changes nothing beyond rounding of the relative positions
// (1e4 m * 2e-16 ~ 2e-12 m, times ~400 N).
TEST(WrenchDistribution, InvariantToTranslatingSceneFarFromOrigin) {
  std::mt19937 rng(2019);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const WrenchDistributionConfig c;
  constexpr double kFarTolN = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Scene s = randomScene(rng);
    Scene far = s;
    const Eigen::Vector3d offset(1e4, -1e4, 50.0);
    far.X_W_LC.translation() += offset;
    far.X_W_RC.translation() += offset;
    far.p_ref_W += offset;
    Wrench w_des;
    w_des << 20 * u(rng), 20 * u(rng), 5 * u(rng), 80 * u(rng), 80 * u(rng), kWeightN;
    const double rho = 0.5 + 0.5 * u(rng);
    WrenchDistributor near_d(c, kX, kY, s.X_C_AL, s.X_C_AR);
    WrenchDistributor far_d(c, kX, kY, s.X_C_AL, s.X_C_AR);
    WrenchDistributionResult a, b;
    ASSERT_EQ(near_d.distributeDoubleSupport(w_des, s.p_ref_W, s.X_W_LC, s.X_W_RC, rho, a),
              WrenchDistributionStatus::kSolved);
    ASSERT_EQ(far_d.distributeDoubleSupport(w_des, far.p_ref_W, far.X_W_LC, far.X_W_RC, rho, b),
              WrenchDistributionStatus::kSolved);
    EXPECT_LT((stacked(a) - stacked(b)).norm(), kFarTolN) << "trial " << trial;
    EXPECT_LT((a.zmp_W + offset - b.zmp_W).norm(), 1e-8);  // 1e4 m coordinates carry ~1e-12 m

    ASSERT_EQ(near_d.distributeSingleSupport(Foot::kRight, w_des, s.p_ref_W, s.X_W_RC, a),
              WrenchDistributionStatus::kSolved);
    ASSERT_EQ(far_d.distributeSingleSupport(Foot::kRight, w_des, far.p_ref_W, far.X_W_RC, b),
              WrenchDistributionStatus::kSolved);
    EXPECT_LT((a.right.w_C - b.right.w_C).norm(), kFarTolN);
  }
}

TEST(WrenchDistribution, RejectsBadConfigWithMessage) {
  WrenchDistributionConfig c;
  c.min_pressure_n = -1.0;
  try {
    WrenchDistributor d(c, kX, kY);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("WrenchDistributor: min_pressure_n = ", 0), 0u) << e.what();
  }
  EXPECT_THROW(WrenchDistributor(WrenchDistributionConfig{}, 0.0, kY), std::invalid_argument);
}

}  // namespace
}  // namespace stairlab
