// The realistic plant's torque-level PD servo (runner/config/ServoModel.h), engine-neutral math:
// the explicit law with its effort bound, and the implicit row checked against backward Euler on
// a 1-DoF inertia solved independently.
#include <gtest/gtest.h>

#include "runner/config/ServoModel.h"

namespace stairlab {
namespace {

TEST(PdServo, GainsFollowTheEffortLimit) {
  ServoModelConfig c;
  c.pd_saturation_error_rad = 0.02;
  c.pd_damping_time_s = 0.003;
  const PdServoGains g = pdServoGains(c, 242.76);
  EXPECT_DOUBLE_EQ(g.stiffness_nm_rad, 242.76 / 0.02);
  EXPECT_DOUBLE_EQ(g.damping_nms_rad, 0.003 * 242.76 / 0.02);
  EXPECT_DOUBLE_EQ(g.effort_limit_nm, 242.76);
}

TEST(PdServo, ExplicitTorqueIsSpringPlusDamperWithinTheEffortLimit) {
  const PdServoGains g{1000.0, 10.0, 50.0};
  EXPECT_DOUBLE_EQ(pdServoTorque(g, 0.01, 0.5, 0.02), 1000.0 * 0.01 - 10.0 * 0.5);
  EXPECT_DOUBLE_EQ(pdServoTorque(g, 0.0, 0.0, 0.02, 1.0), 30.0);
  EXPECT_DOUBLE_EQ(pdServoTorque(g, 0.0, 0.0, 1.0), 50.0);
  EXPECT_DOUBLE_EQ(pdServoTorque(g, 0.0, 0.0, -1.0), -50.0);
}

// A joint of inertia I with an external torque: the soft row, solved with the momentum balance
// I (v⁺ − v) = (τ_ext dt + λ), must give the backward-Euler PD torque λ / dt = K (q* − q − dt v⁺) − D v⁺.
TEST(PdServo, ImplicitRowIsBackwardEuler) {
  const PdServoGains g{8000.0, 24.0, 1e9};
  const double inertia = 0.006, dt = 0.0025, q = 0.01, v = -0.3, target = 0.015, tau_ext = 3.0;
  const ImplicitPdRow row = implicitPdRow(g, q, target, dt);
  // v⁺ = v + (τ_ext dt + λ) / I and v⁺ = v_target − c λ  ⇒  λ = (v_target − v − τ_ext dt / I) / (1 / I + c).
  const double lambda = (row.target_velocity_rad_s - v - tau_ext * dt / inertia) / (1.0 / inertia + row.compliance_rad_per_nms2);
  const double v_next = v + (tau_ext * dt + lambda) / inertia;
  const double backward_euler = g.stiffness_nm_rad * (target - q - dt * v_next) - g.damping_nms_rad * v_next;
  EXPECT_NEAR(lambda / dt, backward_euler, 1e-9 * std::abs(backward_euler));
}

// Unconditional stability: a stiff joint on a light link, far beyond the explicit limit
// ω dt < 2, settles on its target instead of diverging.
TEST(PdServo, ImplicitRowIsStableBeyondTheExplicitLimit) {
  const PdServoGains g{20000.0, 60.0, 1e9};
  const double inertia = 0.001, dt = 0.005;  // ω dt = 22
  double q = 0.0, v = 0.0;
  for (int k = 0; k < 400; ++k) {
    const ImplicitPdRow row = implicitPdRow(g, q, 0.01, dt);
    const double lambda = (row.target_velocity_rad_s - v) / (1.0 / inertia + row.compliance_rad_per_nms2);
    v += lambda / inertia;
    q += v * dt;
  }
  EXPECT_NEAR(q, 0.01, 1e-6);
}

}  // namespace
}  // namespace stairlab
