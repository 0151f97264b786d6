#include "runner/store/RunQueries.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace stairlab {
namespace {

double realOrNan(const QueryCell& cell) {
  return cell.type == QueryCell::Type::kNull ? std::nan("") : std::strtod(cell.text.c_str(), nullptr);
}

}  // namespace

std::vector<OtherBuildRuns> doneRunsOfOtherBuilds(ResultsDatabase& db, int64_t experiment, const Provenance& p) {
  const QueryResult other = db.query(
      "SELECT COALESCE(git_commit, 'unknown'), COALESCE(binary_sha256, ''), COUNT(*) FROM runs WHERE experiment_id = " +
      std::to_string(experiment) + " AND status = 'done' AND (COALESCE(git_commit, 'unknown') != " +
      sqlStringLiteral(p.git_commit) + " OR COALESCE(binary_sha256, '') != " + sqlStringLiteral(p.binary_sha256) +
      ") GROUP BY 1, 2");
  std::vector<OtherBuildRuns> out;
  for (const auto& row : other.rows) out.push_back({row[0].text, row[1].text, std::stoll(row[2].text)});
  return out;
}

std::vector<int64_t> runningRunsOfOtherHosts(ResultsDatabase& db, int64_t experiment, const std::string& host) {
  const QueryResult stale = db.query("SELECT id FROM runs WHERE experiment_id = " + std::to_string(experiment) +
                                     " AND status = 'running' AND COALESCE(host, '') != " + sqlStringLiteral(host));
  std::vector<int64_t> ids;
  for (const auto& row : stale.rows) ids.push_back(std::stoll(row[0].text));
  return ids;
}

std::vector<std::pair<std::string, int64_t>> otherHostsHoldingRuns(ResultsDatabase& db, int64_t experiment,
                                                                 const std::string& host) {
  const QueryResult held = db.query("SELECT COALESCE(host, ''), COUNT(*) FROM runs WHERE experiment_id = " +
                                    std::to_string(experiment) + " AND status = 'running' AND COALESCE(host, '') != " +
                                    sqlStringLiteral(host) + " GROUP BY 1 ORDER BY 1");
  std::vector<std::pair<std::string, int64_t>> out;
  for (const auto& row : held.rows) out.emplace_back(row[0].text, std::stoll(row[1].text));
  return out;
}

std::map<std::string, std::string> runStatusByHash(ResultsDatabase& db) {
  std::map<std::string, std::string> status_of;
  for (const auto& row : db.query("SELECT config_hash, status FROM runs").rows) status_of[row[0].text] = row[1].text;
  return status_of;
}

std::vector<std::string> experimentNames(ResultsDatabase& db) {
  std::vector<std::string> names;
  for (const auto& row : db.query("SELECT DISTINCT name FROM experiments ORDER BY name").rows) names.push_back(row[0].text);
  return names;
}

StoredRunRow storedRunRow(ResultsDatabase& db, int64_t run_id) {
  const QueryResult r = db.query(
      "SELECT e.name, r.status, r.config_json, COALESCE(r.git_commit, 'unknown'), COALESCE(r.binary_sha256, ''), "
      "COALESCE(r.assets_json, '{}') FROM runs r JOIN experiments e ON e.id = r.experiment_id WHERE r.id = " +
      std::to_string(run_id));
  if (r.rows.empty()) throw std::invalid_argument(db.path() + ": run " + std::to_string(run_id) + ": no such run (see stairlab runs)");
  const auto& row = r.rows[0];
  return {row[0].text, row[1].text, row[2].text, row[3].text, row[4].text, row[5].text};
}

std::map<std::string, std::pair<double, std::string>> storedRunMetrics(ResultsDatabase& db, int64_t run_id) {
  std::map<std::string, std::pair<double, std::string>> out;
  for (const auto& row : db.query("SELECT name, value_real, value_text FROM metrics WHERE run_id = " + std::to_string(run_id)).rows)
    out[row[0].text] = {realOrNan(row[1]), row[2].text};
  return out;
}

bool doneRunMetric(ResultsDatabase& db, int64_t experiment, const std::string& config_hash, const std::string& metric,
                   DoneRunMetric& out) {
  const QueryResult row = db.query(
      "SELECT r.id, (SELECT value_real FROM metrics WHERE run_id = r.id AND name = 'fell'), "
      "(SELECT value_real FROM metrics WHERE run_id = r.id AND name = " +
      sqlStringLiteral(metric) + ") FROM runs r WHERE r.status = 'done' AND r.experiment_id = " +
      std::to_string(experiment) + " AND r.config_hash = " + sqlStringLiteral(config_hash));
  if (row.rows.empty()) return false;
  out.run_id = std::stoll(row.rows[0][0].text);
  out.fell = realOrNan(row.rows[0][1]);
  out.metric = realOrNan(row.rows[0][2]);
  return true;
}

}  // namespace stairlab
