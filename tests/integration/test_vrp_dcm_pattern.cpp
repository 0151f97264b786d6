// The height-aware pattern (gait.pattern: dcm_vrp, stabilizer/VrpDcmPlan) in the closed loop: HRP-4
// in Bullet (realistic plant, 1 kHz) climbs the paper's staircase with the paper's experiment file
// and that one override, and a bad pattern name is refused naming its key.
#include <gtest/gtest.h>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/sim/ClosedLoop.h"

namespace stairlab {
namespace {

const std::string kAirbus = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-airbus-staircase.yaml";

TEST(VrpDcmPattern, PaperStaircaseIsClimbed) {
  const ExperimentConfig config = loadExperiment(kAirbus, {"gait.pattern=dcm_vrp"});
  ASSERT_EQ(config.gait.pattern, "dcm_vrp");
  const ClosedLoopMetrics m = runClosedLoop(closedLoopSetup(config));
  EXPECT_EQ(m.fell, 0) << m.fall_reason << " at " << m.fall_time_s << " s";
  EXPECT_EQ(m.steps_planned, 10);
  EXPECT_EQ(m.steps_completed, m.steps_planned);
  EXPECT_LT(m.landing_error_max_m, 0.03);
  EXPECT_EQ(m.feet_on_final_contacts, 1);
  EXPECT_EQ(m.qp_failures, 0);
  // The DCM is tracked: below 3 cm RMS (the LIPM pattern's is under 1 cm here; README findings).
  EXPECT_GT(m.dcm_error_rms_m, 0.0);
  EXPECT_LT(m.dcm_error_rms_m, 0.03);
}

TEST(VrpDcmPattern, UnknownPatternIsRefusedNamingTheKey) {
  try {
    loadExperiment(kAirbus, {"gait.pattern=spline"});
    FAIL() << "accepted gait.pattern=spline";
  } catch (const YamlConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'gait.pattern'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lipm_mpc"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stairlab
