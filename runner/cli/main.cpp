// stairlab: offline experiments on the HRP-4 stair-climbing stabilizer of Caron et al. (ICRA 2019).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include <CLI/CLI.hpp>

#include "runner/cli/BenchCommand.h"
#include "runner/common/CommandLineNumber.h"
#include "runner/common/DataRoot.h"
#include "runner/common/ExitCode.h"
#include "runner/cli/OutputsCommand.h"
#include "runner/common/OutputFields.h"
#include "runner/common/OutputFile.h"
#include "runner/common/StandardStreams.h"
#include "runner/common/StorageError.h"
#include "runner/cli/KeysCommand.h"
#include "runner/sim/SimWorld.h"
#include "runner/sim/ClosedLoop.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/common/Json.h"
#include "runner/plot/PlotCommand.h"
#include "runner/cluster/SlurmCommand.h"
#include "runner/replay/FilmstripCommand.h"
#include "runner/replay/ReplayCommand.h"
#include "runner/report/ReportCommand.h"
#include "runner/store/CompareCommand.h"
#include "runner/store/MergeCommand.h"
#include "runner/store/QueryCommands.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/cli/RerunCommand.h"
#include "runner/sweep/SweepCommand.h"
#include "runner/tune/TuneCommand.h"
#include "runner/sim/Stand.h"
#include "runner/experiment/YamlConfig.h"

namespace stairlab {
namespace {

constexpr double kMaxStandDuration_s = 3600.0;  // an hour of simulated standing: beyond, a typo
constexpr double kMaxBenchSeconds = 600.0;     // the paper's climb records in 17 s

// An output file given on the command line: refused before anything runs when it is a folder.
void requireFilePath(const char* option, const std::string& path) {
  std::error_code error;
  if (!path.empty() && !isStdoutPath(path) && std::filesystem::is_directory(path, error))
    throw CommandLineError(std::string("command line: option '") + option + "': '" + path +
                           "' is a directory, expected a file path");
}

SceneConfig loadScene(const std::string& path) {
  SceneConfig scene;
  readYaml(loadYamlFile(path, "scene"), scene, path, "scene");
  checkDomains(scene, "scene", [&](const std::string&) { return path; });
  return scene;
}

// `engine` empty: the controller's model; "bullet" or "mujoco": mass and CoM as that engine holds them.
int commandModel(const std::string& urdf, const std::string& half_sitting_path, bool json, const std::string& engine) {
  const RobotModel model = loadRobotModel(urdf);
  for (const char* frame : {"l_sole", "r_sole"}) model.requireFrame(frame);
  const Eigen::VectorXd half_sitting = loadHalfSitting(model, half_sitting_path);
  Configuration q(model);
  q.joints_rad = half_sitting;
  KinematicsData data(model);
  forwardKinematics(model, q, data);
  std::vector<std::string> names;
  JsonObject posture;
  for (const auto& joint : model.joints) names.push_back(joint.name);
  for (int j = 0; j < model.numJoints(); ++j) posture.add(model.joints[j].name, half_sitting[j]);
  double half_length = 0.0, half_width = 0.0;
  for (const auto& c : model.collisions)
    if (c.type == CollisionShape::Type::kBox && model.bodies[c.body].name == model.bodies[model.frames[model.requireFrame("l_sole")].body].name) {
      half_length = 0.5 * c.box_size_m.x();
      half_width = 0.5 * c.box_size_m.y();
    }
  JsonObject sole;
  sole.add("half_length_m", half_length).add("half_width_m", half_width);
  double mass_kg = model.mass_kg;
  Eigen::Vector3d com = centerOfMass(data);
  if (!engine.empty()) {
    SceneConfig scene;
    scene.engine = engine;
    const std::unique_ptr<SimWorld> world = makeSimWorld(urdf, scene);
    Configuration q_sim(world->simModel());
    q_sim.joints_rad = half_sitting;
    world->setConfiguration(q_sim);
    mass_kg = world->engineMass_kg();
    com = world->engineCom_W();
  }
  JsonObject out;
  out.add("urdf", urdf)
      .add("mass_kg", mass_kg)
      .add("num_joints", model.numJoints())
      .add("joints", names)
      .add("half_sitting", posture)
      .add("com_half_sitting_m", Eigen::VectorXd(com))
      .add("sole", sole);
  if (json) {
    std::cout << out.str() << "\n";
  } else {
    std::printf("urdf                %s\nmass_kg             %.4f\nnum_joints          %d\n", urdf.c_str(), mass_kg,
                model.numJoints());
    std::printf("com_half_sitting_m  %.4f %.4f %.4f (root link frame)\n", com.x(), com.y(), com.z());
    std::printf("sole                half_length_m %.4f, half_width_m %.4f\njoints / half_sitting (rad)\n", half_length,
                half_width);
    for (int j = 0; j < model.numJoints(); ++j) std::printf("  %-14s % .4f\n", names[j].c_str(), half_sitting[j]);
  }
  return 0;
}

int commandStand(const std::string& urdf, const std::string& half_sitting_path, const std::string& scene_path,
                 double duration_s, bool json, const std::string& out_path, const std::string& engine) {
  requireInRange("--duration", duration_s, positive(kMaxStandDuration_s), "s");
  requireFilePath("--out", out_path);
  SceneConfig scene = loadScene(scene_path);
  if (!engine.empty()) scene.engine = engine;
  const RobotModel model = loadRobotModel(urdf);
  const Configuration q0 = halfSittingOnGround(model, loadHalfSitting(model, half_sitting_path));
  const std::unique_ptr<SimWorld> world = makeSimWorld(urdf, scene);
  const StandResult r = runStand(*world, q0, duration_s);
  const std::string text = r.toJson().str();
  std::FILE* printout = printoutStream({out_path});
  if (json) {
    std::fprintf(printout, "%s\n", text.c_str());
  } else {
    std::fprintf(printout, "stand on %s\n%s", scene_path.c_str(), fieldsText(r).c_str());
  }
  if (!out_path.empty()) {
    writeOutputFile(out_path, text + "\n");
    if (!json && !isStdoutPath(out_path)) std::printf("wrote %s\n", out_path.c_str());
  }
  return 0;
}

int commandRun(const std::string& experiment_path, const std::vector<std::string>& overrides, const std::string& resolved,
               bool json, const std::string& trace_path, const std::string& out_path) {
  if (resolved.empty() == experiment_path.empty()) {
    std::fprintf(stderr, "stairlab: command line: run: expected an experiment file or --resolved FILE|-, not both\n");
    return kExitBadInput;
  }
  if (!resolved.empty() && !overrides.empty()) {
    std::fprintf(stderr, "stairlab: command line: run --resolved: overrides are not allowed (the config is complete)\n");
    return kExitBadInput;
  }
  requireFilePath("--out", out_path);
  requireFilePath("--trace", trace_path);
  requireOneStdout("--out", out_path, "--trace", trace_path);
  const ExperimentConfig experiment =
      resolved.empty() ? loadExperiment(experiment_path, overrides) : loadResolvedConfigFile(resolved);
  ClosedLoopSetup setup = closedLoopSetup(experiment);
  setup.trace_path = trace_path;
  const ClosedLoopMetrics m = runClosedLoop(setup);
  JsonObject params;
  for (const auto& [key, value] : flattenedParameters(experiment)) params.add(key, value);
  JsonObject result;
  result.add("status", "done").add("experiment", experiment.name).add("params", params).add("metrics", m.toJson());
  std::FILE* printout = printoutStream({out_path, trace_path});
  if (json) {
    std::fprintf(printout, "%s\n", result.str().c_str());
  } else {
    // Which files ran: an asset beside the experiment wins over stairlab's own (ExperimentConfig.h).
    std::fprintf(printout, "loaded %s (robot %s, scene %s)\n", resolved.empty() ? experiment_path.c_str() : resolved.c_str(),
                 experiment.robot.urdf.c_str(), experiment.scene_file.empty() ? "inline" : experiment.scene_file.c_str());
    std::fprintf(printout, "%s: %s\n%s", experiment.name.c_str(), m.fell ? "fell" : "completed", fieldsText(m).c_str());
  }
  if (!out_path.empty()) writeOutputFile(out_path, result.str() + "\n");
  return 0;
}

// One line for a command line CLI11 refused: an unknown subcommand or option by name, otherwise
// CLI11's text prefixed with the subcommand.
std::string parseErrorMessage(const CLI::App& app, int argc, char** argv, const CLI::ParseError& e) {
  std::set<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.insert(sub->get_name());
  int first = 1;
  while (first < argc && argv[first][0] == '-') ++first;  // options of the main command
  if (first >= argc) {
    if (argc > 1 && std::string(argv[1]) != "--help")
      return std::string("unknown option '") + argv[1] + "' (see stairlab --help)";
    return "a subcommand is required (see stairlab --help)";
  }
  if (first > 1) return std::string("unknown option '") + argv[1] + "' (see stairlab --help)";
  const std::string subcommand = argv[first];
  if (!names.contains(subcommand)) return "unknown subcommand '" + subcommand + "' (see stairlab --help)";
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    for (int i = first + 1; i < argc; ++i)
      if (argv[i][0] == '-' && argv[i][1] != '\0') {
        const std::string word = argv[i];
        const std::string option = word.substr(0, word.find('='));
        if (app.get_subcommand(subcommand)->get_option_no_throw(option) == nullptr)
          return subcommand + ": unknown option '" + option + "' (see stairlab " + subcommand + " --help)";
      }
  }
  return subcommand + ": " + e.what();
}

// "stairlab 0.1.0 (commit 0123456789ab, modified)": the project version and its checkout's commit.
std::string versionText() {
  const Provenance p = currentProvenance();
  std::string text = std::string("stairlab ") + p.stairlab_version + " (commit " +
                     (p.git_commit == "unknown" ? std::string("unknown") : p.git_commit.substr(0, 12));
  if (p.git_dirty == 1) text += ", modified";
  return text + ")";
}

// A lost printout makes a success (0, or 1: some runs failed) a storage failure (3).
int withStdoutChecked(int code) {
  const std::string error = stdoutWriteError();
  if (error.empty() || (code != kExitDone && code != kExitSomeRunsFailed)) return code;
  std::fprintf(stderr, "stairlab: %s\n", cannotWrite("-", "", error).c_str());
  return kExitStorageFailed;
}

int runCommandLine(int argc, char** argv) {
  CLI::App app{"stairlab: Bullet experiments on the HRP-4 stair-climbing stabilizer of Caron et al. (ICRA 2019)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", [] { return versionText(); }, "print the version and the commit, then exit");
  std::string urdf = defaultUrdfPath();
  std::string half_sitting = defaultHalfSittingPath();

  CLI::App* model = app.add_subcommand("model", "Print the robot model: mass, joints, half-sitting, CoM, sole");
  bool model_json = false;
  model->add_option("--urdf", urdf, "robot URDF")->capture_default_str();
  model->add_option("--half-sitting", half_sitting, "half-sitting posture (YAML)")->capture_default_str();
  model->add_flag("--json", model_json, "print JSON");
  std::string engine;
  model->add_option("--engine", engine, "mass and CoM as this engine holds them (default: the controller's model)")
      ->check(CLI::IsMember({"bullet", "mujoco"}));

  CLI::App* stand = app.add_subcommand("stand", "Hold half-sitting on a scene with the position servos; report drift, forces, CoPs, speed");
  std::string scene = dataPath("assets/scenes/flat.yaml");
  double duration_s = 10.0;
  bool stand_json = false;
  std::string out_path;
  stand->add_option("--scene", scene, "scene file (YAML)")->capture_default_str();
  stand->add_option("--duration", duration_s, "simulated time in s")->capture_default_str();
  stand->add_option("--urdf", urdf, "robot URDF")->capture_default_str();
  stand->add_option("--half-sitting", half_sitting, "half-sitting posture (YAML)")->capture_default_str();
  stand->add_option("--out", out_path, "also write the result as JSON to this file");
  stand->add_flag("--json", stand_json, "print JSON");
  stand->add_option("--engine", engine, "physics engine (default: the scene's scene.engine)")->check(CLI::IsMember({"bullet", "mujoco"}));

  CLI::App* run = app.add_subcommand("run", "One closed-loop experiment: stand, walk to and climb the stairs; print its metrics");
  std::string experiment_path, trace_path, run_out, run_resolved;
  std::vector<std::string> overrides;
  bool run_json = false;
  run->add_option("experiment", experiment_path, "experiment file (YAML)");
  run->add_option("--resolved", run_resolved, "run a resolved config written by `stairlab sweep` (FILE, or - for stdin)");
  run->add_option("overrides", overrides, "overrides section.key=value, e.g. stabilizer.dcm.kp=8 scene.step_height_m=0.15");
  run->add_flag("--json", run_json, "print {status, params, metrics} as JSON");
  run->add_option("--trace", trace_path, "write the time series at the control rate to this CSV file");
  run->add_option("--out", run_out, "also write the JSON result to this file");

  CLI::App* bench = app.add_subcommand("bench", "Time the controller on HRP-4 with inputs recorded on the paper's staircase (medians, p99 in us)");
  bool bench_json = false;
  double bench_seconds = 0.0;
  bench->add_flag("--json", bench_json, "print JSON");
  bench->add_option("--seconds", bench_seconds, "record only this much of the climb (0: all of it)")->capture_default_str();

  CLI::App* plot = app.add_subcommand("plot", "Plot traces like the paper's Figs. 4-6 (PNG, matplotlib)");
  std::vector<std::string> plot_traces;
  std::string plot_out = "results", plot_labels;
  plot->add_option("traces", plot_traces, "trace CSV files written by `stairlab run --trace`")->required();
  plot->add_option("--out", plot_out, "output directory")->capture_default_str();
  plot->add_option("--labels", plot_labels, "comma-separated labels of the traces (comparison figure)");

  CLI::App* outputs = app.add_subcommand("outputs", "List every output field (metrics, trace columns, stand, diagnostics) with unit and meaning");
  bool outputs_markdown = false;
  bool outputs_json = false;
  CLI::Option* outputs_markdown_flag = outputs->add_flag("--markdown", outputs_markdown, "print docs/outputs.md's Markdown tables");
  outputs->add_flag("--json", outputs_json, "print the lists as JSON (key, unit, values, doc, wall_clock per field)")
      ->excludes(outputs_markdown_flag);

  CLI::App* sweep = app.add_subcommand("sweep", "Run an experiment's sweep (and command-line axes) in parallel into an SQLite database, resumable");
  SweepOptions sweep_options;
  sweep->add_option("experiment", sweep_options.experiment_path, "experiment file (YAML) with an optional sweep: section")->required();
  sweep->add_option("overrides", sweep_options.args,
                    "key=value (fixed) or key=a,b,c / range(a,b,step) / linspace(a,b,n) / logspace(a,b,n) (sweep axes)");
  sweep->add_option("--db", sweep_options.db_path, "results database, e.g. results/NAME.db");
  sweep->add_option("--jobs", sweep_options.jobs, "parallel runs (default: the number of cores)");
  sweep->add_option("--shard", sweep_options.shard, "I/N or slurm: run only the points whose index is I mod N (own --db per shard)");
  CLI::Option* dry_run = sweep->add_flag("--dry-run", sweep_options.dry_run,
                                         "validate and count the runs, print the first few, run nothing");
  sweep->add_flag("--hashes", sweep_options.dry_run_hashes,
                  "with --dry-run: also resolve and hash every point, so repeated configs count once")
      ->needs(dry_run);
  sweep->add_flag("--retry-failed", sweep_options.retry_failed, "run again the points whose run errored");
  sweep->add_flag("--reclaim-other-hosts", sweep_options.reclaim_other_hosts,
                  "run again the runs another host left running in this database (that host's sweep is gone)");
  sweep->add_flag("--fail-fast", sweep_options.fail_fast, "stop starting runs at the first error");
  sweep->add_option("--run-timeout", sweep_options.run_timeout_s,
                    "wall-clock limit of one run in s, stored as error 'timeout' (default: 20 x simulated time + 60 s)");

  CLI::App* query = app.add_subcommand("query", "Run an SQL query on a results database (read-only); aligned table, CSV or JSON");
  std::string query_db, query_sql;
  bool query_csv = false, query_json = false;
  query->add_option("db", query_db, "results database")->required();
  query->add_option("sql", query_sql, "SQL, e.g. \"SELECT kp, step_height_m, dcm_error_rms_m FROM results WHERE fell = 0\"")->required();
  auto* csv_flag = query->add_flag("--csv", query_csv, "print CSV");
  query->add_flag("--json", query_json, "print JSON")->excludes(csv_flag);
  double query_timeout_s = kDefaultQueryTimeoutS;
  query->add_option("--timeout", query_timeout_s, "stop the query after this many seconds")->capture_default_str();

  CLI::App* export_cmd = app.add_subcommand("export", "Write the results view (one row per run) to a CSV file");
  std::string export_db, export_csv, export_where;
  export_cmd->add_option("db", export_db, "results database")->required();
  export_cmd->add_option("--csv", export_csv, "output CSV file")->required();
  export_cmd->add_option("--where", export_where, "SQL condition on the results view, e.g. \"fell = 0 AND kp > 3\"");
  double export_timeout_s = kDefaultQueryTimeoutS;
  export_cmd->add_option("--timeout", export_timeout_s, "stop the export's query after this many seconds")->capture_default_str();

  CLI::App* runs = app.add_subcommand("runs", "Summarise a results database: runs by status, best runs by DCM error");
  std::string runs_db;
  runs->add_option("db", runs_db, "results database")->required();

  CLI::App* report = app.add_subcommand("report", "Report what a results database says about the paper's tuning and claims (Markdown, HTML, plots)");
  ReportOptions report_options;
  report->add_option("db", report_options.db_path, "results database")->required();
  report->add_option("--out", report_options.out_dir, "output directory")->required();
  report->add_option("--experiment", report_options.experiment,
                     "report only this experiment's runs (default: every run, as one study)");

  CLI::App* keys = app.add_subcommand("keys", "Print every experiment key: type, unit, domain, default, meaning");
  bool keys_markdown = false;
  keys->add_flag("--markdown", keys_markdown, "print Markdown tables (docs/keys.md's)");
  std::string keys_pattern;
  keys->add_option("pattern", keys_pattern,
                   "only the keys that contain this text, or match it as a glob (* and ?), e.g. admittance or 'gait.*_s'");

  CLI::App* merge = app.add_subcommand("merge", "Merge shard databases of one sweep into one (idempotent; conflicts and running runs reported)");
  MergeOptions merge_options;
  merge->add_option("out", merge_options.out_path, "merged results database (created if absent)")->required();
  merge->add_option("shards", merge_options.shards, "shard databases (`sweep --shard`)")->required();

  CLI::App* slurm = app.add_subcommand("slurm", "Write (and --submit) a sweep as a Slurm job array of shards plus a merge job");
  SlurmOptions slurm_options;
  slurm->add_option("experiment", slurm_options.experiment_path, "experiment file (YAML)")->required();
  slurm->add_option("overrides", slurm_options.args, "key=value words, as for sweep");
  slurm->add_option("--db", slurm_options.db_path, "merged results database; scripts and shards go to DB-stem.slurm/")->required();
  slurm->add_option("--tasks", slurm_options.tasks, "array tasks (shards)")->required();
  slurm->add_option("--max-parallel", slurm_options.max_parallel, "at most this many tasks at once (0: no limit)");
  slurm->add_option("--partition", slurm_options.partition, "sbatch --partition");
  slurm->add_option("--time", slurm_options.time, "sbatch --time of each task and of the merge (e.g. 2:00:00)");
  slurm->add_option("--cpus-per-task", slurm_options.cpus_per_task, "CPUs per task, = the sweep's --jobs in it")->capture_default_str();
  slurm->add_flag("--retry-failed", slurm_options.retry_failed, "the tasks run errored runs again");
  slurm->add_flag("--submit", slurm_options.submit, "submit the array and the merge job (sbatch)");
  slurm->add_flag("--wait", slurm_options.wait, "with --submit: poll squeue until both end; exit status from the database");
  slurm->add_option("--poll", slurm_options.poll_s, "squeue polling period of --wait in s")->capture_default_str();
  CLI::App* replay = app.add_subcommand("replay", "Write a self-contained HTML page playing a traced run back in 3-D");
  ReplayOptions replay_options;
  replay->add_option("trace", replay_options.trace_path, "trace CSV of `stairlab run --trace`")->required();
  replay->add_option("--out", replay_options.out_path, "HTML file to write")->required();
  replay->add_option("--run", replay_options.run_json_path, "the run's JSON of `stairlab run --out` (default: beside the trace)");
  replay->add_option("--rate", replay_options.rate_hz, "frames per second of trace time in the page")->capture_default_str();
  CLI::App* filmstrip = app.add_subcommand("filmstrip", "Side-view strip of a traced run (PNG and SVG): silhouettes over the stairs");
  FilmstripOptions filmstrip_options;
  filmstrip->add_option("trace", filmstrip_options.trace_path, "trace CSV of `stairlab run --trace`")->required();
  filmstrip->add_option("--out", filmstrip_options.out_path, "PNG file to write")->required();
  filmstrip->add_option("--svg", filmstrip_options.svg_path, "SVG file to write (default: the PNG's name with .svg)");
  filmstrip->add_option("--run", filmstrip_options.run_json_path, "the run's JSON of `stairlab run --out` (default: beside the trace)");
  filmstrip->add_option("--frames", filmstrip_options.frames, "number of frames, evenly spaced (0: one per step, plus the fall)")->capture_default_str();
  CLI::App* tune_cmd = app.add_subcommand("tune", "Tune gains with NLopt over the objective's scenes into a results database, resumable");
  TuneOptions tune_options;
  tune_cmd->add_option("experiment", tune_options.experiment_path, "experiment file (YAML) with an optional tune: section")->required();
  tune_cmd->add_option("overrides", tune_options.overrides, "fixed overrides key=value of every run");
  tune_cmd->add_option("--db", tune_options.db_path, "results database, e.g. results/NAME.db")->required();
  int tune_budget = 0;
  CLI::Option* tune_budget_option =
      tune_cmd->add_option("--budget", tune_budget, "objective evaluations at most, >= 1 (default: tune.budget, 40)");
  tune_cmd->add_option("--algorithm", tune_options.algorithm, "NLopt algorithm (default: tune.algorithm, LN_BOBYQA)");
  tune_cmd->add_option("--jobs", tune_options.jobs, "parallel runs of one evaluation (default: the number of cores)");
  tune_cmd->add_option("--run-timeout", tune_options.run_timeout_s, "wall-clock limit of one run in s (as sweep)");

  CLI::App* rerun_cmd = app.add_subcommand("rerun", "Run one stored run's resolved config again; compare its metrics bit for bit, name changed provenance");
  RerunOptions rerun_options;
  rerun_cmd->add_option("db", rerun_options.db_path, "results database")->required();
  rerun_cmd->add_option("run_id", rerun_options.run_id, "run id (runs.id, the results view's run_id)")->required();
  rerun_cmd->add_option("--trace", rerun_options.trace_path, "write the time series to this CSV file");
  rerun_cmd->add_option("--plots", rerun_options.plots_dir, "plot the trace (DCM, ZMP) into this directory");
  rerun_cmd->add_option("--replay", rerun_options.replay_path, "write the 3-D replay page (HTML) of the run here");

  CLI::App* compare_cmd = app.add_subcommand("compare", "Line up the common configs of two databases (or two experiments) and print metric differences");
  CompareOptions compare_options;
  std::vector<std::string> compare_dbs, compare_experiments;
  compare_cmd->add_option("dbs", compare_dbs, "DB_A DB_B, or one DB with --experiments A B")->required()->expected(1, 2);
  compare_cmd->add_option("--experiments", compare_experiments, "two experiment names of one database")->expected(2);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "stairlab: %s\n", parseErrorMessage(app, argc, argv, e).c_str());
    return kExitBadInput;
  }
  try {
    if (keys->parsed()) return runKeysCommand(keys_markdown, keys_pattern);
    if (model->parsed()) return commandModel(urdf, half_sitting, model_json, engine);
    if (stand->parsed()) return commandStand(urdf, half_sitting, scene, duration_s, stand_json, out_path, engine);
    if (sweep->parsed()) {
      if (sweep_options.db_path.empty() && !sweep_options.dry_run) {
        std::fprintf(stderr, "stairlab: sweep: --db is required (e.g. --db results/NAME.db)\n");
        return kExitBadInput;
      }
      return runSweepCommand(sweep_options);
    }
    if (merge->parsed()) return runMergeCommand(merge_options);
    if (slurm->parsed()) return runSlurmCommand(slurm_options);
    if (tune_cmd->parsed()) {
      if (tune_budget_option->count() > 0) tune_options.budget = tune_budget;
      return runTuneCommand(tune_options);
    }
    if (rerun_cmd->parsed()) return runRerunCommand(rerun_options);
    if (compare_cmd->parsed()) {
      compare_options.db_a = compare_dbs[0];
      compare_options.db_b = compare_dbs.size() > 1 ? compare_dbs[1] : "";
      if (compare_experiments.size() == 2) compare_options.experiment_a = compare_experiments[0], compare_options.experiment_b = compare_experiments[1];
      return runCompareCommand(compare_options);
    }
    if (query->parsed()) return runQueryCommand(query_db, query_sql, query_csv ? "csv" : query_json ? "json" : "table", query_timeout_s);
    if (export_cmd->parsed()) return runExportCommand(export_db, export_csv, export_where, export_timeout_s);
    if (runs->parsed()) return runRunsCommand(runs_db);
    if (report->parsed()) return runReportCommand(report_options);
    if (plot->parsed()) return runPlotCommand(plot_traces, plot_out, plot_labels);
    if (bench->parsed()) {
      requireInRange("--seconds", bench_seconds, nonNegative(kMaxBenchSeconds), "s", " (0: the whole climb)");
      return runBenchCommand(bench_json, bench_seconds);
    }
    if (outputs->parsed()) return runOutputsCommand(outputs_markdown, outputs_json);
    if (replay->parsed()) return runReplayCommand(replay_options);
    if (filmstrip->parsed()) return runFilmstripCommand(filmstrip_options);
    if (run->parsed()) return commandRun(experiment_path, overrides, run_resolved, run_json, trace_path, run_out);
  } catch (const StorageError& e) {
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitStorageFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitBadInput;
  }
  return kExitBadInput;
}

}  // namespace
}  // namespace stairlab

int main(int argc, char** argv) {
  stairlab::reserveStandardStreams();
  return stairlab::withStdoutChecked(stairlab::runCommandLine(argc, argv));
}
