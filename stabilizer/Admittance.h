// Whole-body admittance control (paper Sec. III): foot damping (CoP tracking by ankle roll and
// pitch), foot force difference control with vertical drift compensation, and CoM admittance.
// Three first-order laws turning force errors into velocity or acceleration corrections.
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

// How CoM admittance (eq. com-admittance) reaches the CoM task; see updateComAdmittance().
enum class ComAdmittanceMode {
  kAcceleration,   // "acceleration": the paper's law as printed, added to the task's feedforward
  kLeakyVelocity,  // "leaky_velocity": the paper's code, a leaky velocity offset, double support only
  kIntegrated,     // "integrated": this project's former law, both offsets and the feedforward, always
};

const char* toString(ComAdmittanceMode mode);  // "acceleration" / "leaky_velocity" / "integrated"
// Parses the names above; returns false (and leaves `mode` unchanged) on anything else.
bool parse(std::string_view text, ComAdmittanceMode& mode);

struct AdmittanceConfig {
  double cop_x = 0.01;   // A_cop,x: pitch rate per sagittal torque error [rad/(N m s)]
  double cop_y = 0.01;   // A_cop,y: roll rate per lateral torque error [rad/(N m s)]
  double dfz = 1e-4;     // A_dfz: vertical foot velocity per force-difference error [m/(N s)]
  double com_x = 20.0;   // A_com,x: CoM acceleration per sagittal ZMP error [1/s²]
  double com_y = 10.0;   // A_com,y: CoM acceleration per lateral ZMP error [1/s²]
  double vdc_frequency_hz = 1.0;               // T_vdc⁻¹ of vertical drift compensation [1/s]
  double damping_velocity_limit_rad_s = 0.2;   // clamp on |roll rate| and |pitch rate|
  ComAdmittanceMode com_mode = ComAdmittanceMode::kAcceleration;
  double com_leak_rate_hz = 10.0;  // λ of the leaky_velocity mode [1/s] (project choice)
};

template <class V>
void visitFields(AdmittanceConfig& c, V&& v) {
  // Plausibility bounds: 100 times the paper's gains.
  v("cop_x", c.cop_x, FieldInfo{"rad/(N·m·s)", nonNegative(1.0), "foot damping gain A_cop,x: pitch rate per sagittal torque error"});
  v("cop_y", c.cop_y, FieldInfo{"rad/(N·m·s)", nonNegative(1.0), "foot damping gain A_cop,y: roll rate per lateral torque error"});
  v("dfz", c.dfz, FieldInfo{"m/(N·s)", nonNegative(1e-2), "foot force difference gain A_dfz"});
  v("com_x", c.com_x, FieldInfo{"1/s^2", nonNegative(2000.0), "CoM admittance gain A_com,x: CoM acceleration per sagittal ZMP error"});
  v("com_y", c.com_y, FieldInfo{"1/s^2", nonNegative(2000.0), "CoM admittance gain A_com,y: CoM acceleration per lateral ZMP error"});
  v("vdc_frequency_hz", c.vdc_frequency_hz, FieldInfo{"1/s", nonNegative(100.0), "vertical drift compensation rate T_vdc^-1"});
  v("damping_velocity_limit_rad_s", c.damping_velocity_limit_rad_s,
    FieldInfo{"rad/s", nonNegative(10.0), "bound on the foot damping roll and pitch rates"});
  v("com_mode", c.com_mode,
    FieldInfo{"", Domain{}, "CoM admittance as a CoM acceleration (paper) or a leaky velocity offset in double support (paper's code)"});
  v("com_leak_rate_hz", c.com_leak_rate_hz,
    FieldInfo{"1/s", nonNegative(1e3), "leak rate of the CoM admittance velocity offset (com_mode leaky_velocity)"});
}


// Foot damping control (eq. foot-damping-control). Returns the commanded angular velocity
// (θ̇_r, θ̇_p) [rad/s] of the foot about the x (forward) and y (left) axes of its sole frame,
// each clamped to ±damping_velocity_limit_rad_s.
//   cop_target_m:    p_qp = (p_x, p_y) target CoP in the sole frame [m] (wrench distribution QP)
//   measured_wrench: [τ_m; f_m] exerted by the ground on the foot, sole frame, about the sole
//                    frame origin (f_z > 0 when the foot bears weight)
//
// Sign. A ground force f at CoP p has moment τ = p × f about the origin, so with f ≈ (0, 0, f_z):
// τ_x = p_y f_z and τ_y = −p_x f_z. Rotating the foot by a small δθ about a sole-plane axis moves
// the sole point p vertically by (δθ × p)_z = δθ_x p_y − δθ_y p_x: positive roll lowers the right
// edge (p_y < 0) into the ground and moves the CoP to −y; positive pitch lowers the toe (p_x > 0)
// and moves the CoP to +x. With the ground as a stiffness k, the extra pressure −k (δθ × p)_z
// changes the ground moment by Δτ = −K δθ, K = k [[Σ p_y², −Σ p_x p_y], [−Σ p_x p_y, Σ p_x²]]
// (sums over the contact patch; symmetric positive definite): the ground resists the rotation. Hence the damping law
//   θ̇ = A_cop (τ_m − p_qp × f_m),   A_cop = [[A_cop,y, 0, 0], [0, A_cop,x, 0]],
// gives d/dt(τ_m − τ_qp) = −K A_cop (τ_m − τ_qp): the CoP converges to its target. Example: a
// target ahead of the measured CoP gives (τ_m − τ_qp)_y = f_z (p_x^qp − p_x^m) > 0, a positive
// pitch rate, the toe presses down and the CoP moves forward. The paper prints
// A_cop (p_qp × f − τ), which is this law when (f, τ) is the wrench the foot exerts on the ground
// (the reaction, of opposite sign); with the ground-on-foot wrench of the force sensors and the
// paper's sign the CoP would run away from its target.
Eigen::Vector2d footDampingVelocity(const Eigen::Vector2d& cop_target_m,
                                    const Eigen::Matrix<double, 6, 1>& measured_wrench,
                                    const AdmittanceConfig& config);

// Inputs of foot force difference control, all along W's vertical axis: forces are the world-z
// components [N] of the ground-on-foot contact forces, heights the world z [m] of the sole frame
// origins, velocities their world-z rates [m/s]. Using W for all of them (the paper writes sole
// frames) avoids mixing frames when a sole is tilted; on the horizontal steps of a staircase the
// two coincide.
struct FootForceDifferenceInput {
  double left_force_target_n = 0.0;        // f_Lz^qp (wrench distribution QP)
  double right_force_target_n = 0.0;       // f_Rz^qp
  double left_force_measured_n = 0.0;      // f_Lz^m
  double right_force_measured_n = 0.0;     // f_Rz^m
  double left_height_ref_m = 0.0;          // p_Lz^d (walking pattern)
  double right_height_ref_m = 0.0;         // p_Rz^d
  double left_height_commanded_m = 0.0;    // p_Lz^c (current commanded, i.e. integrated, height)
  double right_height_commanded_m = 0.0;   // p_Rz^c
  double left_velocity_ref_mps = 0.0;      // v_Lz^d (walking pattern)
  double right_velocity_ref_mps = 0.0;     // v_Rz^d
};

struct FootVerticalVelocities {
  double left_mps = 0.0;   // v_Lz^c, world z
  double right_mps = 0.0;  // v_Rz^c, world z
};

// Foot force difference control (eqs. ffdc-1..4), double support only: in single support there
// is no force difference to servo and the caller uses the support foot's own stiffness instead.
//   v_dfz = A_dfz [(f_Lz^qp − f_Rz^qp) − (f_Lz^m − f_Rz^m)]
//   v_vdc = T_vdc⁻¹ [(p_Lz^d + p_Rz^d) − (p_Lz^c + p_Rz^c)]
//   v_Lz^c = v_Lz^d − v_dfz / 2 + v_vdc / 2,   v_Rz^c = v_Rz^d + v_dfz / 2 + v_vdc / 2.
// The foot bearing more than its target pressure rises and the other lowers; v_vdc brings the
// mean commanded height back to the pattern's.
FootVerticalVelocities footForceDifferenceVelocities(const FootForceDifferenceInput& input,
                                                     const AdmittanceConfig& config);

// CoM admittance (eq. com-admittance), in W [m/s²]:
//   c̈_c = c̈_d + A_com (z_m − z_qp),   A_com = [[A_com,x, 0, 0], [0, A_com,y, 0]],
// z_m the ZMP of the measured net contact wrench and z_qp that of the distribution QP's output,
// both in W [m]; the vertical component of c̈_c is c̈_d's (A_com has no z row).
Eigen::Vector3d comAdmittanceAcceleration(const Eigen::Vector3d& comdd_ref_W,
                                          const Eigen::Vector3d& zmp_measured_W,
                                          const Eigen::Vector3d& zmp_qp_W,
                                          const AdmittanceConfig& config);

// Memory of CoM admittance between cycles (leaky_velocity mode; stays zero in acceleration mode).
struct ComAdmittanceState {
  Eigen::Vector3d velocity_offset_W = Eigen::Vector3d::Zero();  // Δċ [m/s], x and y only
  Eigen::Vector3d position_offset_W = Eigen::Vector3d::Zero();  // Δc [m], x and y only
};

// What the CoM task receives: target c_d + Δc, ċ_d + Δċ and feedforward acceleration c̈_c.
struct ComAdmittanceTargets {
  Eigen::Vector3d position_offset_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_offset_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_W = Eigen::Vector3d::Zero();
};

// Inputs of one CoM admittance cycle, in W.
struct ComAdmittanceInput {
  Eigen::Vector3d comdd_ref_W = Eigen::Vector3d::Zero();     // c̈_d (walking pattern) [m/s²]
  Eigen::Vector3d zmp_measured_W = Eigen::Vector3d::Zero();  // z_m [m]
  Eigen::Vector3d zmp_qp_W = Eigen::Vector3d::Zero();        // z_qp [m]
  bool zmp_measured_valid = true;  // false: no measured ZMP, the error counts as zero
  bool double_support = true;      // both feet in contact
};

// One cycle of dt_s [s] of CoM admittance, with e = A_com (z_m − z_qp) (comAdmittanceAcceleration):
//   acceleration:    c̈_c = c̈_d + e in every phase; Δc = Δċ = 0. With the CoM task's stiffness
//                    K (IK), the commanded CoM shifts by e / K in steady state.
//   leaky_velocity:  Δċ ← exp(−λ dt) Δċ + e dt in double support, exp(−λ dt) Δċ otherwise;
//                    Δc ← Δc + Δċ dt, each of x, y clamped to ±offset_limit_m (Δċ zeroed on that
//                    axis when it clamps); c̈_c = c̈_d. λ = com_leak_rate_hz.
//   integrated:      Δċ ← Δċ + e dt and Δc as above in every phase, no leak, and c̈_c = c̈_d + e
//                    (the project's law before issue 9; it reverses Fig. 4, kept for comparison).
// Allocation-free.
ComAdmittanceTargets updateComAdmittance(const ComAdmittanceInput& input, double dt_s,
                                         double offset_limit_m, const AdmittanceConfig& config,
                                         ComAdmittanceState& state);

}  // namespace stairlab
