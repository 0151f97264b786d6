// HRP-4's half-sitting (assets/hrp4/half_sitting.yaml) for tests and benchmarks that link only the
// stabilizer library (the YAML reader lives in runner/): the file's "NAME: rad" lines, '#' comments.
#pragma once

#include <fstream>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "stabilizer/RobotModel.h"

namespace stairlab::test_support {

inline const std::string kHalfSittingPath = std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/half_sitting.yaml";

// Joint angles in model order. Throws std::runtime_error on a missing file, an unknown joint or a
// joint the file lacks.
inline Eigen::VectorXd readHalfSitting(const RobotModel& model) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.numJoints());
  std::ifstream in(kHalfSittingPath);
  if (!in) throw std::runtime_error(kHalfSittingPath + ": cannot open");
  std::string line;
  int found = 0;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find('#'));
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string name = line.substr(0, colon);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    const int j = model.jointIndex(name);
    if (j < 0) throw std::runtime_error(kHalfSittingPath + ": unknown joint '" + name + "'");
    q[j] = std::stod(line.substr(colon + 1));
    ++found;
  }
  if (found != model.numJoints()) throw std::runtime_error(kHalfSittingPath + ": some joints are missing");
  return q;
}

}  // namespace stairlab::test_support
