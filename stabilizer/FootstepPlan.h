// Footstep plan (a sequence of contacts alternating feet) and its phase timing: initial double
// support, then single support / double support per step, then final double support. Also the
// pressure-ratio ramp rho of the wrench distribution (paper, Sec. II-C, cost (qp-cost-3)).
#pragma once

#include <string_view>
#include <vector>

#include "stabilizer/Contact.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

enum class StairMode {
  kBothFeetPerTread,  // paper's mode (ii): both feet land on each tread, double support on each
  kOneFootPerTread,   // paper's mode (iii): one foot per tread, alternating (not done in the paper)
};

const char* toString(StairMode mode);  // "both_feet_per_tread" / "one_foot_per_tread"
// Parses the names above; returns false (and leaves `mode` unchanged) on anything else.
bool parse(std::string_view text, StairMode& mode);

struct GaitConfig {
  double single_support_s = 1.4;          // paper, Sec. IV-B
  double double_support_s = 0.2;          // between two single supports; paper, Sec. IV-B
  double initial_double_support_s = 0.6;  // before the first step (controller-facts)
  double final_double_support_s = 0.6;    // after the last step (controller-facts)
  double swing_height_m = 0.24;           // swing apex above the lower contact; paper, Sec. IV-B
  double com_height_m = 0.78;             // LIPM height h above the support surface
  double foot_spacing_m = 0.18;           // lateral distance between the two sole centres
  StairMode stair_mode = StairMode::kBothFeetPerTread;
  // Stair plans: the first foot on each tread (with one foot per tread, every foot) lands this
  // far behind the tread centre, so that its stance shank, bent forward as the weight comes onto
  // the higher tread while the trailing foot is still a rise below, stays off the next nosing (the
  // heel overhangs the tread's edge by setback - (run - sole length) / 2). 0: the centre (the paper).
  double tread_setback_m = 0.0;
  // Both feet per tread: the second foot on each tread (it joins the first) this far behind the
  // tread centre. The weight comes onto it with the other foot beside it, its shank far from the
  // next nosing; kept apart so that it need not overhang the edge.
  double trailing_tread_setback_m = 0.0;
  double step_length_m = 0.2;             // flat plans: x distance between successive footsteps
  int num_flat_steps = 10;                // flat plans: number of steps (swings), project choice
  // Foot that swings first. Right, as in the paper's code (its takeoff pitch is given for the
  // right foot), so the left foot supports the first single support.
  Foot first_swing_foot = Foot::kRight;
};

template <class V>
void visitFields(GaitConfig& c, V&& v) {
  v("single_support_s", c.single_support_s, FieldInfo{"s", positive(10.0), "duration of a single support"});
  v("double_support_s", c.double_support_s, FieldInfo{"s", positive(10.0), "duration of a double support between steps"});
  v("initial_double_support_s", c.initial_double_support_s, FieldInfo{"s", positive(10.0), "double support before the first step"});
  v("final_double_support_s", c.final_double_support_s, FieldInfo{"s", positive(10.0), "double support after the last step"});
  v("swing_height_m", c.swing_height_m, FieldInfo{"m", positive(1.0), "swing foot apex above the lower of its two contacts"});
  v("com_height_m", c.com_height_m, FieldInfo{"m", positive(2.0), "LIPM height h of the CoM above the support surface"});
  v("foot_spacing_m", c.foot_spacing_m, FieldInfo{"m", positive(1.0), "lateral distance between the two sole centres"});
  v("stair_mode", c.stair_mode, FieldInfo{"", anyValue(), "stair plan: both feet on each tread, or one foot per tread"});
  v("tread_setback_m", c.tread_setback_m,
    FieldInfo{"m", interval(0.0, 0.1),
              "stair plans: the first foot on each tread (every foot with one foot per tread) this far behind the tread centre (the heel may overhang the edge)"});
  v("trailing_tread_setback_m", c.trailing_tread_setback_m,
    FieldInfo{"m", interval(0.0, 0.1), "both feet per tread: the second foot on each tread this far behind the tread centre"});
  // `scene.step_length_m` is the stair run.
  v("flat_step_length_m", c.step_length_m, FieldInfo{"m", interval(-1.0, 1.0), "flat plans: x distance between successive footsteps"});
  v("num_flat_steps", c.num_flat_steps, FieldInfo{"1", interval(2, 1000), "flat plans: number of steps (swings)"});
  v("first_swing_foot", c.first_swing_foot, FieldInfo{"", anyValue(), "foot that swings first"});
}

// The staircase, described once: the scene builds its blocks from it (runner/sim), the plan its
// footsteps, the metrics the surface under the robot. It ascends along +x of W from the ground
// (tread 0, z = 0): tread k = 1..num_steps has its top at z = k * step_height_m and its front edge
// (riser) at x = riserX(k) = first_riser_x_m + (k - 1) * step_length_m; it is step_length_m deep,
// except the last one, the top landing, landing_length_m deep. Defaults: the Airbus staircase of
// the paper (Sec. IV-A): 5 steps, 24 cm run, 18.5 cm rise, first riser 12 cm ahead of the origin.
struct StairGeometry {
  int num_steps = 5;
  double step_height_m = 0.185;
  double step_length_m = 0.24;
  double step_width_m = 1.0;
  double first_riser_x_m = 0.12;
  double landing_length_m = 1.0;
};

// Scene keys (`scene.num_steps`, ...): the staircase is part of the scene.
template <class V>
void visitFields(StairGeometry& c, V&& v) {
  v("num_steps", c.num_steps, FieldInfo{"1", interval(0, 100), "treads above the ground, the last one being the landing"});
  v("step_height_m", c.step_height_m, FieldInfo{"m", nonNegative(0.5), "rise of every step"});
  v("step_length_m", c.step_length_m, FieldInfo{"m", aboveUpTo(0.05, 2.0), "run (tread depth) of every step but the landing"});
  v("step_width_m", c.step_width_m, FieldInfo{"m", aboveUpTo(0.3, 100.0), "lateral extent of the staircase"});
  v("first_riser_x_m", c.first_riser_x_m, FieldInfo{"m", interval(-100.0, 100.0), "x of the first riser (the robot starts near x = 0)"});
  v("landing_length_m", c.landing_length_m, FieldInfo{"m", aboveUpTo(0.3, 100.0), "depth of the top tread"});
}

// Feet start this far behind the first riser (sole centres) [m]: 4 cm behind the origin on the
// Airbus staircase (controller-facts).
constexpr double kStairStartSetback_m = 0.16;

// x of the riser under the front edge of tread k = 1..num_steps [m, W].
double riserX(const StairGeometry& stairs, int tread);
// z of the top of tread k = 0..num_steps (0 = ground) [m, W].
double treadHeight(const StairGeometry& stairs, int tread);
// Height of the walking surface at x [m, W]: 0 on the ground before the stairs and past the landing.
double surfaceHeightAt(const StairGeometry& stairs, double x_m);
// Largest rise a swing foot climbs [m]: one rise, or two in mode (iii) (one foot per tread).
double largestSwingRise(const StairGeometry& stairs, const GaitConfig& gait);
// The paper's swing clearance: its 0.24 m apex over its 0.185 m rise [m].
constexpr double kSwingClearance_m = 0.055;
// Swing apex a staircase asks for when the user gives none [m]: largestSwingRise +
// kSwingClearance_m (0.24 m on the paper's staircase, 0.425 m with one foot per tread).
double stairSwingHeight(const StairGeometry& stairs, const GaitConfig& gait);

// contacts[0] and contacts[1] are the initial contacts: contacts[0] is the foot that swings first.
// Step i = 1..numSteps() swings that foot from contacts[i - 1] to contacts[i + 1] while standing
// on contacts[i]; consecutive contacts therefore belong to alternating feet.
// phase_end_s[k] is the end time [s] of phase k (k = 0: initial double support; odd k = 2i - 1:
// single support of step i; even k = 2i, 0 < k < 2 numSteps(): double support after step i;
// k = 2 numSteps(): final double support). Build with makePlan() so the table matches.
// A plan without steps (two contacts, a stand) has one phase, its initial double support, which
// is also its last: the robot stands on both feet evenly, rho = 0.5 (pressureRatio) and the ZMP
// reference at the soles' midpoint, for as long as the run lasts.
struct FootstepPlan {
  std::vector<Contact> contacts;
  GaitConfig gait;
  std::vector<double> phase_end_s;

  int numSteps() const { return static_cast<int>(contacts.size()) - 2; }
  int numPhases() const { return static_cast<int>(phase_end_s.size()); }
  double duration_s() const { return phase_end_s.empty() ? 0.0 : phase_end_s.back(); }
};

// Plan over the given contacts with the timing of `gait` (two contacts: a plan without steps, of
// one initial double support). Throws std::invalid_argument if fewer than 2 contacts are given,
// consecutive contacts do not alternate feet, or a duration is not positive and finite.
FootstepPlan makePlan(std::vector<Contact> contacts, const GaitConfig& gait);

// Stair plan (W as in StairGeometry), feet at y = +-foot_spacing_m / 2 (left at +y), soles flat,
// starting kStairStartSetback_m behind the first riser, landing at the middle of each tread.
// kBothFeetPerTread: both feet on each tread, first_swing_foot leading: 2 num_steps steps.
// kOneFootPerTread: feet alternate treads, then the trailing foot joins the leading one on the
// top landing: num_steps + 1 steps. Throws std::invalid_argument on a non-positive geometry or if
// swing_height_m does not exceed largestSwingRise.
FootstepPlan makeStairPlan(const StairGeometry& stairs, const GaitConfig& gait);

// Flat plan on z = 0 along +x from x = 0: step k = 1..num_steps - 1 lands at x = k step_length_m,
// the last step lands beside the previous footstep, so the plan ends feet side by side. Throws
// std::invalid_argument for num_steps < 2 or a non-finite step length.
FootstepPlan makeFlatPlan(int num_steps, double step_length_m, const GaitConfig& gait);

// Standing plan: no step, the feet side by side on z = 0 at x = 0 (the flat plan's two initial
// contacts), one initial double support of initial_double_support_s that the run never leaves.
FootstepPlan makeStandPlan(const GaitConfig& gait);

enum class PhaseKind { kInitialDoubleSupport, kSingleSupport, kDoubleSupport, kFinalDoubleSupport };

const char* toString(PhaseKind kind);

// Where the plan is at one time. Contact fields are indices into plan.contacts, -1 when absent.
struct GaitPhase {
  PhaseKind kind = PhaseKind::kInitialDoubleSupport;
  int index = 0;          // k in FootstepPlan::phase_end_s
  int step = 0;           // single support: its step i; double support: step just ended (0 initially)
  double start_s = 0.0;   // phase start time [s]
  double end_s = 0.0;     // phase end time [s]
  double progress = 0.0;  // (t - start) / (end - start), clamped to [0, 1]
  int left_contact = -1;  // contact of the left foot; -1 while the left foot swings
  int right_contact = -1;
  int support_contact = -1;     // single support: stance contact
  int swing_from_contact = -1;  // single support: takeoff contact of the swing foot
  int swing_to_contact = -1;    // single support: landing contact of the swing foot
  Foot swing_foot = Foot::kRight;   // single support only
  Foot support_foot = Foot::kLeft;  // single support only
};

// Phase at time t_s [s] since the plan's start. Phases are half-open [start, end): at a boundary
// the later phase is returned with progress 0. Times before 0 give the initial double support at
// progress 0, times at or past the end the final double support at progress 1. Allocation-free.
GaitPhase phaseAt(const FootstepPlan& plan, double t_s);

// Linear ramp of a double support: rho_init at progress 0 to 1 - rho_init at progress 1
// (paper, Sec. II-C: rho_init in {0, 1}). progress is clamped to [0, 1].
double pressureRatioRamp(double rho_init, double progress);

// Pressure ratio rho = f_left / (f_left + f_right) that cost (qp-cost-3) asks for:
// single support: 1 on the left foot, 0 on the right; double support between steps:
// pressureRatioRamp from the foot that supported the previous step; initial double support:
// 0.5 (standing evenly) to the first support foot, 0.5 throughout in a plan without steps; final
// double support: last support foot to 0.5. The 0.5 ends are this project's choice (the paper
// only specifies between-step ramps).
double pressureRatio(const FootstepPlan& plan, const GaitPhase& phase);

}  // namespace stairlab
