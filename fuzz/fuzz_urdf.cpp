// libFuzzer target: the URDF loader (stabilizer/RobotModel.h, parseRobotModel) on arbitrary XML,
// then what the experiment loader does with a model (runner/experiment/ExperimentValidation.cpp,
// modelFacts): forward kinematics at the zero posture, the centre of mass and every frame's pose.
// Contract: a model, or std::runtime_error with a message (RobotModel.h).
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz/FuzzSupport.h"
#include "stabilizer/Kinematics.h"
#include "stabilizer/RobotModel.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace stairlab;
  const std::string xml = fuzz::bytesOf(data, size);
  RobotModel model;
  if (!fuzz::expectOnly<std::runtime_error>([&] { model = parseRobotModel(xml, "fuzz.urdf"); })) return 0;
  fuzz::expectOnly<fuzz::NeverThrown>([&] {
    KinematicsData kinematics(model);
    forwardKinematics(model, Configuration(model), kinematics);
    (void)centerOfMass(kinematics);
    for (int f = 0; f < static_cast<int>(model.frames.size()); ++f) (void)framePose(model, kinematics, f);
  });
  return 0;
}
