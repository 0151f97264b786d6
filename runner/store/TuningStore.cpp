#include "runner/store/TuningStore.h"

#include <cmath>

#include "runner/common/Json.h"

namespace stairlab {
namespace {

std::string sqlReal(double value) { return std::isfinite(value) ? jsonNumber(value) : "NULL"; }

}  // namespace

TuningStore::TuningStore(ResultsDatabase& db) : db_(db) { db_.ensureTuningTables(); }

int64_t TuningStore::ensureTuning(const TuningRow& row) {
  db_.query("INSERT OR IGNORE INTO tunings (experiment, spec_hash, algorithm, objective, variables_json, status) VALUES (" +
            sqlStringLiteral(row.experiment) + ", " + sqlStringLiteral(row.spec_hash) + ", " + sqlStringLiteral(row.algorithm) +
            ", " + sqlStringLiteral(row.objective) + ", " + sqlStringLiteral(row.variables_json) + ", 'running')");
  db_.query("UPDATE tunings SET status = 'running' WHERE spec_hash = " + sqlStringLiteral(row.spec_hash));
  const QueryResult id = db_.query("SELECT id FROM tunings WHERE spec_hash = " + sqlStringLiteral(row.spec_hash));
  return std::stoll(id.rows.at(0).at(0).text);
}

void TuningStore::recordEvaluation(int64_t tuning, int idx, const std::string& params_json, double objective, int falls,
                                   int runs) {
  db_.query("INSERT OR REPLACE INTO tune_evaluations (tuning_id, idx, params_json, objective, falls, runs) VALUES (" +
            std::to_string(tuning) + ", " + std::to_string(idx) + ", " + sqlStringLiteral(params_json) + ", " +
            sqlReal(objective) + ", " + std::to_string(falls) + ", " + std::to_string(runs) + ")");
}

void TuningStore::finish(int64_t tuning, const std::string& status, int best_evaluation, int evaluations) {
  if (status == "done")
    db_.query("DELETE FROM tune_evaluations WHERE tuning_id = " + std::to_string(tuning) +
              " AND idx >= " + std::to_string(evaluations));
  db_.query("UPDATE tunings SET status = " + sqlStringLiteral(status) + ", best_evaluation = " +
            (best_evaluation >= 0 ? std::to_string(best_evaluation) : std::string("NULL")) + " WHERE id = " +
            std::to_string(tuning));
}

}  // namespace stairlab
