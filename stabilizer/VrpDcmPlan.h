// Height-aware walking pattern (gait.pattern: dcm_vrp): the 3-D divergent component of motion with
// a virtual repellent point (Englsberger, Ott, Albu-Schäffer 2015), the paper's suggested future
// work in place of its LIPM MPC plus a separately delayed CoM lift. The CoM height comes out of the
// same dynamics as the horizontal motion, so the planned force always points at the reference ZMP.
//
// Model (b = √(Δz / g), Δz the constant CoM height above the VRP's contact point):
//   ξ = c + b ċ,   ξ̇ = (ξ − v) / b,   ċ = (ξ − c) / b,   c̈ = (c − v) / b²,
// v the VRP: the reference ZMP line of the LIPM pattern (z_ideal: straight lines between sole
// centres in double support, the support sole's centre in single support, appendix of the paper)
// raised by Δz, so it is continuous and piecewise linear in time; its height follows the contacts.
// With Δz = gait.com_height_m, b = 1/ω of the LIPM: the DCM is the one the stabilizer's observer
// measures (c + ċ/ω) and the horizontal law ξ̇ = ω (ξ − r) is the LIPM's with r = v − Δz e_z, the
// eCMP, which is the ZMP on the contact surface (no angular momentum about the CoM). The planned
// contact force m (c̈ + g e_z) = m ω² (c − r) has the vertical component m (g + c̈_z) that the
// controller already adds, so eq. (wrench-pi) with z_d = r is this model's wrench exactly.
//
// Plan: every phase of the footstep plan is one segment with v linear in it. Backward from the
// DCM at rest on the final VRP (ξ(T_end) = v_end, held after the plan), each segment's DCM is
// closed-form, ξ(t) = v(t) + b v̇ + e^{(t − t1)/b} (ξ(t1) − v(t1) − b v̇), continuous and C¹ at the
// boundaries (v is continuous). The first segment (initial double support) instead moves the DCM
// from rest at the measured CoM (ξ = c, ξ̇ = 0) to the backward plan's DCM and slope at its end
// by a cubic, its VRP following from the DCM (v = ξ − b ξ̇), so the pattern starts at rest. The
// CoM is ċ = (ξ − c)/b integrated in closed form from the start, segment by segment.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "stabilizer/FootstepPlan.h"
#include "stabilizer/Pendulum.h"

namespace stairlab {

// One phase of the plan: [start_s, end_s), VRP linear from vrp_start_W to vrp_end_W (W, m). The
// DCM at end_s and the CoM at start_s are the values the plan joins there. cubic: the first
// segment's DCM is dcm_poly[0] + dcm_poly[1] τ + dcm_poly[2] τ² + dcm_poly[3] τ³ (τ = t − start).
struct VrpDcmSegment {
  double start_s = 0.0;
  double end_s = 0.0;
  Eigen::Vector3d vrp_start_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d vrp_end_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d dcm_end_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_start_W = Eigen::Vector3d::Zero();
  bool cubic = false;
  Eigen::Vector3d dcm_poly[4] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                 Eigen::Vector3d::Zero()};
};

struct VrpDcmPlan {
  double vrp_height_m = 0.78;  // Δz: CoM height above the contact under the VRP [m]
  double b_s = 0.0;            // √(Δz / g) [s]
  std::vector<VrpDcmSegment> segments;  // one per phase of the footstep plan, in time order
  Eigen::Vector3d final_vrp_W = Eigen::Vector3d::Zero();   // held after the plan's end
  Eigen::Vector3d final_com_W = Eigen::Vector3d::Zero();   // CoM at the plan's end
};

// Planned state at one time, all in W.
struct VrpDcmState {
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();    // c [m]
  Eigen::Vector3d comd_W = Eigen::Vector3d::Zero();   // ċ [m/s]
  Eigen::Vector3d comdd_W = Eigen::Vector3d::Zero();  // c̈ [m/s²]
  Eigen::Vector3d dcm_W = Eigen::Vector3d::Zero();    // ξ [m]
  Eigen::Vector3d dcmd_W = Eigen::Vector3d::Zero();   // ξ̇ [m/s]
  Eigen::Vector3d vrp_W = Eigen::Vector3d::Zero();    // v [m]
};

// The VRP of the plan at time t_s: the reference ZMP line (as WalkingController's z_ideal) + Δz e_z.
// Allocation-free.
Eigen::Vector3d referenceVrpAt(const FootstepPlan& plan, double vrp_height_m, double t_s);

// Backward DCM plan over `plan` (which needs at least one phase), started at rest with the CoM on
// the initial VRP. Throws std::invalid_argument unless vrp_height_m > 0 and gravity_mps2 > 0.
VrpDcmPlan makeVrpDcmPlan(const FootstepPlan& plan, double vrp_height_m, double gravity_mps2 = kGravity_mps2);

// Restarts the plan at rest with the CoM at com_W [m, W] (ξ(0) = c(0), ξ̇(0) = 0): recomputes the
// first segment's cubic and the CoM at every boundary. Allocation-free.
void startVrpDcmPlan(VrpDcmPlan& plan, const Eigen::Vector3d& com_W);

// Closed-form state at t_s [s] (clamped below at 0; after the last segment the DCM rests on the
// final VRP and the CoM converges to it). Allocation-free.
VrpDcmState vrpDcmStateAt(const VrpDcmPlan& plan, double t_s);

// Where the planned contact force m (c̈ + g e_z), whose line passes through the CoM, meets the plane
// z = plane_z_W [m]: c_xy − (c_z − plane_z) c̈_xy / (c̈_z + g), with z = plane_z. It is the eCMP
// v − Δz e_z when the plane holds it (the stabilizer's ZMP reference on the contact surface).
// Requires c̈_z + g > 0 (asserted).
Eigen::Vector3d zmpOnPlane(const VrpDcmState& state, double plane_z_W, double gravity_mps2 = kGravity_mps2);

}  // namespace stairlab
