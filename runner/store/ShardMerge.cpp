#include "runner/store/ShardMerge.h"

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "runner/config/ClosedLoopMetrics.h"

namespace stairlab {
namespace {

// A run status's rank: which of two runs of one config a merge keeps. 0: not merged.
constexpr const char* kRankSql =
    "CASE %s WHEN 'done' THEN 3 WHEN 'error' THEN 2 WHEN 'interrupted' THEN 1 ELSE 0 END";

std::string rankOf(const std::string& column) {
  std::string sql = kRankSql;
  return sql.replace(sql.find("%s"), 2, column);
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
  for (const std::string& name : wallTimeMetrics()) {
    if (!list.empty()) list += ", ";
    list += sqlStringLiteral(name);
  }
  return list.empty() ? "1" : column + " NOT IN (" + list + ")";
}

void mergeAttached(ResultsDatabase& db, ShardMergeResult& r) {
  const std::string compared = comparedMetrics("name");
  const std::vector<std::string> experiment_columns = commonColumns(db, "experiments", {"id"});
  const int experiments_before = count(db, "SELECT COUNT(*) FROM main.experiments");
  db.query("INSERT INTO main.experiments (" + joined(experiment_columns) + ") SELECT " + joined(experiment_columns, "s.") +
           " FROM shard.experiments s WHERE NOT EXISTS (SELECT 1 FROM main.experiments e WHERE e.name = s.name AND"
           " e.file_hash = s.file_hash) ORDER BY s.id");
  r.experiments_added = count(db, "SELECT COUNT(*) FROM main.experiments") - experiments_before;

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

  // The results view's columns, in the order the shard gave them (so names resolve alike).
  std::vector<std::string> parameter_keys, metric_names;
  for (const auto& row : db.query("SELECT source, key FROM shard.result_columns ORDER BY position").rows)
    (row[0].text == "parameter" ? parameter_keys : metric_names).push_back(row[1].text);
  if (!parameter_keys.empty() || !metric_names.empty()) db.addResultColumns(parameter_keys, metric_names);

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

}  // namespace

std::vector<std::string> wallTimeMetrics() {
  std::vector<std::string> names;
  const ClosedLoopMetrics metrics;
  visitFields(metrics, [&](const char* key, const auto&, const FieldInfo& info) {
    if (info.wall_clock) names.emplace_back(key);
  });
  return names;
}

ShardMergeResult mergeShard(ResultsDatabase& out, const std::string& shard_path) {
  std::error_code ec;
  if (std::filesystem::equivalent(out.path(), shard_path, ec))
    throw ResultsDatabaseError(shard_path + ": is the output database itself, expected a shard");
  ResultsDatabase::openReadOnly(shard_path);  // a stairlab database of this version, or a one-line error
  out.query("ATTACH DATABASE " + sqlStringLiteral(shard_path) + " AS shard");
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
    mergeAttached(out, result);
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
