// Every gain and setting of the walking controller, grouped as in experiment files
// (`stabilizer.dcm.kp`, `stabilizer.admittance.com_x`, ...). Defaults are the paper's numbers.
#pragma once

#include <string>

#include "stabilizer/Admittance.h"
#include "stabilizer/ComHeightPlan.h"
#include "stabilizer/DcmFeedback.h"
#include "stabilizer/DcmObserver.h"
#include "stabilizer/FootstepPlan.h"
#include "stabilizer/ModelPredictiveControl.h"
#include "stabilizer/Pendulum.h"
#include "stabilizer/SwingFootTrajectory.h"
#include "stabilizer/TouchdownDetector.h"
#include "stabilizer/WholeBodyIk.h"
#include "stabilizer/WrenchDistribution.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

// Settings of the controller step itself.
struct WalkingConfig {
  double chest_pitch_rad = 0.2;                  // chest task target (controller-facts: 0.2 on stairs, 0.1 walking)
  double com_admittance_offset_limit_m = 0.05;   // bound on the integrated CoM admittance shift (x, y)
  // Yaw given to the observer's imu frame: false, the planned contacts' mean heading; true, the IK
  // model's imu yaw (controller-facts: "the controller's yaw"). Off by default: measured better
  // DCM tracking but fewer steps within 3 cm (README, "Landing drift").
  bool observer_yaw_from_model = false;
  // Landed contacts take the horizontal sole position the observer measured at touchdown (the IK's
  // model keeps its own frame, offset by modelOffset()); off: contacts stay at the plan.
  bool reanchor_landings = false;
};

template <class V>
void visitFields(WalkingConfig& c, V&& v) {
  v("chest_pitch_rad", c.chest_pitch_rad, FieldInfo{"rad", interval(-0.5, 0.5), "pitch of the chest task target"});
  v("com_admittance_offset_limit_m", c.com_admittance_offset_limit_m,
    FieldInfo{"m", nonNegative(0.5), "bound on the integrated CoM admittance shift in x and y"});
  v("observer_yaw_from_model", c.observer_yaw_from_model,
    FieldInfo{"", Domain{}, "observer's imu yaw from the IK model (true) or the planned contacts' mean heading"});
  v("reanchor_landings", c.reanchor_landings,
    FieldInfo{"", Domain{}, "landed contacts take the horizontal sole position measured at touchdown"});
}

struct StabilizerConfig {
  DcmFeedbackConfig dcm;
  AdmittanceConfig admittance;
  WrenchDistributionConfig wrench;
  MpcConfig mpc;
  IkConfig ik;
  DcmObserverConfig observer;
  WalkingConfig walking;
  TouchdownConfig touchdown;
};

template <class V>
void visitFields(StabilizerConfig& c, V&& v) {
  v("dcm", c.dcm);
  v("admittance", c.admittance);
  v("wrench", c.wrench);
  v("mpc", c.mpc);
  v("ik", c.ik);
  v("observer", c.observer);
  v("walking", c.walking);
  v("touchdown", c.touchdown);
}

// The walking pattern: footstep timing, swing-foot shape and CoM height profile.
struct GaitSection {
  std::string footsteps = "stairs";  // "stairs": from the scene's staircase; "flat": num_flat_steps of step_length_m; "stand": none
  // "lipm_mpc": the paper's LIPM MPC with the delayed CoM lift (ComHeightPlan); "dcm_vrp": the 3-D
  // DCM with a VRP Δz = com_height_m above the contacts (VrpDcmPlan), the paper's future work.
  std::string pattern = "lipm_mpc";
  GaitConfig plan;
  SwingFootConfig swing;
  ComLiftConfig com_lift;
};

template <class V>
void visitFields(GaitSection& c, V&& v) {
  // Flat: `gait.single_support_s`, `gait.swing_height_m`, ...
  v("footsteps", c.footsteps,
    FieldInfo{"", oneOf("stairs|flat|stand"),
              "'stairs': on the scene's staircase; 'flat': num_flat_steps of flat_step_length_m; 'stand': no step, both "
              "feet at x = 0 with the ZMP and DCM references at their midpoint for the whole run"});
  v("pattern", c.pattern,
    FieldInfo{"", oneOf("lipm_mpc|dcm_vrp"),
              "walking pattern: 'lipm_mpc', the paper's LIPM MPC with the delayed CoM lift; 'dcm_vrp', the 3-D DCM "
              "with a virtual repellent point com_height_m above the contacts (CoM height from its dynamics)"});
  visitFields(c.plan, v);
  visitFields(c.swing, v);
  visitFields(c.com_lift, v);
}

}  // namespace stairlab
