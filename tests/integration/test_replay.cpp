// `stairlab replay` and `stairlab filmstrip` on a real run: a two-step climb pushed forward at
// 2 s until the right knee hits the stairs (a body_contact fall). The page is loaded in Debian's
// headless Chromium (skipped with a message where it is absent): no errors, the robot drawn where
// the empty scene is not, the slider moving it, the fall marked. The filmstrip has one frame per
// step plus the fall, each with the robot in it.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "runner/common/ExitCode.h"
#include "runner/common/TraceFormat.h"
#include "runner/replay/FilmstripCommand.h"
#include "runner/replay/ReplayRun.h"
#include "runner/replay/RgbImage.h"
#include "runner/replay/TraceTable.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const char* const kChromium = "/usr/bin/chromium";
constexpr int kShotWidth_px = 800, kShotHeight_px = 600;

std::string stairlabBinary() {
  if (const char* env = std::getenv("STAIRLAB_BINARY"); env && *env) return env;
  return (fs::read_symlink("/proc/self/exe").parent_path() / "stairlab").string();
}

fs::path suiteDir() { return fs::path(testing::TempDir()) / ("stairlab_replay_" + std::to_string(::getpid())); }

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

struct Result {
  int status = -1;
  std::string out, err;
};

Result runCommand(const std::string& command, const fs::path& dir, const std::string& tag) {
  const fs::path out = dir / (tag + ".stdout"), err = dir / (tag + ".stderr");
  const int status = std::system((command + " >'" + out.string() + "' 2>'" + err.string() + "'").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readText(out), readText(err)};
}

Result runStairlab(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag) {
  std::string command = "cd '" + std::string(STAIRLAB_SOURCE_DIR) + "' && '" + stairlabBinary() + "'";
  for (const auto& a : args) command += " '" + a + "'";
  return runCommand(command, dir, tag);
}

// Headless Chromium on the page with a URL fragment; `mode` is "--screenshot=FILE" or "--dump-dom".
Result chromium(const fs::path& page, const std::string& fragment, const std::string& mode, const fs::path& dir,
                const std::string& tag) {
  const std::string command = std::string(kChromium) + " --headless --no-sandbox --hide-scrollbars --use-angle=swiftshader"
                              " --enable-unsafe-swiftshader --user-data-dir='" + (dir / ("profile-" + tag)).string() +
                              "' --window-size=" + std::to_string(kShotWidth_px) + "," + std::to_string(kShotHeight_px) +
                              " " + mode + " 'file://" + page.string() + "#" + fragment + "'";
  return runCommand(command, dir, tag);
}

RgbImage screenshot(const fs::path& page, const std::string& fragment, const fs::path& dir, const std::string& tag) {
  const fs::path png = dir / (tag + ".png");
  const Result r = chromium(page, fragment, "--screenshot=" + png.string(), dir, tag);
  EXPECT_EQ(r.status, 0) << r.err;
  return readPng(png.string());
}

struct Difference {
  int pixels = 0, inside = 0;  // differing pixels, and those inside the region asked for
};

// Pixels differing by more than a few levels in any channel, and how many fall in [x0, x1) x [y0, y1).
Difference difference(const RgbImage& a, const RgbImage& b, int x0, int y0, int x1, int y1) {
  Difference d;
  for (int y = 0; y < std::min(a.height(), b.height()); ++y)
    for (int x = 0; x < std::min(a.width(), b.width()); ++x) {
      const Rgb p = a.at(x, y), q = b.at(x, y);
      if (std::abs(p.r - q.r) + std::abs(p.g - q.g) + std::abs(p.b - q.b) <= 12) continue;
      ++d.pixels;
      if (x >= x0 && x < x1 && y >= y0 && y < y1) ++d.inside;
    }
  return d;
}

class Replay : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = suiteDir();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    trace_ = dir_ / "pushed-trace.csv";
    json_ = dir_ / "pushed.json";
    page_ = dir_ / "pushed.html";
    run_ = runStairlab({"run", "experiments/paper-airbus-staircase.yaml", "scene.num_steps=2", "simulation.duration_s=5",
                        "simulation.plant.pushes.0.time_s=2.0", "simulation.plant.pushes.0.duration_s=0.3",
                        "simulation.plant.pushes.0.force_x_n=300", "--trace", trace_.string(), "--out", json_.string()},
                       dir_, "run");
    replay_ = runStairlab({"replay", trace_.string(), "--out", page_.string()}, dir_, "replay");
  }
  void SetUp() override {
    ASSERT_TRUE(fs::exists(stairlabBinary())) << stairlabBinary() << " missing: build the stairlab target first";
    ASSERT_EQ(run_.status, 0) << run_.err;
    ASSERT_EQ(replay_.status, 0) << replay_.err;
  }
  static bool haveChromium() { return ::access(kChromium, X_OK) == 0; }

  static inline fs::path dir_, trace_, json_, page_;
  static inline Result run_, replay_;
};

// The traced root pose and joint angles put the robot where it stood: at the start both soles lie
// on the ground (z = 0) under the plan's first footsteps, and no collision shape sinks into it.
TEST_F(Replay, TracedConfigurationPlacesTheRobotOnTheGround) {
  const ReplayRun run = loadReplayRun(trace_.string(), json_.string());
  KinematicsData data(run.model);
  Configuration q(run.model);
  std::vector<Eigen::Isometry3d> X;
  shapePoses(run, 0, data, q, X);
  constexpr double kContactTolerance_m = 0.005;  // soft contact sinks by about weight / stiffness
  EXPECT_NEAR(framePose(run.model, data, run.left_sole).translation().z(), 0.0, kContactTolerance_m);
  EXPECT_NEAR(framePose(run.model, data, run.right_sole).translation().z(), 0.0, kContactTolerance_m);
  EXPECT_GT(framePose(run.model, data, run.left_sole).translation().y(), framePose(run.model, data, run.right_sole).translation().y());
  ASSERT_GE(run.left_sole_box, 0);
  for (size_t s = 0; s < X.size(); ++s) EXPECT_GT(X[s].translation().z(), -kContactTolerance_m) << run.model.collisions[s].name;
  EXPECT_TRUE(run.fall.fell);
  EXPECT_EQ(run.fall.link, "R_KNEE_P_LINK");
  EXPECT_EQ(run.model.bodies[run.fall.body].name, "R_KNEE_P_LINK");
  EXPECT_NEAR(run.fall.time_s, run.trace.column("time_s").back(), 0.0051);  // the trace ends at the fall
}

// Distance from a point to the surface of a sphere or cylinder shape at pose X_W (negative inside) [m].
double distanceToShape(const CollisionShape& c, const Eigen::Isometry3d& X_W, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p = X_W.inverse() * p_W;
  if (c.type == CollisionShape::Type::kSphere) return p.norm() - c.radius_m;
  const double radial = p.head<2>().norm() - c.radius_m, axial = std::abs(p.z()) - 0.5 * c.length_m;
  if (axial <= 0.0) return std::max(radial, axial);
  return std::hypot(std::max(radial, 0.0), axial);
}

// Independent of our kinematics: Bullet's contact point of the body_contact fall lies on the
// surface of the fallen link's shapes as the replay places them from the traced configuration.
TEST_F(Replay, FallContactPointLiesOnTheReplayedLink) {
  const ReplayRun run = loadReplayRun(trace_.string(), json_.string());
  const std::string& reason = run.fall.reason;
  const size_t at = reason.find("@(");
  ASSERT_NE(at, std::string::npos) << reason;
  Eigen::Vector3d contact_W;
  ASSERT_EQ(std::sscanf(reason.c_str() + at, "@(%lf,%lf,%lf)", &contact_W.x(), &contact_W.y(), &contact_W.z()), 3) << reason;
  KinematicsData data(run.model);
  Configuration q(run.model);
  std::vector<Eigen::Isometry3d> X;
  shapePoses(run, run.trace.rows() - 1, data, q, X);
  double nearest = 1e9;
  for (size_t s = 0; s < X.size(); ++s)
    if (run.model.collisions[s].body == run.fall.body && run.model.collisions[s].type != CollisionShape::Type::kBox)
      nearest = std::min(nearest, std::abs(distanceToShape(run.model.collisions[s], X[s], contact_W)));
  // The reason prints the point to 1 mm; the trace's 1e-5 rad joint angles move a point 1 m down
  // the chain by 0.1 mm at most (measured: 0.04 mm).
  constexpr double kSurfaceTolerance_m = 0.002;
  EXPECT_LT(nearest, kSurfaceTolerance_m);
}

// Self-contained: three.js is inlined, the page loads nothing from elsewhere.
TEST_F(Replay, PageIsSelfContained) {
  const std::string html = readText(page_);
  for (const char* fetch : {"<script src", "<link ", "src=\"http", "url(http", "import("})
    EXPECT_EQ(html.find(fetch), std::string::npos) << fetch;
  EXPECT_NE(html.find("REVISION"), std::string::npos) << "three.js not inlined";
  EXPECT_EQ(html.find("/*REPLAY_DATA*/"), std::string::npos);
}

TEST_F(Replay, PageLoadsWithoutErrorsAndMarksTheFall) {
  if (!haveChromium()) GTEST_SKIP() << kChromium << " not installed: run scripts/install-deps.sh (Debian package chromium)";
  const Result before = chromium(page_, "t=1.0", "--dump-dom", dir_, "dom-before");
  ASSERT_EQ(before.status, 0) << before.err;
  EXPECT_NE(before.out.find("data-status=\"ready\""), std::string::npos) << before.out.substr(0, 2000);
  EXPECT_NE(before.out.find("data-errors=\"0\""), std::string::npos) << before.out.substr(0, 2000);
  EXPECT_NE(before.out.find("<div id=\"fall\" style=\"display: none;\">"), std::string::npos);
  const Result after = chromium(page_, "t=2.3", "--dump-dom", dir_, "dom-after");
  ASSERT_EQ(after.status, 0) << after.err;
  EXPECT_NE(after.out.find("data-errors=\"0\""), std::string::npos);
  EXPECT_NE(after.out.find("<div id=\"fall\" style=\"display: block;\">fall at t = 2.225 s: body_contact:R_KNEE_P_LINK@"),
            std::string::npos)
      << after.out.substr(0, 3000);
}

TEST_F(Replay, RobotIsDrawnAndTheTimeMovesIt) {
  if (!haveChromium()) GTEST_SKIP() << kChromium << " not installed: run scripts/install-deps.sh (Debian package chromium)";
  // The follow camera keeps the robot in the middle of the picture.
  const RgbImage empty = screenshot(page_, "t=1.0&cam=follow&robot=0", dir_, "empty");
  const RgbImage robot = screenshot(page_, "t=1.0&cam=follow", dir_, "robot");
  ASSERT_EQ(robot.width(), kShotWidth_px);
  ASSERT_EQ(robot.height(), kShotHeight_px);
  const Difference drawn = difference(empty, robot, kShotWidth_px / 4, 0, 3 * kShotWidth_px / 4, kShotHeight_px);
  EXPECT_GT(drawn.pixels, 3000) << "the robot is not drawn";
  EXPECT_GT(drawn.inside, 0.9 * drawn.pixels) << "the robot is drawn away from the middle";
  // A fixed camera: two times, two pictures.
  const RgbImage early = screenshot(page_, "t=1.0&cam=side", dir_, "early");
  const RgbImage late = screenshot(page_, "t=2.1&cam=side", dir_, "late");
  EXPECT_GT(difference(early, late, 0, 0, kShotWidth_px, kShotHeight_px).pixels, 300);
  const RgbImage again = screenshot(page_, "t=1.0&cam=side", dir_, "again");
  EXPECT_EQ(difference(early, again, 0, 0, kShotWidth_px, kShotHeight_px).pixels, 0) << "same time, different picture";
}

// Pixels of a filmstrip frame that are neither background nor staircase: the robot.
int robotPixels(const RgbImage& image, int frame) {
  int n = 0;
  for (int y = 0; y < kFilmstripFrameHeight_px; ++y)
    for (int x = frame * kFilmstripFrameWidth_px + 3; x < (frame + 1) * kFilmstripFrameWidth_px - 3; ++x) {
      const Rgb c = image.at(x, y);
      const bool background = c == Rgb{255, 255, 255} || c == Rgb{176, 164, 140};
      n += background ? 0 : 1;
    }
  return n;
}

int fallPixels(const RgbImage& image, int frame) {
  int n = 0;
  for (int y = 0; y < kFilmstripFrameHeight_px; ++y)
    for (int x = frame * kFilmstripFrameWidth_px; x < (frame + 1) * kFilmstripFrameWidth_px; ++x)
      n += image.at(x, y) == Rgb{230, 30, 60} ? 1 : 0;
  return n;
}

TEST_F(Replay, FilmstripHasOneFramePerStepPlusTheFall) {
  const fs::path png = dir_ / "strip.png";
  const Result r = runStairlab({"filmstrip", trace_.string(), "--out", png.string()}, dir_, "filmstrip");
  ASSERT_EQ(r.status, 0) << r.err;
  const RgbImage image = readPng(png.string());
  constexpr int kFrames = 4;  // steps 0, 1, 2 of the plan, then the fall during step 2
  ASSERT_EQ(image.width(), kFrames * kFilmstripFrameWidth_px);
  ASSERT_EQ(image.height(), kFilmstripFrameHeight_px);
  for (int f = 0; f < kFrames; ++f) EXPECT_GT(robotPixels(image, f), 2000) << "frame " << f;
  for (int f = 0; f + 1 < kFrames; ++f) EXPECT_EQ(fallPixels(image, f), 0) << "frame " << f;
  EXPECT_GT(fallPixels(image, kFrames - 1), 100) << "the knee is not highlighted";
  const std::string svg = readText(dir_ / "strip.svg");
  EXPECT_EQ(svg.rfind("<svg ", 0), 0u);
  EXPECT_NE(svg.find("body_contact:R_KNEE_P_LINK"), std::string::npos);

  const Result six = runStairlab({"filmstrip", trace_.string(), "--out", png.string(), "--frames", "6"}, dir_, "six");
  ASSERT_EQ(six.status, 0) << six.err;
  const RgbImage wide = readPng(png.string());
  EXPECT_EQ(wide.width(), 6 * kFilmstripFrameWidth_px);
  for (int f = 0; f < 6; ++f) EXPECT_GT(robotPixels(wide, f), 2000) << "frame " << f;
}

// The same trace as stairlab wrote it before trace format 2: no format line, the old names.
fs::path formatOneCopy(const fs::path& trace, const fs::path& to) {
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, kTraceFormatLine);
  std::getline(in, line);
  std::string header;
  for (size_t begin = 0; begin <= line.size();) {
    const size_t end = std::min(line.find(',', begin), line.size());
    std::string name = line.substr(begin, end - begin);
    for (const auto& [old_name, new_name] : kTraceColumnsRenamedInFormat2)
      if (name == new_name) name = old_name;
    header += (header.empty() ? "" : ",") + name;
    begin = end + 1;
  }
  std::ofstream out(to);
  out << header << "\n" << in.rdbuf();
  return to;
}

// A small trace of format 1, written by hand: its columns get their current names.
TEST_F(Replay, FormatOneTraceTableHasTheCurrentNames) {
  const fs::path old = dir_ / "format-one.csv";
  std::ofstream(old) << "time_s,phase,step,dcm_x,root_roll,q_J\n0.000,initial_double_support,0,0.010000,0.00100,0.5\n"
                        "0.005,single_support,1,0.020000,-0.00200,0.6\n";
  const TraceTable t = readTraceTable(old.string());
  EXPECT_EQ(t.format, 1);
  EXPECT_EQ(t.columns, (std::vector<std::string>{"time_s", "phase", "step", "dcm_x_m", "root_roll_rad", "q_J"}));
  EXPECT_EQ(t.column("dcm_x_m"), (std::vector<double>{0.01, 0.02}));
  EXPECT_EQ(t.column("root_roll_rad"), (std::vector<double>{0.001, -0.002}));
  EXPECT_EQ(t.phases, (std::vector<std::string>{"initial_double_support", "single_support"}));
  const fs::path bad = dir_ / "format-one-bad.csv";
  std::ofstream(bad) << "time_s,phase\n0,single_support\nx,single_support\n";
  EXPECT_THROW(readTraceTable(bad.string()), std::runtime_error);
  try {
    readTraceTable(bad.string());
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), bad.string() + ": line 3, column 'time_s': expected a number, got 'x'");
  }
  const fs::path future = dir_ / "format-three.csv";
  std::ofstream(future) << "# stairlab trace format 3\ntime_s,phase\n0,single_support\n";
  try {
    readTraceTable(future.string());
    ADD_FAILURE() << "format 3 read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              future.string() + ": '# stairlab trace format 3': expected trace format 1 to 2 (a trace of a newer stairlab?)");
  }
}

// The run's trace rewritten as format 1 loads as the same table, replays the same robot and makes
// the same filmstrip, byte for byte.
TEST_F(Replay, FormatOneTraceReplaysLikeFormatTwo) {
  const fs::path old = formatOneCopy(trace_, dir_ / "old-trace.csv");
  const TraceTable a = readTraceTable(trace_.string()), b = readTraceTable(old.string());
  EXPECT_EQ(a.format, 2);
  EXPECT_EQ(b.format, 1);
  EXPECT_EQ(a.columns, b.columns);
  EXPECT_EQ(a.values.size(), b.values.size());
  for (size_t c = 0; c < a.values.size() && c < b.values.size(); ++c)
    if (a.columns[c] != "phase") EXPECT_EQ(a.values[c], b.values[c]) << a.columns[c];
  EXPECT_EQ(a.phases, b.phases);
  const ReplayRun run = loadReplayRun(old.string(), json_.string());
  EXPECT_EQ(run.trace.rows(), a.rows());
  const fs::path png_new = dir_ / "strip-new.png", png_old = dir_ / "strip-old.png";
  ASSERT_EQ(runStairlab({"filmstrip", trace_.string(), "--out", png_new.string()}, dir_, "strip-new").status, kExitDone);
  ASSERT_EQ(runStairlab({"filmstrip", old.string(), "--run", json_.string(), "--out", png_old.string()}, dir_, "strip-old").status,
            kExitDone);
  EXPECT_TRUE(readText(png_new) == readText(png_old)) << "the filmstrips differ";
  const Result page = runStairlab({"replay", old.string(), "--run", json_.string(), "--out", (dir_ / "old.html").string()},
                                  dir_, "old-page");
  EXPECT_EQ(page.status, kExitDone) << page.err;
}

TEST_F(Replay, BadInputIsOneLine) {
  const fs::path lone = dir_ / "lone.csv";
  fs::copy_file(trace_, lone, fs::copy_options::overwrite_existing);
  const Result no_json = runStairlab({"replay", lone.string(), "--out", (dir_ / "x.html").string()}, dir_, "bad1");
  EXPECT_EQ(no_json.status, kExitBadInput);
  EXPECT_EQ(no_json.err, "stairlab: " + (dir_ / "lone.json").string() +
                             ": cannot open the run's JSON (write it with `stairlab run --out FILE`, or give it with --run FILE)\n");
  EXPECT_FALSE(fs::exists(dir_ / "x.html"));
  const Result not_trace = runStairlab({"filmstrip", json_.string(), "--run", json_.string(), "--out", (dir_ / "x.png").string()},
                                       dir_, "bad2");
  EXPECT_EQ(not_trace.status, kExitBadInput);
  EXPECT_EQ(not_trace.err, "stairlab: " + json_.string() + ": not a trace of `stairlab run --trace` (no time_s and phase columns)\n");
  const Result frames = runStairlab({"filmstrip", trace_.string(), "--out", (dir_ / "x.png").string(), "--frames", "-1"}, dir_, "bad3");
  EXPECT_EQ(frames.status, kExitBadInput);
  EXPECT_EQ(frames.err,
            "stairlab: command line: option '--frames': expected an integer in [0, 500] (0: one per step), got -1\n");
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
  const Result rate = runStairlab({"replay", trace_.string(), "--out", (dir_ / "x.html").string(), "--rate", "0"}, dir_, "bad4");
  EXPECT_EQ(rate.status, kExitBadInput);
  EXPECT_EQ(rate.err, "stairlab: command line: option '--rate': expected a number in (0, 10000] Hz, got 0\n");
}

}  // namespace
}  // namespace stairlab
