// The ankle bush's integration (runner/config/AnkleFlexibility.h), engine-neutral: an explicit
// spring −K θ with the damper D + K dt solved at the end-of-step velocity, on a 1-DoF inertia, is
// backward Euler, and it settles where the explicit law diverges.
#include <gtest/gtest.h>

#include <cmath>

#include "runner/config/AnkleFlexibility.h"

namespace stairlab {
namespace {

// One step of I (v⁺ − v) = dt (τ_ext − K θ − D' v⁺), θ⁺ = θ + dt v⁺ (what MuJoCo's Euler step with
// implicit joint damping D' and Bullet's soft damper row both solve).
struct Axis {
  double theta = 0.0, v = 0.0;
  void step(double inertia, double K, double damping, double dt, double tau_ext) {
    v = (inertia * v + dt * (tau_ext - K * theta)) / (inertia + dt * damping);
    theta += dt * v;
  }
};

TEST(AnkleBush, ImplicitDampingIsDPlusKDtAndExplicitKeepsD) {
  EXPECT_DOUBLE_EQ(implicitBushDamping_nms_rad(2000.0, 2.0, 0.005, AnkleIntegration::kImplicit), 12.0);
  EXPECT_DOUBLE_EQ(implicitBushDamping_nms_rad(2000.0, 2.0, 0.005, AnkleIntegration::kExplicit), 2.0);
}

// The step's torque, I (v⁺ − v) / dt − τ_ext, equals the backward-Euler law −K θ⁺ − D v⁺.
TEST(AnkleBush, ExplicitSpringWithImplicitDamperIsBackwardEuler) {
  const double inertia = 0.006, K = 2000.0, D = 2.0, dt = 0.005, tau_ext = 1.5;
  Axis a{0.01, -0.4};
  const double v0 = a.v;
  a.step(inertia, K, implicitBushDamping_nms_rad(K, D, dt, AnkleIntegration::kImplicit), dt, tau_ext);
  const double torque = inertia * (a.v - v0) / dt - tau_ext;
  const double backward_euler = -K * a.theta - D * a.v;
  EXPECT_NEAR(torque, backward_euler, 1e-9 * std::abs(backward_euler));
}

// A stiff bush on the light foot at 200 Hz (ω dt = 9, far beyond the explicit bound 2): the
// implicit law settles on the static deflection τ_ext / K, the explicit one diverges.
TEST(AnkleBush, ImplicitLawSettlesWhereTheExplicitDiverges) {
  const double inertia = 0.006, K = 20000.0, D = 2.0, dt = 0.005, tau_ext = 10.0;
  Axis implicit_axis, explicit_axis;
  for (int k = 0; k < 50; ++k) {  // 0.25 s; the explicit growth stays finite
    implicit_axis.step(inertia, K, implicitBushDamping_nms_rad(K, D, dt, AnkleIntegration::kImplicit), dt, tau_ext);
    // Explicit: both terms at the start-of-step state.
    const double tau = tau_ext - K * explicit_axis.theta - D * explicit_axis.v;
    explicit_axis.v += dt * tau / inertia;
    explicit_axis.theta += dt * explicit_axis.v;
  }
  EXPECT_NEAR(implicit_axis.theta, tau_ext / K, 1e-9);
  EXPECT_GT(std::abs(explicit_axis.theta), 1.0);
}

TEST(AnkleBush, IntegrationNamesParseBack) {
  AnkleIntegration i = AnkleIntegration::kExplicit;
  EXPECT_TRUE(parse(toString(AnkleIntegration::kImplicit), i));
  EXPECT_EQ(i, AnkleIntegration::kImplicit);
  EXPECT_TRUE(parse("explicit", i));
  EXPECT_EQ(i, AnkleIntegration::kExplicit);
  EXPECT_FALSE(parse("rk4", i));
}

}  // namespace
}  // namespace stairlab
