#include "runner/store/ShardMerge.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <set>
#include <string>
#include <vector>

#include "runner/config/ClosedLoopMetrics.h"

namespace stairlab {
namespace {

// A run status's rank: which of two runs of one config a merge keeps. 0: not merged.
constexpr const char* kRankSql =
    "CASE %s WHEN 'done' THEN 3 WHEN 'error' THEN 2 WHEN 'interrupted' THEN 1 ELSE 0 END";
// A tuning status's rank, likewise.
constexpr const char* kTuningRankSql =
    "CASE %s WHEN 'done' THEN 3 WHEN 'failed' THEN 2 WHEN 'interrupted' THEN 1 ELSE 0 END";

std::string rankOf(const std::string& column, const char* rank_sql = kRankSql) {
  std::string sql = rank_sql;
  return sql.replace(sql.find("%s"), 2, column);
}

bool hasTable(ResultsDatabase& db, const std::string& schema, const std::string& table) {
  return !db.query("SELECT 1 FROM " + schema + ".sqlite_master WHERE type = 'table' AND name = " + sqlStringLiteral(table))
              .rows.empty();
}

// The columns of `table` present in both schemas, but `excluded`: the merge copies what both know.
std::vector<std::string> commonColumns(ResultsDatabase& db, const std::string& table, const std::set<std::string>& excluded) {
  std::set<std::string> in_shard;
  for (const auto& row : db.query("PRAGMA shard.table_info(" + table + ")").rows) in_shard.insert(row[1].text);
  std::vector<std::string> columns;
  for (const auto& row : db.query("PRAGMA main.table_info(" + table + ")").rows)
    if (in_shard.count(row[1].text) && !excluded.count(row[1].text)) columns.push_back(sqlIdentifier(row[1].text));
  return columns;
}

std::string joined(const std::vector<std::string>& items, const std::string& prefix = "") {
  std::string text;
  for (const std::string& item : items) {
    if (!text.empty()) text += ", ";
    text += prefix;
    text += item;
  }
  return text;
}

int count(ResultsDatabase& db, const std::string& sql) { return std::stoi(db.query(sql).rows.at(0).at(0).text); }

std::string cellText(const QueryCell& cell) { return cell.type == QueryCell::Type::kNull ? "NULL" : cell.text; }

// The metrics of a conflicting pair that differ, output's value first.
std::string metricDifferences(ResultsDatabase& db, const std::string& out_run, const std::string& shard_run,
                              const std::string& compared) {
  const QueryResult rows = db.query(
      "SELECT n.name, o.value_real, o.value_text, s.value_real, s.value_text FROM"
      " (SELECT name FROM main.metrics WHERE run_id = " + out_run + " UNION SELECT name FROM shard.metrics WHERE run_id = " +
      shard_run + ") n LEFT JOIN main.metrics o ON o.run_id = " + out_run + " AND o.name = n.name"
      " LEFT JOIN shard.metrics s ON s.run_id = " + shard_run + " AND s.name = n.name"
      " WHERE (o.value_real IS NOT s.value_real OR o.value_text IS NOT s.value_text OR o.name IS NULL OR s.name IS NULL)"
      " AND " + compared + " ORDER BY n.name");
  std::string text;
  for (const auto& row : rows.rows) {
    const std::string a = row[1].type != QueryCell::Type::kNull ? row[1].text : cellText(row[2]);
    const std::string b = row[3].type != QueryCell::Type::kNull ? row[3].text : cellText(row[4]);
    if (!text.empty()) text += ", ";
    text += row[0].text + " " + a + " vs " + b;
  }
  return text;
}

// "COLUMN NOT IN ('a', 'b')": the metrics a comparison looks at.
std::string comparedMetrics(const std::string& column) {
  std::string list;
  for (const std::string& name : timingMetrics()) {
    if (!list.empty()) list += ", ";
    list += sqlStringLiteral(name);
  }
  return list.empty() ? "1" : column + " NOT IN (" + list + ")";
}

void mergeExperiments(ResultsDatabase& db, ShardMergeResult& r) {
  const std::vector<std::string> experiment_columns = commonColumns(db, "experiments", {"id"});
  const int experiments_before = count(db, "SELECT COUNT(*) FROM main.experiments");
  db.query("INSERT INTO main.experiments (" + joined(experiment_columns) + ") SELECT " + joined(experiment_columns, "s.") +
           " FROM shard.experiments s WHERE NOT EXISTS (SELECT 1 FROM main.experiments e WHERE e.name = s.name AND"
           " e.file_hash = s.file_hash) ORDER BY s.id");
  r.experiments_added = count(db, "SELECT COUNT(*) FROM main.experiments") - experiments_before;
}

// Runs with their parameters and metrics (which belong to the run: copied or replaced with it).
void mergeRuns(ResultsDatabase& db, ShardMergeResult& r) {
  const std::string compared = comparedMetrics("name");
  // One row per shard run: its counterpart in the output (if any) and what the merge does.
  db.query("DROP TABLE IF EXISTS temp.merge_pairs");
  db.query(
      "CREATE TEMP TABLE merge_pairs AS SELECT sr.id AS shard_run, r.id AS out_run, m.out_id AS out_experiment,"
      " sr.config_hash AS config_hash, m.name AS experiment, " + rankOf("sr.status") + " AS shard_rank, " +
      rankOf("r.status") + " AS out_rank, '' AS action"
      " FROM shard.runs sr JOIN (SELECT se.id AS shard_id, e.id AS out_id, e.name AS name FROM shard.experiments se"
      " JOIN main.experiments e ON e.name = se.name AND e.file_hash = se.file_hash) m ON m.shard_id = sr.experiment_id"
      " LEFT JOIN main.runs r ON r.experiment_id = m.out_id AND r.config_hash = sr.config_hash");
  db.query("UPDATE temp.merge_pairs SET action = CASE"
           " WHEN shard_rank = 0 THEN 'running'"
           " WHEN out_run IS NULL THEN 'insert'"
           " WHEN shard_rank > out_rank THEN 'update'"
           " WHEN shard_rank = 3 AND out_rank = 3 AND (EXISTS (SELECT name, value_real, value_text FROM shard.metrics"
           "   WHERE run_id = shard_run AND " + compared + " EXCEPT SELECT name, value_real, value_text FROM main.metrics"
           "   WHERE run_id = out_run AND " + compared + ") OR EXISTS (SELECT name, value_real, value_text FROM main.metrics"
           "   WHERE run_id = out_run AND " + compared + " EXCEPT SELECT name, value_real, value_text FROM shard.metrics"
           "   WHERE run_id = shard_run AND " + compared + ")) THEN 'conflict'"
           " ELSE 'unchanged' END");

  const std::vector<std::string> run_columns = commonColumns(db, "runs", {"id", "experiment_id"});
  db.query("INSERT INTO main.runs (experiment_id, " + joined(run_columns) + ") SELECT p.out_experiment, " +
           joined(run_columns, "s.") +
           " FROM temp.merge_pairs p JOIN shard.runs s ON s.id = p.shard_run WHERE p.action = 'insert' ORDER BY s.id");
  db.query("UPDATE temp.merge_pairs SET out_run = (SELECT id FROM main.runs r WHERE r.experiment_id = out_experiment AND"
           " r.config_hash = merge_pairs.config_hash) WHERE action = 'insert'");
  db.query("DELETE FROM main.parameters WHERE run_id IN (SELECT out_run FROM temp.merge_pairs WHERE action = 'update')");
  db.query("DELETE FROM main.metrics WHERE run_id IN (SELECT out_run FROM temp.merge_pairs WHERE action = 'update')");
  db.query("UPDATE main.runs SET (" + joined(run_columns) + ") = (SELECT " + joined(run_columns, "s.") +
           " FROM temp.merge_pairs p JOIN shard.runs s ON s.id = p.shard_run WHERE p.out_run = runs.id)"
           " WHERE id IN (SELECT out_run FROM temp.merge_pairs WHERE action = 'update')");
  const std::vector<std::string> parameter_columns = commonColumns(db, "parameters", {"run_id"});
  const std::vector<std::string> metric_columns = commonColumns(db, "metrics", {"run_id"});
  db.query("INSERT INTO main.parameters (run_id, " + joined(parameter_columns) + ") SELECT p.out_run, " +
           joined(parameter_columns, "s.") +
           " FROM temp.merge_pairs p JOIN shard.parameters s ON s.run_id = p.shard_run WHERE p.action IN ('insert', 'update')");
  db.query("INSERT INTO main.metrics (run_id, " + joined(metric_columns) + ") SELECT p.out_run, " +
           joined(metric_columns, "s.") +
           " FROM temp.merge_pairs p JOIN shard.metrics s ON s.run_id = p.shard_run WHERE p.action IN ('insert', 'update')");

  for (const auto& row : db.query("SELECT action, COUNT(*) FROM temp.merge_pairs GROUP BY action").rows) {
    const int n = std::stoi(row[1].text);
    if (row[0].text == "insert") r.added = n;
    if (row[0].text == "update") r.updated = n;
    if (row[0].text == "unchanged") r.unchanged = n;
    if (row[0].text == "running") r.running = n;
  }
  for (const auto& row :
       db.query("SELECT experiment, config_hash, out_run, shard_run FROM temp.merge_pairs WHERE action = 'conflict'"
                " ORDER BY shard_run").rows)
    r.conflicts.push_back({row[0].text, row[1].text, metricDifferences(db, row[2].text, row[3].text, comparedMetrics("n.name"))});
  db.query("DROP TABLE temp.merge_pairs");
}

// The results view's columns, in the order the shard gave them (so names resolve alike).
void mergeResultColumns(ResultsDatabase& db, ShardMergeResult&) {
  std::vector<std::string> parameter_keys, metric_names;
  for (const auto& row : db.query("SELECT source, key FROM shard.result_columns ORDER BY position").rows)
    (row[0].text == "parameter" ? parameter_keys : metric_names).push_back(row[1].text);
  if (!parameter_keys.empty() || !metric_names.empty()) db.addResultColumns(parameter_keys, metric_names);
}

// Tunings with their evaluations, the evaluations' tuning_id the output's id of their tuning.
void mergeTunings(ResultsDatabase& db, ShardMergeResult& r) {
  if (!hasTable(db, "shard", "tunings")) return;
  r.has_tunings = true;
  db.ensureTuningTables();
  // A shard whose tune_evaluations table is missing (a tuning killed between the two CREATEs of
  // an earlier stairlab) has no evaluations.
  const std::string evaluations =
      hasTable(db, "shard", "tune_evaluations") ? "shard.tune_evaluations" : "(SELECT * FROM main.tune_evaluations WHERE 0)";
  const std::string same_evaluation =
      "oe.idx = se.idx AND oe.params_json IS se.params_json AND oe.objective IS se.objective AND oe.falls IS se.falls"
      " AND oe.runs IS se.runs";
  db.query("DROP TABLE IF EXISTS temp.merge_tunings");
  db.query("CREATE TEMP TABLE merge_tunings AS SELECT s.id AS shard_tuning, t.id AS out_tuning, s.spec_hash AS spec_hash,"
           " s.experiment AS experiment, " + rankOf("s.status", kTuningRankSql) + " AS shard_rank, " +
           rankOf("t.status", kTuningRankSql) + " AS out_rank,"
           " (SELECT COUNT(*) FROM " + evaluations + " se WHERE se.tuning_id = s.id) AS shard_count,"
           " (SELECT COUNT(*) FROM main.tune_evaluations oe WHERE oe.tuning_id = t.id) AS out_count,"
           " (SELECT COUNT(*) FROM " + evaluations + " se JOIN main.tune_evaluations oe ON oe.tuning_id = t.id AND " +
           same_evaluation + " WHERE se.tuning_id = s.id) AS common,"
           " (SELECT MIN(se.idx) FROM " + evaluations + " se WHERE se.tuning_id = s.id AND NOT EXISTS (SELECT 1 FROM"
           " main.tune_evaluations oe WHERE oe.tuning_id = t.id AND " + same_evaluation + ")) AS first_difference,"
           " '' AS action FROM shard.tunings s LEFT JOIN main.tunings t ON t.spec_hash = s.spec_hash");
  db.query("UPDATE temp.merge_tunings SET action = CASE"
           " WHEN shard_rank = 0 THEN 'running'"
           " WHEN out_tuning IS NULL THEN 'insert'"
           " WHEN shard_rank > out_rank THEN 'update'"
           " WHEN shard_rank < out_rank THEN 'unchanged'"
           " WHEN common = out_count AND shard_count > out_count THEN 'update'"
           " WHEN common = shard_count THEN 'unchanged'"
           " ELSE 'conflict' END");

  const std::vector<std::string> tuning_columns = commonColumns(db, "tunings", {"id"});
  db.query("INSERT INTO main.tunings (" + joined(tuning_columns) + ") SELECT " + joined(tuning_columns, "s.") +
           " FROM temp.merge_tunings p JOIN shard.tunings s ON s.id = p.shard_tuning WHERE p.action = 'insert' ORDER BY s.id");
  db.query("UPDATE temp.merge_tunings SET out_tuning = (SELECT id FROM main.tunings t WHERE t.spec_hash ="
           " merge_tunings.spec_hash) WHERE action = 'insert'");
  db.query("DELETE FROM main.tune_evaluations WHERE tuning_id IN (SELECT out_tuning FROM temp.merge_tunings WHERE"
           " action = 'update')");
  db.query("UPDATE main.tunings SET (" + joined(tuning_columns) + ") = (SELECT " + joined(tuning_columns, "s.") +
           " FROM temp.merge_tunings p JOIN shard.tunings s ON s.id = p.shard_tuning WHERE p.out_tuning = tunings.id)"
           " WHERE id IN (SELECT out_tuning FROM temp.merge_tunings WHERE action = 'update')");
  std::vector<std::string> evaluation_columns;
  for (const SchemaTable& table : ResultsDatabase::schemaTables())
    if (table.name == "tune_evaluations")
      for (const std::string& column : table.columns)
        if (column != "tuning_id") evaluation_columns.push_back(sqlIdentifier(column));
  db.query("INSERT INTO main.tune_evaluations (tuning_id, " + joined(evaluation_columns) + ") SELECT p.out_tuning, " +
           joined(evaluation_columns, "se.") + " FROM temp.merge_tunings p JOIN " + evaluations +
           " se ON se.tuning_id = p.shard_tuning WHERE p.action IN ('insert', 'update') ORDER BY se.tuning_id, se.idx");

  for (const auto& row : db.query("SELECT action, COUNT(*) FROM temp.merge_tunings GROUP BY action").rows) {
    const int n = std::stoi(row[1].text);
    if (row[0].text == "insert") r.tunings_added = n;
    if (row[0].text == "update") r.tunings_updated = n;
    if (row[0].text == "unchanged") r.tunings_unchanged = n;
    if (row[0].text == "running") r.tunings_running = n;
  }
  for (const auto& row : db.query("SELECT experiment, spec_hash, out_count, shard_count, first_difference FROM"
                                  " temp.merge_tunings WHERE action = 'conflict' ORDER BY shard_tuning").rows)
    r.tuning_conflicts.push_back({row[0].text, row[1].text,
                                  row[2].text + " evaluations vs " + row[3].text + ", first differing #" + row[4].text});
  db.query("DROP TABLE temp.merge_tunings");
}

// The merge's steps in order (experiments before the runs that name them), each with the schema
// tables it merges.
struct MergeStep {
  std::vector<std::string> tables;
  void (*merge)(ResultsDatabase&, ShardMergeResult&);
};
const std::vector<MergeStep>& mergeSteps() {
  static const std::vector<MergeStep> steps = {
      {{"experiments"}, mergeExperiments},
      {{"runs", "parameters", "metrics"}, mergeRuns},
      {{"result_columns"}, mergeResultColumns},
      {{"tunings", "tune_evaluations"}, mergeTunings},
  };
  return steps;
}

void requireEverySchemaTableMerged() {
  const std::vector<std::string> merged = mergedTables();
  for (const SchemaTable& table : ResultsDatabase::schemaTables())
    if (std::find(merged.begin(), merged.end(), table.name) == merged.end())
      throw std::logic_error("merge: table '" + table.name + "' of the schema has no merge rule (runner/store/ShardMerge.cpp)");
}

std::string schemaTableList() {
  std::string list;
  for (const SchemaTable& table : ResultsDatabase::schemaTables()) list += (list.empty() ? "" : ", ") + table.name;
  return list;
}

}  // namespace

std::vector<std::string> mergedTables() {
  std::vector<std::string> tables;
  for (const MergeStep& step : mergeSteps()) tables.insert(tables.end(), step.tables.begin(), step.tables.end());
  return tables;
}

ResultsDatabase openShard(const std::string& path) {
  ResultsDatabase shard = ResultsDatabase::openReadOnly(path);
  const std::vector<SchemaTable>& schema = ResultsDatabase::schemaTables();
  for (const auto& row : shard.query("SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite\\_%'"
                                     " ESCAPE '\\' ORDER BY rowid").rows) {
    const std::string& name = row[0].text;
    if (std::none_of(schema.begin(), schema.end(), [&](const SchemaTable& t) { return t.name == name; }))
      throw ResultsDatabaseError(path + ": table '" + name + "' is not in the stairlab schema (" + schemaTableList() +
                                 "): merging would drop its rows; nothing merged");
  }
  if (hasTable(shard, "main", "tunings")) {
    const QueryResult unhashed = shard.query("SELECT id FROM tunings WHERE spec_hash IS NULL ORDER BY id LIMIT 1");
    if (!unhashed.rows.empty())
      throw ResultsDatabaseError(path + ": table 'tunings': row id " + unhashed.rows[0][0].text +
                                 " has no spec_hash, expected the hash `stairlab tune` writes; nothing merged");
  }
  return shard;
}

void checkShard(const std::string& path) { openShard(path).checkIntegrity(); }

ShardMergeResult mergeShard(ResultsDatabase& out, const std::string& shard_path) {
  requireEverySchemaTableMerged();
  std::error_code ec;
  if (std::filesystem::equivalent(out.path(), shard_path, ec))
    throw ResultsDatabaseError(shard_path + ": is the output database itself, expected a shard");
  // Held open over the ATTACH: its close removes the -wal and -shm that reading the shard made.
  const ResultsDatabase shard = openShard(shard_path);
  out.query("ATTACH DATABASE " + sqlStringLiteral(sqliteFileUri(shard_path, "mode=ro")) + " AS shard");
  struct Detach {
    ResultsDatabase& db;
    ~Detach() {
      try {
        db.query("DETACH DATABASE shard");
      } catch (...) {
      }
    }
  } detach{out};
  ShardMergeResult result;
  out.query("BEGIN IMMEDIATE");
  try {
    for (const MergeStep& step : mergeSteps()) step.merge(out, result);
    out.query("COMMIT");
  } catch (...) {
    try {
      out.query("ROLLBACK");
    } catch (...) {
    }
    throw;
  }
  return result;
}

}  // namespace stairlab
