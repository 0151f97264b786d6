#include "runner/replay/FilmstripCommand.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/common/OutputFile.h"
#include "runner/replay/ReplayRun.h"
#include "runner/replay/RgbImage.h"

namespace stairlab {
namespace {

constexpr int kSupersample = 3;
constexpr double kFrameWidth_m = 1.2;  // world width of one frame, centred on the root link
constexpr double kFrameHeight_m = kFrameWidth_m * kFilmstripFrameHeight_px / kFilmstripFrameWidth_px;
constexpr double kBelowSurface_m = 0.12;  // world shown below the lower of the sole and the surface under the root

const Rgb kStairColor{176, 164, 140}, kFarColor{150, 165, 190}, kMidColor{110, 110, 110}, kNearColor{45, 60, 95},
    kFallColor{230, 30, 60}, kSeparatorColor{60, 60, 60}, kFarLimbColor{185, 195, 210}, kMidLimbColor{140, 140, 140},
    kNearLimbColor{95, 105, 125};

// One shape's outline in the side view: its surface points projected on x-z, convex hull [m].
std::vector<Eigen::Vector2d> sideOutline(const CollisionShape& c, const Eigen::Isometry3d& X_W) {
  std::vector<Eigen::Vector2d> points;
  constexpr int kCircle = 24;
  if (c.type == CollisionShape::Type::kBox) {
    const Eigen::Vector3d h = 0.5 * c.box_size_m;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d p = X_W * Eigen::Vector3d((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
      points.emplace_back(p.x(), p.z());
    }
  } else {
    for (int i = 0; i < kCircle; ++i) {
      const double a = 2.0 * M_PI * i / kCircle;
      if (c.type == CollisionShape::Type::kSphere) {
        const Eigen::Vector3d p = X_W.translation();
        points.emplace_back(p.x() + c.radius_m * std::cos(a), p.z() + c.radius_m * std::sin(a));
      } else {
        for (const double end : {-0.5, 0.5}) {
          const Eigen::Vector3d p = X_W * Eigen::Vector3d(c.radius_m * std::cos(a), c.radius_m * std::sin(a), end * c.length_m);
          points.emplace_back(p.x(), p.z());
        }
      }
    }
  }
  return convexHull(points);
}

// A limb of the kinematic tree (parent body origin to body origin) in the side view: a bar this
// wide [m]. The URDF has collision geometry for the legs only; the tree shows torso, arms, head.
constexpr double kLimbWidth_m = 0.035;

std::vector<Eigen::Vector2d> limbOutline(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) {
  const Eigen::Vector2d a(a_W.x(), a_W.z()), b(b_W.x(), b_W.z());
  std::vector<Eigen::Vector2d> points;
  constexpr int kEnd = 8;
  for (int i = 0; i < kEnd; ++i) {
    const double angle = 2.0 * M_PI * i / kEnd;
    const Eigen::Vector2d round(0.5 * kLimbWidth_m * std::cos(angle), 0.5 * kLimbWidth_m * std::sin(angle));
    points.push_back(a + round);
    points.push_back(b + round);
  }
  return convexHull(points);
}

// The staircase's side profile as one polygon [m]: ground, risers, treads, landing, back to ground.
std::vector<Eigen::Vector2d> stairProfile(const StairGeometry& s, double x_from, double x_to) {
  std::vector<Eigen::Vector2d> p{{x_from, -1.0}, {x_from, 0.0}};
  if (s.num_steps > 0) {
    for (int k = 1; k <= s.num_steps; ++k) {
      p.emplace_back(riserX(s, k), treadHeight(s, k - 1));
      p.emplace_back(riserX(s, k), treadHeight(s, k));
    }
    const double end = riserX(s, s.num_steps) + s.landing_length_m;
    p.emplace_back(end, treadHeight(s, s.num_steps));
    p.emplace_back(end, 0.0);
  }
  p.emplace_back(x_to, 0.0);
  p.emplace_back(x_to, -1.0);
  return p;
}

std::string hex(Rgb c) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", c.r, c.g, c.b);
  return buffer;
}

std::string svgPolygon(const std::vector<Eigen::Vector2d>& pixels, Rgb color) {
  std::string points;
  char buffer[48];
  for (const auto& p : pixels) {
    std::snprintf(buffer, sizeof buffer, "%s%.1f,%.1f", points.empty() ? "" : " ", p.x(), p.y());
    points += buffer;
  }
  return "<polygon points=\"" + points + "\" fill=\"" + hex(color) + "\"/>\n";
}

std::string svgEscaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

Rgb shapeColor(const ReplayRun& run, const CollisionShape& c, bool fallen) {
  if (fallen && c.body == run.fall.body) return kFallColor;
  const char side = run.model.bodies[c.body].name.empty() ? ' ' : run.model.bodies[c.body].name[0];
  return side == 'L' ? kFarColor : side == 'R' ? kNearColor : kMidColor;
}

// Drawing order: far (left) side, middle, near (right) side, as seen from -y.
int depthRank(const ReplayRun& run, int body) {
  const char side = run.model.bodies[body].name.empty() ? ' ' : run.model.bodies[body].name[0];
  return side == 'L' ? 0 : side == 'R' ? 2 : 1;
}

Rgb limbColor(const ReplayRun& run, int body, bool fallen) {
  if (fallen && body == run.fall.body) return kFallColor;
  const int rank = depthRank(run, body);
  return rank == 0 ? kFarLimbColor : rank == 2 ? kNearLimbColor : kMidLimbColor;
}

}  // namespace

FilmstripResult writeFilmstrip(const FilmstripOptions& o) {
  requireOneStdout("--out", o.out_path, "--svg", o.svg_path);
  if (isStdoutPath(o.out_path) && o.svg_path.empty())
    throw std::invalid_argument("command line: option '--out': - (stdout) needs --svg FILE (the SVG's default name is the PNG's)");
  const std::string json = o.run_json_path.empty() ? runJsonBesideTrace(o.trace_path) : o.run_json_path;
  const ReplayRun run = loadReplayRun(o.trace_path, json);
  const std::vector<int> rows = filmstripRows(run, o.frames);
  const int n = static_cast<int>(rows.size());
  const int W = kFilmstripFrameWidth_px, H = kFilmstripFrameHeight_px, k = kSupersample;
  RgbImage big(n * W * k, H * k);
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(n * W) + "\" height=\"" +
                    std::to_string(H + 20) + "\" viewBox=\"0 0 " + std::to_string(n * W) + " " + std::to_string(H + 20) +
                    "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  FilmstripResult result;
  KinematicsData data(run.model);
  Configuration q(run.model);
  std::vector<Eigen::Isometry3d> X;
  const std::vector<double>& time = run.trace.column("time_s");
  for (int f = 0; f < n; ++f) {
    const int r = rows[f];
    shapePoses(run, r, data, q, X);
    result.times_s.push_back(time[r]);
    // The trace ends with the cycle on which the fall was detected (fall_time_s is that cycle's end).
    const bool fallen = run.fall.fell && (r == run.trace.rows() - 1 || time[r] >= run.fall.time_s);
    const double x0 = q.base_position_W.x() - 0.5 * kFrameWidth_m;
    const double lowest_sole_z = std::min(framePose(run.model, data, run.left_sole).translation().z(),
                                          framePose(run.model, data, run.right_sole).translation().z());
    const double z0 = std::min(surfaceHeightAt(run.stairs, q.base_position_W.x()), lowest_sole_z) - kBelowSurface_m;
    auto toPixels = [&](const std::vector<Eigen::Vector2d>& world, double scale, double offset_x) {
      std::vector<Eigen::Vector2d> px;
      for (const auto& p : world)
        px.emplace_back(offset_x + (p.x() - x0) / kFrameWidth_m * W * scale, (z0 + kFrameHeight_m - p.y()) / kFrameHeight_m * H * scale);
      return px;
    };
    const Eigen::Vector4d clip(f * W * k, 0, (f + 1) * W * k, H * k);
    const auto profile = stairProfile(run.stairs, x0 - 1.0, x0 + kFrameWidth_m + 1.0);
    big.fillPolygon(toPixels(profile, k, f * W * k), kStairColor, clip);
    svg += "<svg x=\"" + std::to_string(f * W) + "\" y=\"0\" width=\"" + std::to_string(W) + "\" height=\"" +
           std::to_string(H) + "\">\n" + svgPolygon(toPixels(profile, 1, 0), kStairColor);
    for (int rank = 0; rank < 3; ++rank) {
      for (size_t b = 1; b < run.model.bodies.size(); ++b) {
        if (depthRank(run, static_cast<int>(b)) != rank) continue;
        const auto outline = limbOutline(data.X_W_body[run.model.bodies[b].parent].translation(), data.X_W_body[b].translation());
        const Rgb color = limbColor(run, static_cast<int>(b), fallen);
        big.fillPolygon(toPixels(outline, k, f * W * k), color, clip);
        svg += svgPolygon(toPixels(outline, 1, 0), color);
      }
      for (size_t s = 0; s < run.model.collisions.size(); ++s) {
        const CollisionShape& c = run.model.collisions[s];
        if (depthRank(run, c.body) != rank) continue;
        const auto outline = sideOutline(c, X[s]);
        big.fillPolygon(toPixels(outline, k, f * W * k), shapeColor(run, c, fallen), clip);
        svg += svgPolygon(toPixels(outline, 1, 0), shapeColor(run, c, fallen));
      }
    }
    svg += "</svg>\n";
    if (f > 0) big.fillRect(f * W * k - k, 0, f * W * k + k, H * k, kSeparatorColor);
    char caption[160];
    std::snprintf(caption, sizeof caption, "t = %.2f s, step %d%s", time[r], static_cast<int>(run.trace.column("step")[r]),
                  fallen ? ", fall" : "");
    svg += "<text x=\"" + std::to_string(f * W + 4) + "\" y=\"" + std::to_string(H + 14) + "\"" +
           (fallen ? " fill=\"" + hex(kFallColor) + "\"" : std::string()) + ">" + caption + "</text>\n";
    if (fallen && f == n - 1)
      svg += "<text x=\"" + std::to_string(f * W + 4) + "\" y=\"14\" fill=\"" + hex(kFallColor) + "\">" +
             svgEscaped(run.fall.reason.substr(0, run.fall.reason.find('@'))) + "</text>\n";
  }
  svg += "</svg>\n";
  result.png_path = o.out_path;
  result.svg_path = o.svg_path;
  if (result.svg_path.empty()) {
    const std::string& p = o.out_path;
    result.svg_path = (p.size() > 4 && p.compare(p.size() - 4, 4, ".png") == 0 ? p.substr(0, p.size() - 4) : p) + ".svg";
  }
  big.downsampled(k).writePng(result.png_path);
  writeOutputFile(result.svg_path, svg);
  return result;
}

int runFilmstripCommand(const FilmstripOptions& o) {
  if (o.frames < 0 || o.frames > 500) {
    std::fprintf(stderr, "stairlab: command line: option '--frames': expected an integer in [0, 500] (0: one per step), got %d\n",
                 o.frames);
    return kExitBadInput;
  }
  const FilmstripResult r = writeFilmstrip(o);
  std::fprintf(printoutStream({r.png_path, r.svg_path}), "wrote %s and %s (%zu frames)\n", outputName(r.png_path).c_str(),
               outputName(r.svg_path).c_str(), r.times_s.size());
  return 0;
}

}  // namespace stairlab
