// `stairlab report` on small databases written through ResultsDatabase's API with synthetic metrics
// (no simulation): every plot the report references exists and is non-empty, the HTML is one
// self-contained file, the Fig. 4 interval on synthetic seed replicates with a known difference
// covers it, a planted kp x A_cop boundary and oscillation onset are found, and an empty or one-run
// database gives a report that says so.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include "runner/common/Json.h"
#include "runner/config/ClosedLoopMetrics.h"
#include "runner/report/ReportCommand.h"
#include "runner/store/PushLimitStore.h"
#include "runner/store/ResultsDatabase.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/stairlab-report-XXXXXX";
    path_ = ::mkdtemp(pattern);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One synthetic run: its swept keys, seed and metrics, stored as a sweep stores it.
struct SyntheticRun {
  double kp = 5.0, cop = 0.01, com_x = 20.0, com_y = 10.0, height_m = 0.185;
  unsigned seed = 0;
  bool fell = false;
  double dcm_error_rms_m = 0.01, zmp_error_rms_m = 0.02;
  double dcm_error_hf_rms_m = -1.0;  // stored when >= 0
  bool missed_step = false;          // one step short of the plan, standing
};

class SyntheticDatabase {
 public:
  explicit SyntheticDatabase(const std::string& path, const std::string& name = "synthetic")
      : db_(ResultsDatabase::open(path)) {
    experiment_ = db_.ensureExperiment({name, name + ".yaml", "name: " + name + "\n", ""});
  }

  void add(const SyntheticRun& r) {
    JsonObject params;
    params.add("scene.step_height_m", jsonNumber(r.height_m))
        .add("stabilizer.dcm.kp", jsonNumber(r.kp))
        .add("stabilizer.dcm.ki", "20")
        .add("stabilizer.admittance.cop_x", jsonNumber(r.cop))
        .add("stabilizer.admittance.cop_y", jsonNumber(r.cop))
        .add("stabilizer.admittance.com_x", jsonNumber(r.com_x))
        .add("stabilizer.admittance.com_y", jsonNumber(r.com_y))
        .add("gait.single_support_s", "1.4")
        .add("simulation.seed", std::to_string(r.seed));
    JsonObject config;
    config.add("simulation.plant.model", "ideal").add("scene.physics_rate_hz", 1000.0).add("scene.num_steps", 2)
        .add("synthetic.index", next_++);
    const std::string config_json = config.str();
    const RunClaim claim = db_.claimRun(experiment_, ResultsDatabase::configHash(config_json), config_json, r.seed, false);
    JsonObject metrics;
    metrics.add("fell", r.fell ? 1 : 0)
        .add("steps_planned", 4)
        .add("steps_completed", r.fell ? 1 : r.missed_step ? 3 : 4)
        .add("dcm_error_rms_m", r.dcm_error_rms_m)
        .add("zmp_error_rms_m", r.zmp_error_rms_m)
        .add("fall_reason", r.fell ? "base_tilt" : "");
    if (r.dcm_error_hf_rms_m >= 0.0) metrics.add("dcm_error_hf_rms_m", r.dcm_error_hf_rms_m);
    JsonObject result;
    result.add("status", "done").add("experiment", "synthetic").add("params", params).add("metrics", metrics);
    db_.finishRun(claim.run_id, result.str());
  }

 private:
  ResultsDatabase db_;
  int64_t experiment_ = 0;
  int next_ = 0;
};

// The known A_com effect on the DCM error (off minus on), the spread of the seeds' common part and
// the per-run noise: 8 paired seeds give an interval about +-0.4 mm around 2 mm.
constexpr double kComEffect_m = 0.002;
constexpr double kSeedSpread_m = 0.001;
constexpr double kRunNoise_m = 0.0003;
constexpr int kSeeds = 8;
// Student's t 0.975 quantile with kSeeds - 1 = 7 degrees of freedom (statistical tables).
constexpr double kT975Df7 = 2.364624;

// Off - on differences of one metric at one rise, as written.
using Differences = std::map<std::pair<double, std::string>, std::vector<double>>;

// kp x A_cop at two rises with a planted boundary (a fall when kp * A_cop > 0.1: the first
// unstable kp is 30 at A_cop 0.005, 15 at 0.01, 8 at 0.02), and A_com off/on with kSeeds seeds.
Differences writeStudy(const std::string& path) {
  SyntheticDatabase db(path);
  for (const double h : {0.10, 0.185})
    for (const double cop : {0.005, 0.01, 0.02})
      for (const double kp : {3.0, 5.0, 8.0, 15.0, 30.0}) {
        SyntheticRun r;
        r.height_m = h;
        r.kp = kp;
        r.cop = cop;
        r.fell = kp * cop > 0.1 + 1e-9;
        r.dcm_error_rms_m = 0.02 / (1.0 + kp * 0.1) + h * 0.01;
        r.zmp_error_rms_m = 0.01 + cop + h * 0.02;
        db.add(r);
      }
  Differences differences;
  std::mt19937 rng(7);
  std::normal_distribution<double> seed_part(0.0, kSeedSpread_m), noise(0.0, kRunNoise_m);
  for (const double h : {0.10, 0.185})
    for (int s = 1; s <= kSeeds; ++s) {
      const double common = 0.012 + seed_part(rng);
      const double zmp_common = 0.03 + seed_part(rng);
      SyntheticRun on;
      on.height_m = h;
      on.seed = static_cast<unsigned>(1000 + s);
      on.dcm_error_rms_m = common + noise(rng);
      on.zmp_error_rms_m = zmp_common + noise(rng);
      SyntheticRun off = on;
      off.com_x = 0.0;
      off.com_y = 0.0;
      off.dcm_error_rms_m = common + kComEffect_m + noise(rng);
      off.zmp_error_rms_m = zmp_common + noise(rng);  // no effect on the ZMP error
      db.add(on);
      db.add(off);
      differences[{h, "dcm_error_rms_m"}].push_back(off.dcm_error_rms_m - on.dcm_error_rms_m);
      differences[{h, "zmp_error_rms_m"}].push_back(off.zmp_error_rms_m - on.zmp_error_rms_m);
    }
  return differences;
}

// One database and its report, shared by the tests that read it (a report takes seconds).
class ReportOfStudy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir;
    differences_ = new Differences(writeStudy(db()));
    status_ = runReportCommand({db(), out()});
  }
  static void TearDownTestSuite() {
    delete differences_;
    delete tmp_;
  }
  static std::string db() { return tmp_->file("study.db"); }
  static std::string out() { return tmp_->file("report"); }
  static YAML::Node json() { return YAML::LoadFile(out() + "/report.json"); }

  static TempDir* tmp_;
  static Differences* differences_;
  static int status_;
};
TempDir* ReportOfStudy::tmp_ = nullptr;
Differences* ReportOfStudy::differences_ = nullptr;
int ReportOfStudy::status_ = -1;

TEST_F(ReportOfStudy, EveryReferencedPlotExistsAndTheHtmlIsSelfContained) {
  ASSERT_EQ(status_, 0);
  const std::string md = readFile(out() + "/report.md");
  const std::regex image(R"(\]\((plots/[^)]+\.(png|svg))\))");
  std::set<std::string> referenced;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), image); it != std::sregex_iterator(); ++it)
    referenced.insert((*it)[1].str());
  EXPECT_GE(referenced.size(), 8u) << md;  // maps, tracking, Pareto, Fig. 4, boundary: PNG and SVG each
  for (const std::string& plot : referenced) {
    ASSERT_TRUE(fs::is_regular_file(out() + "/" + plot)) << plot;
    EXPECT_GT(fs::file_size(out() + "/" + plot), 1000u) << plot;
  }
  for (const char* name : {"success-kp-cop_x", "stability-boundary", "com-admittance", "pareto", "tracking-kp"})
    EXPECT_TRUE(referenced.contains(std::string("plots/") + name + ".png")) << name;
  const std::string html = readFile(out() + "/report.html");
  size_t embedded = 0;
  for (size_t at = html.find("src=\"data:image/png;base64,"); at != std::string::npos;
       at = html.find("src=\"data:image/png;base64,", at + 1))
    ++embedded;
  EXPECT_EQ(embedded * 2, referenced.size());
  EXPECT_EQ(html.find("src=\"plots/"), std::string::npos);
  EXPECT_NE(md.find("**ideal** at 1000 Hz physics"), std::string::npos);
  EXPECT_NE(md.find("`stairlab rerun " + db() + " "), std::string::npos);
  EXPECT_NE(md.find("What this data cannot say"), std::string::npos);
  EXPECT_NE(md.find("kz"), std::string::npos);  // named among the gains never varied
}

TEST_F(ReportOfStudy, ConfidenceIntervalOnSeedReplicatesCoversTheKnownDifference) {
  ASSERT_EQ(status_, 0);
  const YAML::Node rows = json()["com_admittance"];
  ASSERT_EQ(rows.size(), 4u);  // 2 rises x 2 metrics
  for (const auto& row : rows) {
    const double h = row["height_m"].as<double>();
    const std::string metric = row["metric"].as<std::string>();
    const YAML::Node ci = row["interval"];
    ASSERT_TRUE(ci.IsMap());
    EXPECT_EQ(ci["n"].as<int>(), kSeeds);
    const double low = ci["ci_low"].as<double>(), high = ci["ci_high"].as<double>();
    const double known = metric == "dcm_error_rms_m" ? kComEffect_m : 0.0;
    EXPECT_LT(low, known) << h << " " << metric;
    EXPECT_GT(high, known) << h << " " << metric;
    // The paired t interval computed here from the written differences and the tabulated quantile.
    const std::vector<double>& d = differences_->at({h, metric});
    double mean = 0.0, squares = 0.0;
    for (const double x : d) mean += x / static_cast<double>(d.size());
    for (const double x : d) squares += (x - mean) * (x - mean);
    const double half = kT975Df7 * std::sqrt(squares / static_cast<double>(d.size() - 1) / static_cast<double>(d.size()));
    constexpr double kTolerance_m = 1e-8;  // the quantile's 7 digits times a half-width below 1 mm
    EXPECT_NEAR(low, mean - half, kTolerance_m);
    EXPECT_NEAR(high, mean + half, kTolerance_m);
    if (known > 0.0) {
      EXPECT_GT(low, 0.0);
      EXPECT_EQ(row["verdict"].as<std::string>().rfind("agrees", 0), 0u);
    } else {
      EXPECT_EQ(row["verdict"].as<std::string>().rfind("inconclusive", 0), 0u);
    }
  }
}

TEST_F(ReportOfStudy, FindsAPlantedStabilityBoundary) {
  ASSERT_EQ(status_, 0);
  const YAML::Node boundary = json()["boundary"];
  ASSERT_EQ(boundary.size(), 2u);
  for (const auto& b : boundary) {
    EXPECT_EQ(b["verdict"].as<std::string>().rfind("agrees", 0), 0u);
    const YAML::Node lines = b["lines"];
    ASSERT_EQ(lines.size(), 3u);
    const double expected_first_fall[] = {30.0, 15.0, 8.0};
    const double expected_stable[] = {15.0, 8.0, 5.0};
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(lines[i]["kp_first_fall"].as<double>(), expected_first_fall[i]);
      EXPECT_DOUBLE_EQ(lines[i]["kp_stable_up_to"].as<double>(), expected_stable[i]);
    }
  }
}

// The oscillation onset of the kp x A_cop section on a kp x A_cop x 3 seeds database: the DCM
// error above ~2 Hz rises slowly with kp (1 + 0.01 kp: at most 1.38 times kp 5's at kp 45, under
// the 1.5 ratio) and doubles once kp * A_cop > 0.25; on seed 2, A_cop 0.01, kp 20 misses a step.
// So: no onset up to kp 45 at A_cop 0.005; kp 30 on seeds 0, 1 and kp 20 on seed 2 at 0.01 (the
// seeds disagree); kp 20 on every seed at 0.02 (kp 10: 0.1 only).
TEST(ReportCommand, GivesTheOscillationOnsetPerACopAndSeed) {
  TempDir tmp;
  {
    SyntheticDatabase db(tmp.file("onset.db"));
    for (const double cop : {0.005, 0.01, 0.02})
      for (const double kp : {5.0, 10.0, 20.0, 30.0, 45.0})
        for (const unsigned seed : {0u, 1u, 2u}) {
          SyntheticRun r;
          r.kp = kp;
          r.cop = cop;
          r.seed = seed;
          r.dcm_error_hf_rms_m = 0.003 * (1.0 + 0.1 * seed) * (1.0 + 0.01 * kp) * (kp * cop > 0.25 + 1e-9 ? 2.0 : 1.0);
          r.missed_step = seed == 2 && cop == 0.01 && kp == 20.0;
          db.add(r);
        }
  }
  const std::string out = tmp.file("report");
  ASSERT_EQ(runReportCommand({tmp.file("onset.db"), out}), 0);
  const std::string md = readFile(out + "/report.md");
  EXPECT_NE(md.find("- A_cop 0.005: no onset up to kp 45 on seeds 0, 1, 2\n"), std::string::npos) << md;
  EXPECT_NE(md.find("- A_cop 0.01: onset kp 20 on seed 2 (fails); kp 30 on seeds 0, 1 (oscillates)\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- A_cop 0.02: onset kp 20 on seeds 0, 1, 2 (oscillates)\n"), std::string::npos) << md;
  EXPECT_NE(md.find("exceeds 1.5 times that of the lowest kp run"), std::string::npos);
  const YAML::Node lines = YAML::LoadFile(out + "/report.json")["boundary"][0]["lines"];
  ASSERT_EQ(lines.size(), 3u);
  const YAML::Node split = lines[1]["onset"];
  ASSERT_EQ(split.size(), 2u);
  EXPECT_DOUBLE_EQ(split[0]["kp_onset"].as<double>(), 20.0);
  EXPECT_EQ(split[0]["failed_seeds"].size(), 1u);
  EXPECT_DOUBLE_EQ(split[1]["kp_onset"].as<double>(), 30.0);
  EXPECT_EQ(split[1]["oscillating_seeds"].size(), 2u);
  EXPECT_TRUE(lines[0]["onset"][0]["kp_onset"].IsNull());
  // The oscillation metric is among the tracking curves.
  EXPECT_NE(md.find("DCM error RMS above ~2 Hz against kp"), std::string::npos) << md;
}

TEST(ReportCommand, MarksTheTunedOptimumOfATuningTable) {
  TempDir tmp;
  {
    SyntheticDatabase db(tmp.file("tuned.db"));
    for (const double h : {0.10, 0.185})
      for (const double kp : {3.0, 5.0, 8.0}) {
        SyntheticRun r;
        r.height_m = h;
        r.kp = kp;
        r.fell = h > 0.15 && kp < 4.0;
        r.dcm_error_rms_m = 0.01 / kp;
        db.add(r);
      }
  }
  {
    // The tables and columns agreed with `stairlab tune`.
    ResultsDatabase db = ResultsDatabase::open(tmp.file("tuned.db"));
    db.query("CREATE TABLE tunings(id INTEGER PRIMARY KEY, experiment TEXT, spec_hash TEXT UNIQUE, algorithm TEXT,"
             " objective TEXT, variables_json TEXT, status TEXT, best_evaluation INTEGER)");
    db.query("CREATE TABLE tune_evaluations(tuning_id INTEGER, idx INTEGER, params_json TEXT, objective REAL,"
             " falls INTEGER, runs INTEGER, PRIMARY KEY(tuning_id, idx))");
    db.query("INSERT INTO tunings VALUES (1, 'synthetic', 'h', 'LN_BOBYQA', 'dcm_error_rms_m', '{}', 'done', 1)");
    db.query("INSERT INTO tune_evaluations VALUES (1, 0, '{\"stabilizer.dcm.kp\": 5}', 0.002, 0, 2),"
             " (1, 1, '{\"stabilizer.dcm.kp\": 8}', 0.00125, 0, 2)");
  }
  const std::string out = tmp.file("report");
  ASSERT_FALSE(fs::exists(tmp.file("tuned.db-wal")));
  ASSERT_EQ(runReportCommand({tmp.file("tuned.db"), out}), 0);
  EXPECT_FALSE(fs::exists(tmp.file("tuned.db-wal")) || fs::exists(tmp.file("tuned.db-shm")))
      << "reading the database (C++ and Python) left -wal/-shm beside it";
  const YAML::Node json = YAML::LoadFile(out + "/report.json");
  ASSERT_EQ(json["tunings"].size(), 1u);
  EXPECT_DOUBLE_EQ(json["tunings"][0]["best_params"]["stabilizer.dcm.kp"].as<double>(), 8.0);
  EXPECT_DOUBLE_EQ(json["highest_step"]["tuned"]["highest_climbed_m"].as<double>(), 0.185);
  const std::string md = readFile(out + "/report.md");
  EXPECT_NE(md.find("tuned optimum, 0.185 m"), std::string::npos) << md;
  EXPECT_NE(md.find("Tuning 1 (synthetic, LN_BOBYQA"), std::string::npos);
}

// Push limits (`stairlab push-limit`) are a section of their own: a table per point, one row per
// direction, a column per noise seed, the smallest limit last; none without the table.
TEST(ReportCommand, ShowsThePushLimitsOfEachPoint) {
  TempDir tmp;
  {
    SyntheticDatabase db(tmp.file("push.db"));
    for (const double kp : {3.0, 5.0}) {
      SyntheticRun r;
      r.kp = kp;
      db.add(r);
    }
  }
  {
    ResultsDatabase db = ResultsDatabase::open(tmp.file("push.db"));
    PushLimitStore store(db);
    PushLimitRow row;
    row.experiment = "synthetic";
    row.point_hash = "p";
    row.push_tread = 3;
    row.push_phase = 0.5;
    row.push_duration_s = 0.1;
    row.max_impulse_ns = 32;
    row.tolerance_ns = 1;
    const struct {
      const char* direction;
      unsigned seed;
      double survived, fell;
    } limits[] = {{"forward", 0, 12.5, 13.5}, {"forward", 1, 11, 12}, {"left", 0, 32, INFINITY}, {"left", 1, 0, 0}};
    for (const auto& l : limits) {
      row.direction = l.direction;
      row.noise_seed = l.seed;
      row.survived_ns = l.survived;
      row.fell_ns = l.fell;
      store.record(row);
    }
    store.record(row);  // the same key again replaces the row
  }
  const std::string out = tmp.file("report");
  ASSERT_EQ(runReportCommand({tmp.file("push.db"), out}), 0);
  const std::string md = readFile(out + "/report.md");
  EXPECT_NE(md.find("## Push limits"), std::string::npos) << md;
  EXPECT_NE(md.find("| forward | 12.5 (13.5) | 11 (12) | 11 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| left | >= 32 | fell unpushed | 0 |"), std::string::npos) << md;
  const YAML::Node json = YAML::LoadFile(out + "/report.json");
  ASSERT_EQ(json["push_limits"].size(), 1u);
  EXPECT_EQ(json["push_limits"][0]["rows"].size(), 4u);
  // Without the table, no section.
  TempDir bare;
  {
    SyntheticDatabase db(bare.file("bare.db"));
    for (const double kp : {3.0, 5.0}) {
      SyntheticRun r;
      r.kp = kp;
      db.add(r);
    }
  }
  ASSERT_EQ(runReportCommand({bare.file("bare.db"), bare.file("report")}), 0);
  EXPECT_EQ(readFile(bare.file("report") + "/report.md").find("Push limits"), std::string::npos);
}

TEST(ReportCommand, EmptyDatabaseGivesAReportSayingSo) {
  TempDir tmp;
  { ResultsDatabase::open(tmp.file("empty.db")); }
  const std::string out = tmp.file("report");
  ASSERT_EQ(runReportCommand({tmp.file("empty.db"), out}), 0);
  EXPECT_NE(readFile(out + "/report.md").find("holds no finished run"), std::string::npos);
  EXPECT_NE(readFile(out + "/report.html").find("holds no finished run"), std::string::npos);
}

TEST(ReportCommand, OneRunDatabaseGivesAReportSayingSo) {
  TempDir tmp;
  { SyntheticDatabase(tmp.file("one.db")).add(SyntheticRun{}); }
  const std::string out = tmp.file("report");
  ASSERT_EQ(runReportCommand({tmp.file("one.db"), out}), 0);
  const std::string md = readFile(out + "/report.md");
  EXPECT_NE(md.find("holds one finished run"), std::string::npos);
  EXPECT_NE(md.find("| dcm_error_rms_m | "), std::string::npos) << md;
  // The run's metrics in the order and with the units of the metric field list, which the report
  // read from DIR/outputs.json (`stairlab outputs --json`'s "metrics" array).
  const YAML::Node outputs = YAML::LoadFile(out + "/outputs.json")["metrics"];
  std::vector<std::string> keys;
  ClosedLoopMetrics metrics;
  visitFields(metrics, [&](const char* key, const auto&, const FieldInfo& info) {
    keys.emplace_back(key);
    ASSERT_EQ(outputs[keys.size() - 1]["unit"].as<std::string>(), info.unit) << key;
  });
  ASSERT_EQ(outputs.size(), keys.size());
  for (size_t i = 0; i < keys.size(); ++i) EXPECT_EQ(outputs[i]["key"].as<std::string>(), keys[i]);
  EXPECT_LT(md.find("| fell | "), md.find("| dcm_error_rms_m | ")) << "field-list order, not alphabetical";
  EXPECT_NE(md.find(" | m |"), std::string::npos) << "a unit column";
}

// Two experiments in one database: reported as one study with a line saying so, or one of them
// with --experiment; an experiment the database does not hold is a one-line error, nothing written.
TEST(ReportCommand, ReportsOneExperimentOfSeveralOnRequest) {
  TempDir tmp;
  const std::string db = tmp.file("two.db");
  {
    SyntheticDatabase alpha(db, "alpha");
    for (double kp : {4.0, 6.0}) alpha.add(SyntheticRun{.kp = kp});
  }
  {
    SyntheticDatabase beta(db, "beta");
    for (double kp : {3.0, 5.0, 8.0}) beta.add(SyntheticRun{.kp = kp});
  }
  ASSERT_EQ(runReportCommand({db, tmp.file("all")}), 0);
  const std::string all = readFile(tmp.file("all") + "/report.md");
  EXPECT_NE(all.find("Runs in the database: 5 done. Experiments: alpha, beta."), std::string::npos) << all;
  EXPECT_NE(all.find("holds 2 experiments; this report treats their runs as one study"), std::string::npos);

  ASSERT_EQ(runReportCommand({db, tmp.file("beta"), "beta"}), 0);
  const std::string beta = readFile(tmp.file("beta") + "/report.md");
  EXPECT_NE(beta.find("Runs of experiment `beta`: 3 done (the database holds alpha, beta)."), std::string::npos) << beta;
  EXPECT_EQ(beta.find("one study"), std::string::npos);

  EXPECT_EQ(runReportCommand({db, tmp.file("gamma"), "gamma"}), 2);
  EXPECT_FALSE(fs::exists(tmp.file("gamma")));
}

TEST(ReportCommand, RefusesWhatIsNoDatabase) {
  TempDir tmp;
  { std::ofstream(tmp.file("notes.db")) << "not sqlite\n"; }
  EXPECT_EQ(runReportCommand({tmp.file("notes.db"), tmp.file("report")}), 2);
  EXPECT_EQ(runReportCommand({tmp.file("missing.db"), tmp.file("report")}), 2);
  EXPECT_FALSE(fs::exists(tmp.file("report")));
}

}  // namespace
}  // namespace stairlab
