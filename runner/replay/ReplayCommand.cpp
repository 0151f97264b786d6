#include "runner/replay/ReplayCommand.h"
#include "runner/common/DataRoot.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "runner/common/CommandLineNumber.h"
#include "runner/common/FileBytes.h"
#include "runner/common/Json.h"
#include "runner/common/OutputFile.h"
#include "runner/common/StorageError.h"
#include "runner/replay/ReplayRun.h"

namespace stairlab {
namespace {

constexpr double kMaxReplayRate_hz = 10000.0;  // frames per second of trace time: beyond, a typo

const std::string kTemplatePath = dataPath("runner/replay/replay.html");

std::string readText(const std::string& path, const char* what) {
  std::optional<std::string> text = readFileBytes(path);
  if (!text) throw std::runtime_error(path + ": cannot read " + what);
  return std::move(*text);
}

// Appends numbers to a JSON array body with a fixed number of decimals ("-0" written as "0").
class NumberList {
 public:
  explicit NumberList(int decimals) : decimals_(decimals) {}
  void add(double value) {
    char buffer[40];
    if (!std::isfinite(value)) value = 0.0;
    int n = std::snprintf(buffer, sizeof buffer, "%.*f", decimals_, value);
    std::string_view v(buffer, n);
    if (v.find('.') != std::string_view::npos) {
      while (v.back() == '0') v.remove_suffix(1);
      if (v.back() == '.') v.remove_suffix(1);
    }
    if (v == "-0") v = "0";
    if (!text_.empty()) text_ += ',';
    text_ += v;
  }
  void add(const Eigen::Vector3d& p) {
    for (int i = 0; i < 3; ++i) add(p[i]);
  }
  std::string str() const { return "[" + text_ + "]"; }

 private:
  int decimals_;
  std::string text_;
};

const char* shapeType(CollisionShape::Type type) {
  switch (type) {
    case CollisionShape::Type::kBox: return "box";
    case CollisionShape::Type::kSphere: return "sphere";
    case CollisionShape::Type::kCylinder: return "cylinder";
  }
  return "box";
}

// Rows kept in the page: at least 1 / rate_hz of trace time apart, and the last row.
std::vector<int> replayRows(const TraceTable& trace, double rate_hz) {
  const std::vector<double>& t = trace.column("time_s");
  std::vector<int> rows;
  double next = -1e300;
  for (int r = 0; r < trace.rows(); ++r)
    if (t[r] >= next - 1e-9) {
      rows.push_back(r);
      next = t[r] + 1.0 / rate_hz;
    }
  if (rows.back() != trace.rows() - 1) rows.push_back(trace.rows() - 1);
  return rows;
}

std::string dataJson(const ReplayRun& run, const std::vector<int>& rows) {
  const RobotModel& model = run.model;
  std::string shapes;
  for (const CollisionShape& c : model.collisions) {
    const std::string& body = model.bodies[c.body].name;
    JsonObject s;
    s.add("name", c.name.empty() ? body : c.name).add("body", body).add("type", shapeType(c.type));
    s.add("size", Eigen::VectorXd(c.box_size_m)).add("radius", c.radius_m).add("length", c.length_m);
    shapes += shapes.empty() ? "" : ",";
    shapes += s.str();
  }
  std::string fall_shapes;
  for (size_t i = 0; i < model.collisions.size(); ++i)
    if (run.fall.body >= 0 && model.collisions[i].body == run.fall.body) {
      fall_shapes += fall_shapes.empty() ? "" : ",";
      fall_shapes += std::to_string(i);
    }
  const StairGeometry& st = run.stairs;
  JsonObject stairs;
  stairs.add("num_steps", st.num_steps).add("step_height_m", st.step_height_m).add("step_length_m", st.step_length_m);
  stairs.add("step_width_m", st.step_width_m).add("first_riser_x_m", st.first_riser_x_m).add("landing_length_m", st.landing_length_m);

  const TraceTable& tr = run.trace;
  NumberList t(3), step(0), phase(0), pose(4), root(4), origins(4), parents(0), dcm_ref(4), dcm(4), zmp_ref(4), zmp(4), zmp_ok(0), gz(4), feet(3);
  std::vector<std::string> phase_names;
  std::string support;
  KinematicsData data(model);
  Configuration q(model);
  std::vector<Eigen::Isometry3d> X;
  ReplayFoot left, right;
  for (const int r : rows) {
    shapePoses(run, r, data, q, X);
    feetAt(run, r, data, X, left, right);
    t.add(tr.column("time_s")[r]);
    step.add(tr.column("step")[r]);
    size_t p = 0;
    while (p < phase_names.size() && phase_names[p] != tr.phases[r]) ++p;
    if (p == phase_names.size()) phase_names.push_back(tr.phases[r]);
    phase.add(static_cast<double>(p));
    for (const auto& X_W : X) {
      const Eigen::Quaterniond o(X_W.linear());
      pose.add(X_W.translation());
      for (const double v : {o.x(), o.y(), o.z(), o.w()}) pose.add(v);
    }
    root.add(q.base_position_W);
    for (const auto& X_W_body : data.X_W_body) origins.add(X_W_body.translation());
    for (const char* axis : {"_x", "_y"}) {
      dcm_ref.add(tr.column(std::string("dcm_ref") + axis + "_m")[r]);
      dcm.add(tr.column(std::string("dcm") + axis + "_m")[r]);
      zmp_ref.add(tr.column(std::string("zmp_ref") + axis + "_m")[r]);
      zmp.add(tr.column(std::string("zmp") + axis + "_m")[r]);
    }
    zmp_ok.add(tr.column("zmp_valid")[r]);
    std::vector<Eigen::Vector2d> corners;
    double z_sum = 0.0;
    int in_contact = 0;
    for (const ReplayFoot* foot : {&left, &right}) {
      feet.add(foot->sole_W);
      feet.add(foot->force_W);
      if (!foot->in_contact) continue;
      corners.insert(corners.end(), foot->sole_corners_W.begin(), foot->sole_corners_W.end());
      z_sum += foot->sole_W.z();
      ++in_contact;
    }
    const double ground = in_contact > 0 ? z_sum / in_contact : std::min(left.sole_W.z(), right.sole_W.z());
    gz.add(ground);
    NumberList polygon(4);
    for (const auto& c : convexHull(corners)) {
      polygon.add(c.x());
      polygon.add(c.y());
    }
    support += support.empty() ? "" : ",";
    support += polygon.str();
  }
  for (const auto& body : model.bodies) parents.add(body.parent);
  std::string phases;
  for (const auto& name : phase_names) {
    phases += phases.empty() ? "" : ",";
    phases += jsonString(name);
  }
  std::string fall = "null";
  if (run.fall.fell) {
    JsonObject f;
    f.add("time_s", run.fall.time_s).add("reason", run.fall.reason).add("link", run.fall.link);
    fall = f.str();
    fall.insert(fall.rfind('}'), ", \"shapes\": [" + fall_shapes + "]");
  }
  std::string out = "{\"trace\": " + jsonString(tr.source);
  const std::pair<const char*, std::string> parts[] = {
      {"shapes", "[" + shapes + "]"}, {"stairs", stairs.str()}, {"fall", fall}, {"phases", "[" + phases + "]"},
      {"t", t.str()}, {"step", step.str()}, {"phase", phase.str()}, {"pose", pose.str()}, {"root", root.str()},
      {"parents", parents.str()}, {"origins", origins.str()},
      {"dcm_ref", dcm_ref.str()}, {"dcm", dcm.str()}, {"zmp_ref", zmp_ref.str()}, {"zmp", zmp.str()},
      {"zmp_ok", zmp_ok.str()}, {"gz", gz.str()}, {"feet", feet.str()}, {"support", "[" + support + "]"}};
  for (const auto& [key, value] : parts) {
    out += ", \"";
    out += key;
    out += "\": ";
    out += value;
  }
  out += "}";
  return out;
}

void replaceOnce(std::string& text, const std::string& marker, const std::string& with, const std::string& source) {
  const size_t at = text.find(marker);
  if (at == std::string::npos) throw std::runtime_error(source + ": lacks the marker " + marker);
  text.replace(at, marker.size(), with);
}

}  // namespace

std::string replayHtml(const ReplayOptions& o) {
  const std::string json = o.run_json_path.empty() ? runJsonBesideTrace(o.trace_path) : o.run_json_path;
  const ReplayRun run = loadReplayRun(o.trace_path, json);
  std::string page = readText(kTemplatePath, "the replay page template");
  std::string three;
  try {
    three = readText(kThreeJsPath, "three.js");
  } catch (const std::runtime_error&) {
    throw std::runtime_error(std::string(kThreeJsPath) + ": three.js is not installed: run scripts/install-deps.sh (libjs-three)");
  }
  std::string data = dataJson(run, replayRows(run.trace, o.rate_hz));
  replaceOnce(page, "/*THREE_JS*/", three, kTemplatePath);
  replaceOnce(page, "/*REPLAY_DATA*/null", data, kTemplatePath);
  return page;
}

int runReplayCommand(const ReplayOptions& o) {
  requireInRange("--rate", o.rate_hz, positive(kMaxReplayRate_hz), "Hz");
  const std::string page = replayHtml(o);
  writeOutputFile(o.out_path, page);
  std::fprintf(printoutStream({o.out_path}), "wrote %s (%.1f MB)\n", outputName(o.out_path).c_str(), page.size() / 1e6);
  return 0;
}

}  // namespace stairlab
