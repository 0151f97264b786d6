// Acceptance of the closed loop: HRP-4 in Bullet with the paper's controller and gains climbs the
// paper's staircase and others, walks on flat ground, stands and returns from a push, and runs are
// deterministic.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "runner/sim/ClosedLoop.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/replay/TraceTable.h"

namespace stairlab {
namespace {

std::string experiment(const std::string& name) { return std::string(STAIRLAB_SOURCE_DIR) + "/experiments/" + name; }

ClosedLoopMetrics run(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return runClosedLoop(closedLoopSetup(loadExperiment(experiment(name), overrides)));
}

void expectClimbed(const ClosedLoopMetrics& m) {
  EXPECT_EQ(m.fell, 0) << m.fall_reason << " at " << m.fall_time_s << " s";
  EXPECT_EQ(m.steps_completed, m.steps_planned);
  // Every step counted: each landing within the 3 cm tolerance relative to its stance sole; the
  // world-frame drift of the open-loop plan is at least the last landing's own miss, so positive.
  EXPECT_LT(m.landing_error_max_m, 0.03);
  EXPECT_GT(m.landing_drift_max_m, 0.0);
  EXPECT_EQ(m.feet_on_final_contacts, 1);
  // The last swing foot lands at the end of the last single support, plan duration minus the
  // final double support (0.6 s): within 10 % of the plan.
  EXPECT_NEAR(m.climb_time_s, m.plan_duration_s, 0.1 * m.plan_duration_s);
  EXPECT_EQ(m.qp_failures, 0);
  EXPECT_EQ(m.mpc_failures, 0);
}

TEST(ClosedLoop, PaperStaircaseWithPaperGainsIsClimbed) {
  const ClosedLoopMetrics m = run("paper-airbus-staircase.yaml");
  EXPECT_EQ(m.steps_planned, 10);  // both feet on each of the five treads
  expectClimbed(m);
  EXPECT_LT(m.foot_slip_max_m, 0.01);
  // The walking part (first swing to last touchdown) is a sub-range of the run: its RMS is
  // positive and cannot exceed the run's maximum error.
  EXPECT_GT(m.dcm_error_rms_walking_m, 0.0);
  EXPECT_LE(m.dcm_error_rms_walking_m, m.dcm_error_max_m);
  EXPECT_GT(m.zmp_error_rms_walking_m, 0.0);
  EXPECT_LE(m.zmp_error_rms_walking_m, m.zmp_error_max_m);
  // Its oscillation: some error above ~2 Hz, below the whole walking part's, a peak in the band.
  EXPECT_GT(m.dcm_error_hf_rms_m, 0.0);
  EXPECT_LT(m.dcm_error_hf_rms_m, m.dcm_error_rms_walking_m);
  EXPECT_GE(m.dcm_error_peak_hz, 1.0);
  EXPECT_LE(m.dcm_error_peak_hz, 25.0);
  EXPECT_GT(m.touchdown_force_peak_n, 0.0);
}

// Issue 18, the seed-13 failure as a regression. Noise seed 13 draws a gyro bias that, uncalibrated,
// tilts the attitude estimate by a few hundredths of a radian: the observer's DCM is then 5-7 cm off
// sideways, the right sole rolls onto its outer edge in a stair single support, the left foot hovers
// 2.5 cm above its tread, touchdown is never detected and the robot falls sideways (base_tilt).
// With the gyro calibrated at rest before the run (simulation.plant.sensors.gyro_calibration_s, as
// robots do) it climbs every step: no fall, every landing within 3 cm of its footstep relative to
// the stance sole. (Its soles drift 3.3 cm from the open-loop plan in the world, which no sensor of
// the robot sees, so feet_on_final_contacts, a world-frame check, is not asked here.)
TEST(ClosedLoop, NoiseSeed13ClimbsWithTheGyroCalibrated) {
  const ClosedLoopMetrics m = run("paper-airbus-staircase.yaml", {"simulation.noise_seed=13"});
  EXPECT_EQ(m.fell, 0) << m.fall_reason << " at " << m.fall_time_s << " s";
  EXPECT_EQ(m.steps_completed, m.steps_planned);
  EXPECT_LT(m.landing_error_max_m, 0.03);
  const ClosedLoopMetrics uncalibrated =
      run("paper-airbus-staircase.yaml", {"simulation.noise_seed=13", "simulation.plant.sensors.gyro_calibration_s=0"});
  EXPECT_TRUE(uncalibrated.fell == 1 || uncalibrated.steps_completed < uncalibrated.steps_planned);
}

// Issue 18: with the paper's code's swing height law (half_swing) and pelvis weight 100 the root
// link stays upright on stairs (it leaned back 0.46 rad with the text's weight 10 and the knots
// law): on the two-step staircase the commanded and the true base tilt stay under 0.15 rad
// (measured 0.10-0.12 rad on seeds 0-1, most of it roll in single support), and the touchdown
// force peak under 1.5x the robot's weight (373 N; 906 N with knots).
TEST(ClosedLoop, RootLinkStaysUprightOnTwoSteps) {
  ClosedLoopSetup setup = closedLoopSetup(loadExperiment(experiment("paper-airbus-staircase.yaml"), {"scene.num_steps=2"}));
  setup.trace_path = testing::TempDir() + "upright-trace.csv";
  const ClosedLoopMetrics m = runClosedLoop(setup);
  expectClimbed(m);
  EXPECT_LT(m.touchdown_force_peak_n, 1.5 * 373.0);
  const TraceTable trace = readTraceTable(setup.trace_path);
  EXPECT_GT(trace.rows(), 1000);
  const std::vector<double>& tilt = trace.column("base_tilt_rad");
  const std::vector<double>& commanded = trace.column("commanded_base_tilt_rad");
  const double max_tilt = *std::max_element(tilt.begin(), tilt.end());
  EXPECT_LT(max_tilt, 0.15);
  EXPECT_LT(*std::max_element(commanded.begin(), commanded.end()), 0.15);
  EXPECT_NEAR(m.base_tilt_max_rad, max_tilt, 1e-4);  // the stored lean is the trace's maximum (printed to 1e-5)
}

// Where the observer puts each landed sole (the swing sole at the end of its single support),
// replayed from a recorded run of the ideal plant, whose soles land within millimetres of the plan
// (feet_on_final_contacts above): the imu's yaw is the controller's, so the torso's turn against
// the feet does not swing the estimated foot about the stance sole (the default, the contacts'
// mean heading, puts the left landings up to 2.5 cm ahead).
TEST(ClosedLoop, ObserverSeesTheLandingsNearTheirContacts) {
  const ClosedLoopSetup setup = closedLoopSetup(
      loadExperiment(experiment("paper-airbus-staircase.yaml"),
                     {"simulation.plant.model=ideal", "stabilizer.walking.observer_yaw_from_model=true"}));
  const ClosedLoopRecording rec = recordControllerInputs(setup, 0.0);
  WalkingController controller(rec.model, rec.plan, rec.half_sitting, setup.gait, setup.stabilizer,
                               setup.control_period_s);
  controller.reset(rec.initial);
  GaitPhase previous = phaseAt(rec.plan, 0.0);
  double worst_m = 0.0;
  int landings = 0;
  for (const ControllerInput& input : rec.inputs) {
    const GaitPhase phase = phaseAt(rec.plan, controller.time());
    if (previous.kind == PhaseKind::kSingleSupport && phase.index != previous.index) {
      const FootWrenchEstimate& sole =
          previous.swing_foot == Foot::kLeft ? controller.observer().left : controller.observer().right;
      const Eigen::Vector3d miss = sole.X_W_sole.translation() - rec.plan.contacts[previous.swing_to_contact].pose_W.translation();
      worst_m = std::max(worst_m, miss.head<2>().norm());
      ++landings;
    }
    previous = phase;
    controller.step(input);
  }
  EXPECT_EQ(landings, 10);
  EXPECT_LT(worst_m, 0.008);  // measured 2.4 mm; the mean-heading yaw gave 25 mm
}

// A run that ends before the first swing has no walking part: its walking metrics are 0, while
// the whole-run metrics are measured.
TEST(ClosedLoop, RunWithoutSwingHasNoWalkingPart) {
  const ClosedLoopMetrics m = run("paper-airbus-staircase.yaml", {"simulation.duration_s=0.4"});
  EXPECT_EQ(m.fell, 0);
  EXPECT_GT(m.dcm_error_rms_m, 0.0);
  EXPECT_EQ(m.dcm_error_rms_walking_m, 0.0);
  EXPECT_EQ(m.zmp_error_rms_walking_m, 0.0);
  EXPECT_EQ(m.dcm_error_hf_rms_m, 0.0);  // no walking part: under the 1 s the oscillation needs
  EXPECT_EQ(m.dcm_error_peak_hz, 0.0);
  EXPECT_EQ(m.climb_time_s, 0.0);
}

// A controller tuned to one staircase is not the paper's controller: other stairs, same gains.
TEST(ClosedLoop, OtherStaircasesAreClimbedWithTheSameGains) {
  expectClimbed(run("paper-airbus-staircase.yaml", {"scene.num_steps=2", "scene.step_height_m=0.12", "scene.step_length_m=0.30"}));
  expectClimbed(run("paper-airbus-staircase.yaml", {"scene.num_steps=3", "scene.step_height_m=0.15"}));
}

// Issue 22, one override each. One foot per tread: the apex (two rises + the paper's clearance) and
// the single support (2.0 s) are derived; every step on a two-tread staircase.
TEST(ClosedLoop, OneFootPerTreadClimbsATwoTreadStaircase) {
  const ExperimentConfig c = loadExperiment(experiment("paper-airbus-staircase.yaml"),
                                            {"scene.num_steps=2", "gait.stair_mode=one_foot_per_tread"});
  EXPECT_EQ(c.gait.plan.single_support_s, 2.0);
  const ClosedLoopMetrics m = runClosedLoop(closedLoopSetup(c));
  EXPECT_EQ(m.steps_planned, 3);  // tread 1, tread 2, then the trailing foot beside it
  expectClimbed(m);
}

// Issue 22 §2: on 0.10 m rises the derived apex (0.255 m) is reached over 1.0 s, and the sole
// pitched toe-down about its centre lowered its toe into the floor during the takeoff: the robot
// rolled onto the swing toe and fell before the first step. The derived pivot (clear_edge, the
// point nearest the centre that keeps the toe off the floor) climbs.
TEST(ClosedLoop, OneFootPerTreadClimbsATwoTreadStaircaseOfLowRises) {
  const ExperimentConfig c = loadExperiment(experiment("paper-airbus-staircase.yaml"),
                                            {"scene.num_steps=2", "scene.step_height_m=0.10", "gait.stair_mode=one_foot_per_tread"});
  EXPECT_EQ(c.gait.swing.takeoff_pitch_pivot, "clear_edge");
  const ClosedLoopMetrics m = runClosedLoop(closedLoopSetup(c));
  EXPECT_EQ(m.steps_planned, 3);
  expectClimbed(m);
}

// 0.24 m rises: with the paper's plan (the derived high-rise keys put back) the stance shank
// touches riser 2's nosing as the weight comes onto tread 1; with the derived plan no body touches
// the stairs on the default noise seed, and every step lands within 3 cm (with the torso lean on
// noise seeds 0-9 too: the report of branch stance).
TEST(ClosedLoop, HighRisePlanKeepsTheShankOffTheNosingAt24cm) {
  const ClosedLoopMetrics derived = run("paper-airbus-staircase.yaml", {"scene.step_height_m=0.24"});
  EXPECT_EQ(derived.fell, 0) << derived.fall_reason << " at " << derived.fall_time_s << " s";
  EXPECT_EQ(derived.steps_completed, derived.steps_planned);
  EXPECT_LT(derived.landing_error_max_m, 0.03);
  const ClosedLoopMetrics paper = run("paper-airbus-staircase.yaml",
                                      {"scene.step_height_m=0.24", "gait.com_lift_before_s=0.3", "gait.com_lift_after_s=0.6",
                                       "gait.com_height_m=0.78", "gait.tread_setback_m=0", "gait.trailing_tread_setback_m=0",
                                       "stabilizer.walking.chest_pitch_rad=0.2"});
  EXPECT_EQ(paper.fell, 1);
  EXPECT_EQ(paper.fall_reason.rfind("body_contact:R_KNEE_P_LINK", 0), 0u) << paper.fall_reason;
  EXPECT_LT(paper.fall_time_s, 2.5);
}

// Issue 22 §1, cheap: three 0.24 m rises (the third tread the landing) at the paper's timing with
// the derived plan, one override more than the paper's experiment. Every step, no body contact,
// and the shanks' collision shapes stay off the stairs (min_shank_clearance_m, from the URDF
// geometry and the stair blocks: 2.6 cm on the default noise seed with the torso lean, 1.1 cm with
// the plan before it (chest 0.2 rad, CoM 0.80 m), at the weight transfer onto tread 2 with riser
// 3's nosing ahead; the swinging shank passes further away).
TEST(ClosedLoop, ThreeRisesOf24cmWithoutBodyContact) {
  const ClosedLoopMetrics m = run("paper-airbus-staircase.yaml", {"scene.step_height_m=0.24", "scene.num_steps=3"});
  EXPECT_EQ(m.fell, 0) << m.fall_reason << " at " << m.fall_time_s << " s";
  EXPECT_EQ(m.steps_planned, 6);
  EXPECT_EQ(m.steps_completed, 6);
  EXPECT_LT(m.landing_error_max_m, 0.03);
  EXPECT_GT(m.min_shank_clearance_m, 0.0) << "at " << m.min_shank_clearance_time_s << " s";
  EXPECT_EQ(m.min_shank_clearance_tread, 3);
  EXPECT_GT(m.min_swing_shank_clearance_m, m.min_shank_clearance_m) << "the stance shank comes closest";
  // The knees against HRP-4's URDF velocity limit (knee_velocity_limit_rad_s): the IK commands at
  // most 0.95 of it, the servos overshoot a little.
  EXPECT_EQ(m.knee_velocity_limit_rad_s, 2.61799387799);
  EXPECT_GT(m.max_knee_velocity_rad_s, 0.5 * m.knee_velocity_limit_rad_s);
  EXPECT_LT(m.max_knee_velocity_rad_s, 1.1 * m.knee_velocity_limit_rad_s);
}

// The flat walk with the paper's laws: every step on the ideal plant; on the realistic plant
// (the default) no fall, and at most one landing beyond 3 cm of its footstep (measured on seeds
// 0-3: 9, 10, 10, 9 of 10, the two misses 3.3 and 4.0 cm short; the ankle bushes tilt the robot
// about the stance sole, see docs/simulation.md).
TEST(ClosedLoop, FlatWalkDoesNotFall) {
  const ClosedLoopMetrics ideal = run("flat-walk.yaml", {"simulation.plant.model=ideal"});
  EXPECT_EQ(ideal.fell, 0) << ideal.fall_reason;
  EXPECT_EQ(ideal.steps_completed, ideal.steps_planned);
  const ClosedLoopMetrics m = run("flat-walk.yaml");
  EXPECT_EQ(m.fell, 0) << m.fall_reason;
  EXPECT_GE(m.steps_completed, m.steps_planned - 1);
}

TEST(ClosedLoop, SameFileTwiceGivesBitIdenticalMetrics) {
  const ClosedLoopMetrics a = run("paper-fig4-com-admittance.yaml");
  const ClosedLoopMetrics b = run("paper-fig4-com-admittance.yaml");
  EXPECT_EQ(a.fell, b.fell);
  EXPECT_EQ(a.steps_completed, b.steps_completed);
  EXPECT_EQ(a.climb_time_s, b.climb_time_s);
  EXPECT_EQ(a.dcm_error_rms_m, b.dcm_error_rms_m);
  EXPECT_EQ(a.dcm_error_max_m, b.dcm_error_max_m);
  EXPECT_EQ(a.dcm_error_hf_rms_m, b.dcm_error_hf_rms_m);
  EXPECT_EQ(a.dcm_error_peak_hz, b.dcm_error_peak_hz);
  EXPECT_EQ(a.zmp_error_rms_m, b.zmp_error_rms_m);
  EXPECT_EQ(a.zmp_offset_rms_m, b.zmp_offset_rms_m);
  EXPECT_EQ(a.com_error_rms_m, b.com_error_rms_m);
  EXPECT_EQ(a.foot_slip_max_m, b.foot_slip_max_m);
  EXPECT_EQ(a.max_knee_torque_nm, b.max_knee_torque_nm);
  EXPECT_EQ(a.peak_mech_power_w, b.peak_mech_power_w);
}

// The standing-push experiment (gait.footsteps: stand) on the realistic plant, shortened; with its
// trace's sagittal DCM error e_x = xi_m - xi_d (observer minus pattern), one value per cycle.
struct StandRun {
  ClosedLoopMetrics metrics;
  std::vector<double> time_s, error_x_m;
};

StandRun stand(const std::vector<std::string>& overrides) {
  ClosedLoopSetup setup = closedLoopSetup(loadExperiment(experiment("phenomena-standing-push.yaml"), overrides));
  EXPECT_EQ(setup.plant.model, PlantModel::kRealistic);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "stairlab-closed-loop-stand";
  std::filesystem::create_directories(dir);
  setup.trace_path = (dir / "trace.csv").string();
  StandRun run{runClosedLoop(setup), {}, {}};
  const TraceTable trace = readTraceTable(setup.trace_path);
  run.time_s = trace.column("time_s");
  const std::vector<double>& measured = trace.column("dcm_x_m");
  const std::vector<double>& ref = trace.column("dcm_ref_x_m");
  for (int i = 0; i < trace.rows(); ++i) run.error_x_m.push_back(measured[i] - ref[i]);
  return run;
}

// Standing without a push, 3 s: no step planned (so none missed, the stand "climbs" its zero
// steps), no fall, the feet where they started, and the DCM error of the realistic plant's drift
// (sensor biases, ankle bushes) only: measured 9.4 mm at most (its start, the observer settling),
// 5 mm RMS.
TEST(ClosedLoop, StandWithoutPushStaysUpWithSmallDcmError) {
  const ClosedLoopMetrics m = stand({"simulation.duration_s=3", "simulation.plant.pushes.0.force_x_n=0"}).metrics;
  EXPECT_EQ(m.fell, 0) << m.fall_reason << " at " << m.fall_time_s << " s";
  EXPECT_EQ(m.steps_planned, 0);
  EXPECT_EQ(m.steps_completed, 0);
  EXPECT_EQ(m.feet_on_final_contacts, 1);
  EXPECT_LT(m.foot_slip_max_m, 0.001);
  EXPECT_LT(m.dcm_error_max_m, 0.02);
  EXPECT_LT(m.dcm_error_rms_m, 0.01);
  EXPECT_EQ(m.dcm_error_rms_walking_m, 0.0);  // no swing, no walking part
  EXPECT_EQ(m.qp_failures, 0);
  EXPECT_EQ(m.mpc_failures, 0);
  EXPECT_TRUE(std::isfinite(m.zmp_error_rms_m) && std::isfinite(m.com_error_rms_m));
}

// Pushed forward at the torso (60 N for 0.1 s at t = 1 s), 3 s: e_x, less its pre-push mean,
// peaks forward within 0.5 s of the push (measured 5 cm, five times the unpushed error) and has
// decayed to a quarter of that peak over the run's last 0.5 s (measured under a tenth); no fall.
TEST(ClosedLoop, PushedStandReturns) {
  constexpr double kPushTime_s = 1.0;
  const StandRun run = stand({"simulation.duration_s=3", "simulation.plant.pushes.0.time_s=1"});
  EXPECT_EQ(run.metrics.fell, 0) << run.metrics.fall_reason << " at " << run.metrics.fall_time_s << " s";
  double before = 0.0, peak = 0.0, last = 0.0;
  int n_before = 0;
  for (size_t i = 0; i < run.time_s.size(); ++i) {
    if (run.time_s[i] >= kPushTime_s) break;
    before += run.error_x_m[i];
    ++n_before;
  }
  ASSERT_GT(n_before, 0);
  before /= n_before;
  const double end_s = run.time_s.back();
  for (size_t i = 0; i < run.time_s.size(); ++i) {
    const double e = run.error_x_m[i] - before, t = run.time_s[i];
    if (t >= kPushTime_s && t < kPushTime_s + 0.5) peak = std::max(peak, e);
    if (t > end_s - 0.5) last = std::max(last, std::abs(e));
  }
  EXPECT_GT(end_s, 2.9);
  EXPECT_GT(peak, 0.02);
  EXPECT_LT(last, 0.25 * peak) << "peak " << peak << " m";
}

// Feedforward only (every stabilizer gain zero) on the paper's staircase: measured to fall; the
// fall must end the run as a result, with its time and reason, and finite metrics.
TEST(ClosedLoop, ZeroStabilizerGainsGiveAValidResult) {
  const ClosedLoopMetrics m =
      run("paper-airbus-staircase.yaml", {"stabilizer.dcm.kp=0", "stabilizer.dcm.ki=0", "stabilizer.dcm.kz=0",
                                          "stabilizer.admittance.cop_x=0", "stabilizer.admittance.cop_y=0",
                                          "stabilizer.admittance.dfz=0", "stabilizer.admittance.com_x=0",
                                          "stabilizer.admittance.com_y=0"});
  EXPECT_EQ(m.fell, 1);
  EXPECT_GT(m.fall_time_s, 0.0);
  EXPECT_LT(m.fall_time_s, m.plan_duration_s + 2.0);
  EXPECT_FALSE(m.fall_reason.empty());
  EXPECT_TRUE(std::isfinite(m.dcm_error_rms_m));
  EXPECT_LT(m.steps_completed, m.steps_planned);
}

}  // namespace
}  // namespace stairlab
