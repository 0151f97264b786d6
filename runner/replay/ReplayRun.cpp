#include "runner/replay/ReplayRun.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <new>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "runner/experiment/BoundedYaml.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/HalfSitting.h"

namespace stairlab {
namespace {

bool endsWith(const std::string& text, const std::string& end) {
  return text.size() >= end.size() && text.compare(text.size() - end.size(), end.size(), end) == 0;
}

// The experiment the run's JSON holds: every "params" leaf set on the defaults.
ExperimentConfig experimentOfRun(const YAML::Node& params, const std::string& path) {
  ExperimentConfig config;
  for (const auto& item : params) {
    const std::string key = item.first.as<std::string>();
    const int index = parameterIndex(key);
    if (index < 0) continue;  // a key of another version: replay needs only robot and scene
    try {
      setParameter(config, index, key, item.second.as<std::string>());
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": params key '" + key + "': " + e.what());
    }
  }
  return config;
}

ReplayFall fallOfRun(const YAML::Node& metrics, const RobotModel& model) {
  ReplayFall f;
  if (!metrics || !metrics["fell"] || metrics["fell"].as<double>() == 0.0) return f;
  f.fell = true;
  f.time_s = metrics["fall_time_s"] ? metrics["fall_time_s"].as<double>() : 0.0;
  f.reason = metrics["fall_reason"] ? metrics["fall_reason"].as<std::string>() : "";
  const std::string contact = "body_contact:";
  if (f.reason.rfind(contact, 0) == 0) {
    f.link = f.reason.substr(contact.size(), f.reason.find('@') - contact.size());
  } else if (f.reason == "base_low" || f.reason == "base_tilt") {
    f.link = model.bodies[0].name;
  }
  const int frame = f.link.empty() ? -1 : model.frameIndex(f.link);
  f.body = frame >= 0 ? model.frames[frame].body : (f.link.empty() ? -1 : model.bodyIndex(f.link));
  return f;
}

int soleBox(const RobotModel& model, int sole_frame) {
  for (size_t i = 0; i < model.collisions.size(); ++i)
    if (model.collisions[i].type == CollisionShape::Type::kBox && model.collisions[i].body == model.frames[sole_frame].body)
      return static_cast<int>(i);
  return -1;
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

std::string runJsonBesideTrace(const std::string& trace_path) {
  if (endsWith(trace_path, "-trace.csv")) return trace_path.substr(0, trace_path.size() - 10) + ".json";
  if (endsWith(trace_path, ".csv")) return trace_path.substr(0, trace_path.size() - 4) + ".json";
  return trace_path + ".json";
}

ReplayRun loadReplayRun(const std::string& trace_path, const std::string& run_json_path) {
  ReplayRun run;
  run.trace = readTraceTable(trace_path);
  run.run_json_path = run_json_path;
  if (!std::ifstream(run_json_path))
    throw std::runtime_error(run_json_path + ": cannot open the run's JSON (write it with `stairlab run --out FILE`, "
                             "or give it with --run FILE)");
  YAML::Node doc;
  try {
    doc = loadBoundedYaml(readBoundedYamlFile(run_json_path), run_json_path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(run_json_path + ": not JSON (" + e.msg + ")");
  }
  if (!doc.IsMap() || !doc["params"] || !doc["params"].IsMap())
    throw std::runtime_error(run_json_path + ": not a run result of `stairlab run --out` (no params object)");
  const ExperimentConfig experiment = experimentOfRun(doc["params"], run_json_path);
  run.stairs = experiment.scene;
  const auto locked = halfSittingAngles(experiment.robot.locked_joints, experiment.robot.half_sitting);
  run.model = loadRobotModel(experiment.robot.urdf, RobotModelOptions{{}, locked});
  for (const auto& joint : run.model.joints) run.trace.column("q_" + joint.name);
  for (const char* c : {"root_x_m", "root_y_m", "root_z_m", "root_roll_rad", "root_pitch_rad", "root_yaw_rad"})
    run.trace.column(c);
  run.fall = fallOfRun(doc["metrics"], run.model);
  run.left_sole = run.model.requireFrame("l_sole");
  run.right_sole = run.model.requireFrame("r_sole");
  run.left_sole_box = soleBox(run.model, run.left_sole);
  run.right_sole_box = soleBox(run.model, run.right_sole);
  return run;
}

void shapePoses(const ReplayRun& run, int row, KinematicsData& scratch, Configuration& q,
                std::vector<Eigen::Isometry3d>& X_W_shape) {
  const TraceTable& t = run.trace;
  q.base_position_W = {t.column("root_x_m")[row], t.column("root_y_m")[row], t.column("root_z_m")[row]};
  q.base_orientation_W = Eigen::AngleAxisd(t.column("root_yaw_rad")[row], Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(t.column("root_pitch_rad")[row], Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(t.column("root_roll_rad")[row], Eigen::Vector3d::UnitX());
  q.joints_rad.resize(run.model.numJoints());
  for (int j = 0; j < run.model.numJoints(); ++j) q.joints_rad[j] = t.column("q_" + run.model.joints[j].name)[row];
  forwardKinematics(run.model, q, scratch);
  X_W_shape.resize(run.model.collisions.size());
  for (size_t i = 0; i < run.model.collisions.size(); ++i) {
    const CollisionShape& c = run.model.collisions[i];
    X_W_shape[i] = scratch.X_W_body[c.body] * c.X_body_shape;
  }
}

void feetAt(const ReplayRun& run, int row, const KinematicsData& data, const std::vector<Eigen::Isometry3d>& X_W_shape,
            ReplayFoot& left, ReplayFoot& right) {
  auto fill = [&](ReplayFoot& foot, int sole, int box, const char* side) {
    const std::string s(side);
    foot.sole_W = framePose(run.model, data, sole).translation();
    foot.force_W = {run.trace.column(s + "_fx_truth_n")[row], run.trace.column(s + "_fy_truth_n")[row],
                    run.trace.column(s + "_fz_truth_n")[row]};
    foot.in_contact = foot.force_W.z() > kContactForce_n;
    foot.sole_corners_W.clear();
    if (box < 0) return;
    const Eigen::Vector3d h = 0.5 * run.model.collisions[box].box_size_m;
    for (const double sx : {-1.0, 1.0})
      for (const double sy : {-1.0, 1.0})
        foot.sole_corners_W.push_back((X_W_shape[box] * Eigen::Vector3d(sx * h.x(), sy * h.y(), -h.z())).head<2>());
  };
  fill(left, run.left_sole, run.left_sole_box, "left");
  fill(right, run.right_sole, run.right_sole_box, "right");
}

std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> p) {
  if (p.size() < 3) return p;
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

std::vector<int> filmstripRows(const ReplayRun& run, int count) {
  const int n = run.trace.rows();
  std::vector<int> rows;
  if (count > 0) {
    for (int i = 0; i < count; ++i) rows.push_back(count == 1 ? n - 1 : static_cast<int>(std::lround(double(i) * (n - 1) / (count - 1))));
    return rows;
  }
  const std::vector<double>& step = run.trace.column("step");
  std::map<int, std::pair<int, int>> span;  // step -> first and last row
  for (int r = 0; r < n; ++r) {
    const int s = static_cast<int>(step[r]);
    auto [it, inserted] = span.try_emplace(s, r, r);
    if (!inserted) it->second.second = r;
  }
  for (const auto& [s, range] : span) rows.push_back((range.first + range.second) / 2);
  if (run.fall.fell && rows.back() != n - 1) rows.push_back(n - 1);
  return rows;
}

}  // namespace stairlab
