// A recorded run made ready to be seen: its trace, the robot model and staircase it ran on (from
// the run's JSON of `stairlab run --out`), its fall, and the ground-truth pose in W of every
// collision shape at a trace row, by the controller's forward kinematics (stabilizer/Kinematics.h)
// from the traced root pose and joint angles. Shared by the 3-D replay and the filmstrip.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "runner/replay/TraceTable.h"
#include "stabilizer/FootstepPlan.h"
#include "stabilizer/Kinematics.h"
#include "stabilizer/RobotModel.h"

namespace stairlab {

struct ReplayFall {
  bool fell = false;
  double time_s = 0.0;
  std::string reason;  // fall_reason as the run's metrics hold it
  std::string link;    // the offending link: the body_contact link, or the root link for base_*
  int body = -1;       // its body in ReplayRun::model, or -1
};

// One foot's traced ground-truth contact force and the sole it acts on.
struct ReplayFoot {
  Eigen::Vector3d sole_W = Eigen::Vector3d::Zero();   // sole frame origin
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();  // world on foot [N]
  bool in_contact = false;                            // force_W.z() above kContactForce_n
  std::vector<Eigen::Vector2d> sole_corners_W;        // the sole box's bottom face, x-y
};

// A foot bears weight above this vertical force [N] (a few percent of HRP-4's 380 N weight).
constexpr double kContactForce_n = 20.0;

struct ReplayRun {
  TraceTable trace;
  std::string run_json_path;
  RobotModel model;  // the controller's model (locked joints merged): the trace's q_ columns
  StairGeometry stairs;
  ReplayFall fall;
  int left_sole = -1, right_sole = -1;  // frames
  int left_sole_box = -1, right_sole_box = -1;  // model.collisions indices, or -1
};

// The run JSON beside a trace: "<stem>.json" for "<stem>-trace.csv" (what `make run` writes),
// otherwise "<stem>.json" for "<stem>.csv".
std::string runJsonBesideTrace(const std::string& trace_path);

// Reads the trace and the run's JSON (written by `stairlab run --out`: params and metrics).
// Throws std::runtime_error naming the file and the problem.
ReplayRun loadReplayRun(const std::string& trace_path, const std::string& run_json_path);

// Pose in W of every collision shape of run.model at trace row `row` (one per model.collisions).
void shapePoses(const ReplayRun& run, int row, KinematicsData& scratch, Configuration& q,
                std::vector<Eigen::Isometry3d>& X_W_shape);

// The two feet at row `row` (after shapePoses filled `scratch` for that row): left, right.
void feetAt(const ReplayRun& run, int row, const KinematicsData& data, const std::vector<Eigen::Isometry3d>& X_W_shape,
            ReplayFoot& left, ReplayFoot& right);

// Convex hull of points in the plane, counter-clockwise, without repeated end point.
std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> points);

// Rows to show: one per footstep-plan step (its middle, in time) plus the last row when the run
// fell; or, with count > 0, `count` rows evenly spaced from the first to the last.
std::vector<int> filmstripRows(const ReplayRun& run, int count);

}  // namespace stairlab
