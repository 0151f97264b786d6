#include "stabilizer/Admittance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace stairlab {
namespace {

using Wrench6 = Eigen::Matrix<double, 6, 1>;

TEST(Admittance, ConfigDefaultsArePaperValues) {
  AdmittanceConfig c;
  EXPECT_DOUBLE_EQ(c.cop_x, 0.01);
  EXPECT_DOUBLE_EQ(c.cop_y, 0.01);
  EXPECT_DOUBLE_EQ(c.dfz, 1e-4);
  EXPECT_DOUBLE_EQ(c.com_x, 20.0);
  EXPECT_DOUBLE_EQ(c.com_y, 10.0);
  EXPECT_DOUBLE_EQ(c.vdc_frequency_hz, 1.0);
  EXPECT_DOUBLE_EQ(c.damping_velocity_limit_rad_s, 0.2);
  std::vector<std::string> keys;
  EXPECT_EQ(c.com_mode, ComAdmittanceMode::kAcceleration);  // eq. (com-admittance) as printed
  visitFields(c, [&](const char* key, auto&, const FieldInfo&) { keys.emplace_back(key); });
  EXPECT_EQ(keys, (std::vector<std::string>{"cop_x", "cop_y", "dfz", "com_x", "com_y", "vdc_frequency_hz",
                                            "damping_velocity_limit_rad_s", "com_mode", "com_leak_rate_hz"}));
}

// Every gain is non-negative with a finite plausibility bound that holds the paper's value.
TEST(Admittance, FieldListBoundsEveryGain) {
  AdmittanceConfig c;
  visitFields(c, [&](const char* key, auto& field, const FieldInfo& info) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) {  // com_mode is an enum
      SCOPED_TRACE(key);
      EXPECT_EQ(info.domain.kind, Domain::Kind::Interval);
      EXPECT_EQ(info.domain.min, 0.0);
      EXPECT_FALSE(info.domain.min_open);
      EXPECT_TRUE(std::isfinite(info.domain.max));
      EXPECT_LE(field, info.domain.max);
      EXPECT_STRNE(info.unit, "");
    }
  });
}

// A rigid sole on a bed of vertical springs: an 11 x 7 grid of contact points over HRP-4's sole
// (half-length 0.112 m, half-width 0.065 m), each pushing k * depth upwards. The foot is
// pressed uniformly by depth0 and tilted by (roll, pitch) about its sole frame origin; a sole
// point p sinks by −(θ × p)_z = −(roll p_y − pitch p_x). This is the ankle geometry of the
// header's sign derivation, written out point by point instead of through the cross product.
struct SpringGround {
  double stiffness_n_per_m = 0.0;
  double depth0_m = 0.0;
  std::vector<Eigen::Vector2d> points_m;

  SpringGround(double total_force_n, double depth0) : depth0_m(depth0) {
    for (int i = 0; i < 11; ++i) {
      for (int j = 0; j < 7; ++j) {
        points_m.emplace_back(-0.112 + 0.224 * i / 10.0, -0.065 + 0.13 * j / 6.0);
      }
    }
    stiffness_n_per_m = total_force_n / (depth0 * static_cast<double>(points_m.size()));
  }

  // [τ; f] of the ground on the foot about the sole frame origin, sole frame.
  Wrench6 wrench(double roll, double pitch) const {
    Wrench6 w = Wrench6::Zero();
    for (const Eigen::Vector2d& p : points_m) {
      const double depth = depth0_m - (roll * p.y() - pitch * p.x());
      const double fz = stiffness_n_per_m * std::max(0.0, depth);
      w(0) += p.y() * fz;   // (p × f)_x with p = (px, py, 0), f = (0, 0, fz)
      w(1) += -p.x() * fz;  // (p × f)_y
      w(5) += fz;
    }
    return w;
  }
};

Eigen::Vector2d copOf(const Wrench6& w) { return Eigen::Vector2d(-w(1) / w(5), w(0) / w(5)); }

// The geometric facts the sign rests on: positive pitch presses the toe (CoP to +x), positive
// roll presses the right edge (CoP to −y).
TEST(Admittance, FootRotationMovesTheCop) {
  const SpringGround ground(400.0, 0.004);
  EXPECT_NEAR(copOf(ground.wrench(0.0, 0.0)).norm(), 0.0, 1e-12);
  // 0.01 rad moves the CoP by 0.01 Σp² / (n depth0): 12.5 mm in x, 4.7 mm in y. The thresholds
  // only check the direction, with a margin over round-off.
  EXPECT_GT(copOf(ground.wrench(0.0, 0.01)).x(), 1e-3);
  EXPECT_LT(copOf(ground.wrench(0.01, 0.0)).y(), -1e-3);
  EXPECT_NEAR(copOf(ground.wrench(0.01, 0.0)).x(), 0.0, 1e-12);
  EXPECT_NEAR(copOf(ground.wrench(0.0, 0.01)).y(), 0.0, 1e-12);
}

// Eq. (foot-damping-control): a CoP target ahead of the measured CoP commands a positive pitch
// rate (toe down, CoP forward) of A_cop,x f_z Δp_x; a target to the left commands a negative
// roll rate (left edge down, CoP to +y) of −A_cop,y f_z Δp_y.
TEST(Admittance, FootDampingSign) {
  constexpr double kTol = 1e-15;  // products of three numbers of order 1e-2 .. 1e2
  const AdmittanceConfig c;
  const double fz = 300.0;
  const Eigen::Vector2d cop_measured(0.01, -0.005);
  Wrench6 w;
  w << cop_measured.y() * fz, -cop_measured.x() * fz, 0.0, 0.0, 0.0, fz;
  const Eigen::Vector2d ahead = footDampingVelocity(cop_measured + Eigen::Vector2d(0.02, 0.0), w, c);
  EXPECT_NEAR(ahead.y(), c.cop_x * fz * 0.02, kTol);
  EXPECT_GT(ahead.y(), 0.0);
  EXPECT_NEAR(ahead.x(), 0.0, kTol);
  const Eigen::Vector2d left = footDampingVelocity(cop_measured + Eigen::Vector2d(0.0, 0.01), w, c);
  EXPECT_NEAR(left.x(), -c.cop_y * fz * 0.01, kTol);
  EXPECT_LT(left.x(), 0.0);
  EXPECT_NEAR(left.y(), 0.0, kTol);
  // At the target: no motion, also with tangential forces (p_qp × f includes them).
  w(3) = 20.0;
  w(4) = -15.0;
  w(2) = cop_measured.x() * w(4) - cop_measured.y() * w(3);  // (p × f)_z of the same CoP
  EXPECT_LT(footDampingVelocity(cop_measured, w, c).norm(), 1e-13);
}

// Closed loop on the spring ground: integrating the commanded rates drives the CoP to its target.
// With the paper's printed sign applied to the ground-on-foot wrench (negated gains), it runs away.
TEST(Admittance, FootDampingConvergesOnSpringGround) {
  const SpringGround ground(400.0, 0.004);
  const Eigen::Vector2d target(0.03, -0.02);
  const double dt = 0.005;
  auto simulate = [&](const AdmittanceConfig& c, double duration) {
    double roll = 0.0, pitch = 0.0;
    for (int i = 0; i < static_cast<int>(std::lround(duration / dt)); ++i) {
      const Eigen::Vector2d rate = footDampingVelocity(target, ground.wrench(roll, pitch), c);
      roll += dt * rate.x();
      pitch += dt * rate.y();
    }
    return copOf(ground.wrench(roll, pitch));
  };
  // Loop rates K A: pitch ≈ 5 /s, roll ≈ 1.9 /s on this ground; after 8 s the initial 36 mm error
  // is below 36 mm * e^{-15} ≈ 1e-8 m. 1e-6 m allows for the grid's small cross coupling.
  const AdmittanceConfig c;
  EXPECT_LT((simulate(c, 8.0) - target).norm(), 1e-6);

  AdmittanceConfig reversed = c;
  reversed.cop_x = -c.cop_x;
  reversed.cop_y = -c.cop_y;
  EXPECT_GT((simulate(reversed, 0.5) - target).norm(), 1.5 * target.norm());
}

TEST(Admittance, FootDampingIsClamped) {
  const AdmittanceConfig c;
  const double fz = 400.0;
  Wrench6 w;
  w << 0.0, 0.0, 0.0, 0.0, 0.0, fz;  // CoP at the sole origin
  // 0.08 m x 400 N x 0.01 = 0.32 rad/s > 0.2 on both axes.
  const Eigen::Vector2d rate = footDampingVelocity(Eigen::Vector2d(0.08, 0.08), w, c);
  EXPECT_DOUBLE_EQ(rate.x(), -0.2);
  EXPECT_DOUBLE_EQ(rate.y(), 0.2);
  const Eigen::Vector2d back = footDampingVelocity(Eigen::Vector2d(-0.08, -0.08), w, c);
  EXPECT_DOUBLE_EQ(back.x(), 0.2);
  EXPECT_DOUBLE_EQ(back.y(), -0.2);
}

FootForceDifferenceInput balancedDoubleSupport() {
  FootForceDifferenceInput in;
  in.left_force_target_n = in.left_force_measured_n = 200.0;
  in.right_force_target_n = in.right_force_measured_n = 180.0;
  in.left_height_ref_m = in.left_height_commanded_m = 0.185;
  in.right_height_ref_m = in.right_height_commanded_m = 0.0;
  in.left_velocity_ref_mps = 0.01;
  in.right_velocity_ref_mps = -0.02;
  return in;
}

constexpr double kVelTol = 1e-15;  // m/s, round-off of a few products

TEST(Admittance, FfdcTracksReferenceWhenForcesAndHeightsMatch) {
  const FootForceDifferenceInput in = balancedDoubleSupport();
  const FootVerticalVelocities v = footForceDifferenceVelocities(in, AdmittanceConfig{});
  EXPECT_NEAR(v.left_mps, in.left_velocity_ref_mps, kVelTol);
  EXPECT_NEAR(v.right_mps, in.right_velocity_ref_mps, kVelTol);
}

// Eqs. (ffdc-1..3): the foot bearing more than its target rises relative to the other, by
// A_dfz times the excess, split half and half; the mean velocity is unchanged.
TEST(Admittance, FfdcLiftsTheFootInExcessOfPressure) {
  const AdmittanceConfig c;
  FootForceDifferenceInput in = balancedDoubleSupport();
  in.left_force_measured_n += 50.0;
  in.right_force_measured_n -= 50.0;
  const FootVerticalVelocities v = footForceDifferenceVelocities(in, c);
  const double excess = 100.0;  // (f_L − f_R)^m − (f_L − f_R)^qp
  EXPECT_NEAR((v.left_mps - v.right_mps) - (in.left_velocity_ref_mps - in.right_velocity_ref_mps),
              c.dfz * excess, kVelTol);
  EXPECT_GT(v.left_mps, in.left_velocity_ref_mps);
  EXPECT_LT(v.right_mps, in.right_velocity_ref_mps);
  EXPECT_NEAR(v.left_mps + v.right_mps, in.left_velocity_ref_mps + in.right_velocity_ref_mps,
              kVelTol);
}

// Eq. (ffdc-4): commanded feet below the pattern on average both rise at T_vdc⁻¹ Δ / 2 each.
TEST(Admittance, FfdcDriftCompensationRaisesSunkenFeet) {
  const AdmittanceConfig c;
  FootForceDifferenceInput in = balancedDoubleSupport();
  in.left_height_commanded_m -= 0.004;
  in.right_height_commanded_m -= 0.002;
  const FootVerticalVelocities v = footForceDifferenceVelocities(in, c);
  EXPECT_NEAR(v.left_mps - in.left_velocity_ref_mps, 0.5 * c.vdc_frequency_hz * 0.006, kVelTol);
  EXPECT_NEAR(v.right_mps - in.right_velocity_ref_mps, 0.5 * c.vdc_frequency_hz * 0.006, kVelTol);
}

// Closed loop: integrating the commanded heights with zero reference velocity, the height sum
// error follows the explicit Euler solution (1 − T_vdc⁻¹ dt)^n of d(sum)/dt = −T_vdc⁻¹ sum, and
// with a ground where lifting a foot unloads it (f_L − f_R = F0 − k_d (p_L − p_R)) the force
// difference converges to its target.
TEST(Admittance, FfdcClosedLoopConverges) {
  const AdmittanceConfig c;
  const double dt = 0.005, k_d = 2e5;  // N/m between the two feet
  FootForceDifferenceInput in;
  in.left_force_target_n = 230.0;
  in.right_force_target_n = 150.0;
  in.left_height_ref_m = 0.185;
  in.right_height_ref_m = 0.185;
  in.left_height_commanded_m = 0.180;
  in.right_height_commanded_m = 0.182;
  const double sum_error0 = 0.008;
  const double F0 = 0.0;  // equal loads when the feet are level
  const int n = 1000;
  for (int i = 0; i < n; ++i) {
    const double diff = F0 - k_d * (in.left_height_commanded_m - in.right_height_commanded_m);
    in.left_force_measured_n = 190.0 + 0.5 * diff;
    in.right_force_measured_n = 190.0 - 0.5 * diff;
    const FootVerticalVelocities v = footForceDifferenceVelocities(in, c);
    in.left_height_commanded_m += dt * v.left_mps;
    in.right_height_commanded_m += dt * v.right_mps;
  }
  const double sum_error = (in.left_height_ref_m + in.right_height_ref_m) -
                           (in.left_height_commanded_m + in.right_height_commanded_m);
  EXPECT_NEAR(sum_error, sum_error0 * std::pow(1.0 - c.vdc_frequency_hz * dt, n), 1e-14);
  // Force-difference loop rate k_d A_dfz = 20 /s: after 5 s the 80 N error is gone.
  EXPECT_NEAR(in.left_force_measured_n - in.right_force_measured_n, 80.0, 1e-6);
}

// Eq. (com-admittance): the CoM accelerates towards the measured ZMP, A_com,x on x, A_com,y on y,
// nothing on z.
TEST(Admittance, ComAdmittanceSignAndZeroVertical) {
  constexpr double kTol = 1e-14;  // m/s², round-off of gains 10-20 times centimetres
  const AdmittanceConfig c;
  const Eigen::Vector3d comdd_ref(0.3, -0.1, 0.05);
  const Eigen::Vector3d zmp_qp(0.50, 0.05, 0.37);
  const Eigen::Vector3d zmp_m = zmp_qp + Eigen::Vector3d(0.01, -0.02, 0.005);
  const Eigen::Vector3d comdd = comAdmittanceAcceleration(comdd_ref, zmp_m, zmp_qp, c);
  EXPECT_NEAR(comdd.x() - comdd_ref.x(), 20.0 * 0.01, kTol);
  EXPECT_NEAR(comdd.y() - comdd_ref.y(), 10.0 * -0.02, kTol);
  EXPECT_EQ(comdd.z(), comdd_ref.z());
  EXPECT_GT(comdd.x(), comdd_ref.x());
  EXPECT_LT(comdd.y(), comdd_ref.y());
}

// CoM admittance, acceleration mode (the paper's law as printed): a unit ZMP error of 1 m on x
// and on y gives exactly (A_com,x, A_com,y) of extra feedforward acceleration every cycle, in
// any phase, and no position or velocity offset builds up.
TEST(Admittance, ComAdmittanceAccelerationModeIsTheEquation) {
  const AdmittanceConfig c;
  ASSERT_EQ(c.com_mode, ComAdmittanceMode::kAcceleration);
  ComAdmittanceInput in;
  in.comdd_ref_W = Eigen::Vector3d(0.3, -0.1, 0.05);
  in.zmp_qp_W = Eigen::Vector3d(0.5, 0.05, 0.37);
  in.zmp_measured_W = in.zmp_qp_W + Eigen::Vector3d(1.0, 1.0, 0.0);
  ComAdmittanceState state;
  for (bool double_support : {true, false}) {
    in.double_support = double_support;
    for (int k = 0; k < 100; ++k) {
      const ComAdmittanceTargets out = updateComAdmittance(in, 0.005, 0.05, c, state);
      EXPECT_EQ(out.acceleration_W, in.comdd_ref_W + Eigen::Vector3d(c.com_x, c.com_y, 0.0));
      EXPECT_EQ(out.position_offset_W, Eigen::Vector3d::Zero());
      EXPECT_EQ(out.velocity_offset_W, Eigen::Vector3d::Zero());
    }
  }
  in.zmp_measured_valid = false;
  EXPECT_EQ(updateComAdmittance(in, 0.005, 0.05, c, state).acceleration_W, in.comdd_ref_W);
}

// CoM admittance, leaky_velocity mode (the paper's code): with a unit ZMP error held in double
// support, the velocity offset is the discrete leaky integral of A_com e,
//   Δċ_n = A_com e dt Σ_{k<n} λ_d^k = A_com e dt (1 − λ_d^n) / (1 − λ_d),   λ_d = exp(−λ dt),
// and the position offset its running sum; in single support the error is ignored and Δċ decays
// by λ_d per cycle. The feedforward acceleration stays the pattern's.
TEST(Admittance, ComAdmittanceLeakyVelocityModeIsTheEquation) {
  constexpr double kTol = 1e-12;
  constexpr double dt = 0.005;
  AdmittanceConfig c;
  c.com_mode = ComAdmittanceMode::kLeakyVelocity;
  c.com_x = 0.2;  // small gains keep Δc below the limit over the test
  c.com_y = 0.1;
  ComAdmittanceInput in;
  in.comdd_ref_W = Eigen::Vector3d(0.3, -0.1, 0.05);
  in.zmp_measured_W = Eigen::Vector3d(1.0, -1.0, 0.0);  // e = (1, −1) m
  ComAdmittanceState state;
  const double leak = std::exp(-c.com_leak_rate_hz * dt);
  double position_x = 0.0;
  for (int n = 1; n <= 40; ++n) {
    const ComAdmittanceTargets out = updateComAdmittance(in, dt, 0.05, c, state);
    const double geometric = (1.0 - std::pow(leak, n)) / (1.0 - leak);
    EXPECT_NEAR(out.velocity_offset_W.x(), c.com_x * dt * geometric, kTol);
    EXPECT_NEAR(out.velocity_offset_W.y(), -c.com_y * dt * geometric, kTol);
    EXPECT_EQ(out.velocity_offset_W.z(), 0.0);
    position_x += out.velocity_offset_W.x() * dt;
    EXPECT_NEAR(out.position_offset_W.x(), position_x, kTol);
    EXPECT_EQ(out.acceleration_W, in.comdd_ref_W);
  }
  in.double_support = false;
  const double v0 = state.velocity_offset_W.x();
  for (int n = 1; n <= 40; ++n) {
    const ComAdmittanceTargets out = updateComAdmittance(in, dt, 0.05, c, state);
    EXPECT_NEAR(out.velocity_offset_W.x(), v0 * std::pow(leak, n), kTol);
  }
}

// The position offset of the leaky_velocity mode is bounded: it saturates at the limit with its
// velocity zeroed on that axis.
TEST(Admittance, ComAdmittanceLeakyVelocityOffsetIsBounded) {
  AdmittanceConfig c;
  c.com_mode = ComAdmittanceMode::kLeakyVelocity;
  c.com_leak_rate_hz = 0.0;
  ComAdmittanceInput in;
  in.zmp_measured_W = Eigen::Vector3d(0.05, 0.0, 0.0);
  ComAdmittanceState state;
  ComAdmittanceTargets out;
  for (int n = 0; n < 2000; ++n) out = updateComAdmittance(in, 0.005, 0.05, c, state);
  EXPECT_EQ(out.position_offset_W.x(), 0.05);
  EXPECT_LT(out.velocity_offset_W.x(), 20.0 * 0.05 * 0.005 + 1e-15);  // one cycle's increment
}

// The integrated mode (the former law): in any phase, Δċ_n = n e A dt, Δc_n = Σ Δċ_k dt, and the
// feedforward gets A e.
TEST(Admittance, ComAdmittanceIntegratedModeIsTheFormerLaw) {
  constexpr double kTol = 1e-15;
  AdmittanceConfig c;
  c.com_mode = ComAdmittanceMode::kIntegrated;
  ComAdmittanceInput in;
  in.double_support = false;
  in.zmp_measured_W = Eigen::Vector3d(0.01, 0.0, 0.0);
  ComAdmittanceState state;
  double position = 0.0;
  for (int n = 1; n <= 20; ++n) {
    const ComAdmittanceTargets out = updateComAdmittance(in, 0.005, 0.05, c, state);
    EXPECT_NEAR(out.velocity_offset_W.x(), n * 20.0 * 0.01 * 0.005, kTol);
    position += out.velocity_offset_W.x() * 0.005;
    EXPECT_NEAR(out.position_offset_W.x(), position, kTol);
    EXPECT_NEAR(out.acceleration_W.x(), 20.0 * 0.01, kTol);
  }
}

TEST(Admittance, ComAdmittanceModeNames) {
  ComAdmittanceMode mode = ComAdmittanceMode::kAcceleration;
  EXPECT_TRUE(parse("leaky_velocity", mode));
  EXPECT_EQ(mode, ComAdmittanceMode::kLeakyVelocity);
  EXPECT_STREQ(toString(mode), "leaky_velocity");
  EXPECT_TRUE(parse("acceleration", mode));
  EXPECT_EQ(mode, ComAdmittanceMode::kAcceleration);
  EXPECT_TRUE(parse("integrated", mode));
  EXPECT_EQ(mode, ComAdmittanceMode::kIntegrated);
  EXPECT_FALSE(parse("velocity", mode));
  EXPECT_EQ(mode, ComAdmittanceMode::kIntegrated);
}

}  // namespace
}  // namespace stairlab
