// Validation of a resolved experiment, driven by the field lists: every leaf against its FieldInfo
// domain, names against the robot model (frames, joints) and the file system, then the cross-field
// rules, each written once below and naming the key to change. The footstep plan is built and the
// model loaded (once per URDF path, cached), so that `--dry-run` refuses what a run would.
#pragma once

#include <map>
#include <memory>
#include <set>
#include <string>

#include "runner/experiment/ExperimentConfig.h"
#include "stabilizer/RobotModel.h"

namespace stairlab {

// Where each key's value came from, for messages, and how specific that source is: when a rule
// involves two keys, it names the one set by the most specific source (command line, then the
// experiment file, then the scene file, then the defaults).
class KeySources {
 public:
  virtual ~KeySources() = default;
  virtual std::string of(const std::string& key) const = 0;
  virtual int rank(const std::string& key) const = 0;  // higher: more specific
  // Whether a file or the command line set the key (false: its default). Sources that cannot
  // tell say true, so that nothing is derived over a value a user may have written.
  virtual bool userSet(const std::string&) const { return true; }
};

// Every key from one source (e.g. "command line").
class SingleSource : public KeySources {
 public:
  explicit SingleSource(std::string source) : source_(std::move(source)) {}
  std::string of(const std::string&) const override { return source_; }
  int rank(const std::string&) const override { return 0; }

 private:
  std::string source_;
};

// What validation needs from a robot model, computed once per URDF path.
struct ModelFacts {
  std::shared_ptr<const RobotModel> model;
  // With every joint at 0 (HRP-4: legs straight) and the root at W's origin: the CoM height and
  // each frame's height [m, W]. Their difference for a sole frame is the highest CoM the legs reach.
  double com_z0_W = 0.0;
  std::map<std::string, double> frame_z0_W;
  std::set<std::string> joints;
};

// The facts of the model at `urdf_path`, loaded on first use (thread-safe). Throws
// YamlConfigError naming `source` and robot.urdf when the file cannot be read as a model.
const ModelFacts& modelFacts(const std::string& urdf_path, const std::string& source);

// Domains of every leaf, then what the gait derives from the scene (deriveFromScene, its lines in
// config.derived), then names, then rules. Throws YamlConfigError
// "SOURCE: key 'a.b': expected ..., got ...".
void validateExperiment(ExperimentConfig& config, const KeySources& sources);

// The cross-field rules alone (leaves already in their domains, names already checked): cheap
// enough to run per sweep point.
void checkRules(const ExperimentConfig& config, const KeySources& sources);

}  // namespace stairlab
