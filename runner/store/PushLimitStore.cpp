#include "runner/store/PushLimitStore.h"

#include <cmath>

#include "runner/common/Json.h"

namespace stairlab {
namespace {

constexpr const char* kPushLimitSchema = R"sql(
CREATE TABLE IF NOT EXISTS push_limits (
  id INTEGER PRIMARY KEY,
  experiment TEXT,
  point_hash TEXT,
  overrides TEXT,
  params_json TEXT,
  direction TEXT,
  noise_seed INTEGER,
  push_tread INTEGER,
  push_phase REAL,
  push_duration_s REAL,
  max_impulse_ns REAL,
  tolerance_ns REAL,
  survived_ns REAL,
  fell_ns REAL,
  probes INTEGER,
  survived_run_id INTEGER,
  fell_run_id INTEGER,
  UNIQUE (point_hash, direction, noise_seed));
)sql";

std::string sqlReal(double value) { return std::isfinite(value) ? jsonNumber(value) : "NULL"; }
std::string sqlId(int64_t id) { return id > 0 ? std::to_string(id) : "NULL"; }

}  // namespace

PushLimitStore::PushLimitStore(ResultsDatabase& db) : db_(db) { db_.query(kPushLimitSchema); }

void PushLimitStore::record(const PushLimitRow& r) {
  db_.query(
      "INSERT OR REPLACE INTO push_limits (experiment, point_hash, overrides, params_json, direction, noise_seed, push_tread, "
      "push_phase, push_duration_s, max_impulse_ns, tolerance_ns, survived_ns, fell_ns, probes, survived_run_id, fell_run_id) "
      "VALUES (" +
      sqlStringLiteral(r.experiment) + ", " + sqlStringLiteral(r.point_hash) + ", " + sqlStringLiteral(r.overrides) + ", " +
      sqlStringLiteral(r.params_json) + ", " + sqlStringLiteral(r.direction) + ", " + std::to_string(r.noise_seed) + ", " +
      std::to_string(r.push_tread) + ", " + sqlReal(r.push_phase) + ", " + sqlReal(r.push_duration_s) + ", " +
      sqlReal(r.max_impulse_ns) + ", " + sqlReal(r.tolerance_ns) + ", " + sqlReal(r.survived_ns) + ", " + sqlReal(r.fell_ns) +
      ", " + std::to_string(r.probes) + ", " + sqlId(r.survived_run_id) + ", " + sqlId(r.fell_run_id) + ")");
}

}  // namespace stairlab
