// The command lines of the results-database commands of runner/store: query, export, runs, merge
// and compare (one registration each).
#include <memory>
#include <string>
#include <vector>

#include "runner/cli/Command.h"
#include "runner/store/CompareCommand.h"
#include "runner/store/MergeCommand.h"
#include "runner/store/QueryCommands.h"

namespace stairlab {

Command registerQueryCommand(CLI::App& app) {
  CLI::App* query = app.add_subcommand("query", "Run an SQL query on a results database (read-only); aligned table, CSV or JSON");
  struct Options {
    std::string db, sql;
    bool csv = false, json = false;
    double timeout_s = kDefaultQueryTimeoutS;
  };
  auto o = std::make_shared<Options>();
  query->add_option("db", o->db, "results database")->required();
  query->add_option("sql", o->sql, "SQL, e.g. \"SELECT kp, step_height_m, dcm_error_rms_m FROM results WHERE fell = 0\"")->required();
  auto* csv_flag = query->add_flag("--csv", o->csv, "print CSV, each row as it is stepped");
  query->add_flag("--json", o->json, "print JSON, each row as it is stepped")->excludes(csv_flag);
  query->add_option("--timeout", o->timeout_s, "stop the query, the writing of its rows included, after this many seconds")->capture_default_str();
  return {query, [o] { return runQueryCommand(o->db, o->sql, o->csv ? "csv" : o->json ? "json" : "table", o->timeout_s); }};
}

Command registerExportCommand(CLI::App& app) {
  CLI::App* export_cmd = app.add_subcommand("export", "Write the results view (one row per run) to a CSV file");
  struct Options {
    std::string db, csv, where;
    double timeout_s = kDefaultQueryTimeoutS;
  };
  auto o = std::make_shared<Options>();
  export_cmd->add_option("db", o->db, "results database")->required();
  export_cmd->add_option("--csv", o->csv, "output CSV file")->required();
  export_cmd->add_option("--where", o->where, "SQL condition on the results view, e.g. \"fell = 0 AND kp > 3\"");
  export_cmd->add_option("--timeout", o->timeout_s, "stop the export (its query and the writing of its rows) after this many seconds")->capture_default_str();
  return {export_cmd, [o] { return runExportCommand(o->db, o->csv, o->where, o->timeout_s); }};
}

Command registerRunsCommand(CLI::App& app) {
  CLI::App* runs = app.add_subcommand("runs", "Summarise a results database: runs by status, best runs by DCM error");
  auto db = std::make_shared<std::string>();
  runs->add_option("db", *db, "results database")->required();
  return {runs, [db] { return runRunsCommand(*db); }};
}

Command registerMergeCommand(CLI::App& app) {
  CLI::App* merge = app.add_subcommand("merge", "Merge shard databases of one sweep into one (idempotent; conflicts and running runs reported)");
  auto o = std::make_shared<MergeOptions>();
  merge->add_option("out", o->out_path, "merged results database (created if absent)")->required();
  merge->add_option("shards", o->shards, "shard databases (`sweep --shard`)")->required();
  return {merge, [o] { return runMergeCommand(*o); }};
}

Command registerCompareCommand(CLI::App& app) {
  CLI::App* compare_cmd = app.add_subcommand("compare", "Line up the common configs of two databases (or two experiments) and print metric differences");
  struct Options {
    std::vector<std::string> dbs, experiments;
  };
  auto o = std::make_shared<Options>();
  compare_cmd->add_option("dbs", o->dbs, "DB_A DB_B, or one DB with --experiments A B")->required()->expected(1, 2);
  compare_cmd->add_option("--experiments", o->experiments, "two experiment names of one database")->expected(2);
  return {compare_cmd, [o] {
            CompareOptions compare;
            compare.db_a = o->dbs[0];
            compare.db_b = o->dbs.size() > 1 ? o->dbs[1] : "";
            if (o->experiments.size() == 2) compare.experiment_a = o->experiments[0], compare.experiment_b = o->experiments[1];
            return runCompareCommand(compare);
          }};
}

}  // namespace stairlab
