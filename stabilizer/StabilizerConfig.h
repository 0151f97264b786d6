// Every gain and setting of the walking controller, grouped as in experiment files
// (`stabilizer.dcm.kp`, `stabilizer.admittance.com_x`, ...). Defaults are the paper's numbers.
#pragma once

#include <string>

#include "stabilizer/Admittance.h"
#include "stabilizer/DcmFeedback.h"
#include "stabilizer/FootstepPlan.h"
#include "stabilizer/ModelPredictiveControl.h"
#include "stabilizer/Pendulum.h"
#include "stabilizer/SwingFootTrajectory.h"
#include "stabilizer/WrenchDistribution.h"

namespace stairlab {

struct StabilizerConfig {
  DcmFeedbackConfig dcm;
  AdmittanceConfig admittance;
  WrenchDistributionConfig wrench;
  MpcConfig mpc;
};

template <class V>
void visitFields(StabilizerConfig& c, V&& v) {
  v("dcm", c.dcm);
  v("admittance", c.admittance);
  v("wrench", c.wrench);
  v("mpc", c.mpc);
}

// The walking pattern: footstep timing, swing-foot shape and CoM height profile.
struct GaitSection {
  std::string footsteps = "stairs";  // "stairs": from the scene's staircase; "flat": num_flat_steps of step_length_m
  GaitConfig plan;
  SwingFootConfig swing;
  ComLiftConfig com_lift;
};

template <class V>
void visitFields(GaitSection& c, V&& v) {
  // Flat: `gait.single_support_s`, `gait.swing_height_m`, ...
  v("footsteps", c.footsteps);
  visitFields(c.plan, v);
  visitFields(c.swing, v);
  visitFields(c.com_lift, v);
}

}  // namespace stairlab
