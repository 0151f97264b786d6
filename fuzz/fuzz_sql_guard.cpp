// libFuzzer target: the SQL guard of `stairlab query` and `stairlab export --where`
// (runner/store/ResultsDatabase.h, ResultsDatabase::query in scopes kReadOnly and kResultsView) on
// a small read-only results database made once. Contract: rows, or ResultsDatabaseError with a
// message; in kResultsView no row or column carries a canary stored only outside the results view
// (the experiment file and the run's config_json), unless the statement itself spells it.
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "fuzz/FuzzSupport.h"
#include "runner/common/Json.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/store/SqliteHeapLimit.h"

namespace {

using namespace stairlab;

constexpr const char* kCanary = "zq8Canary7x";
constexpr double kTimeoutS = 0.2;

std::unique_ptr<ResultsDatabase> g_db;

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

void makeDatabase(const std::string& path) {
  ResultsDatabase db = ResultsDatabase::open(path);
  Provenance provenance;
  provenance.host = "fuzz";
  db.setProvenance(provenance);
  const int64_t experiment = db.ensureExperiment({"fuzz", "fuzz.yaml", std::string("name: fuzz\n# ") + kCanary + "\n", ""});
  for (int i = 0; i < 3; ++i) {
    const std::string config_json = "{\"stabilizer.dcm.kp\": " + std::to_string(i) + ", \"secret\": \"" + kCanary + "\"}";
    const RunClaim claim = db.claimRun(experiment, ResultsDatabase::configHash(config_json), config_json, i, false);
    JsonObject params, metrics, out;
    params.add("stabilizer.dcm.kp", jsonNumber(i)).add("scene.step_height_m", "0.15");
    metrics.add("fell", i == 2 ? 1 : 0).add("fall_reason", i == 2 ? "base tilt" : "").add("dcm_error_rms_m", 0.01 * i);
    out.add("status", "done").add("experiment", "fuzz").add("params", params).add("metrics", metrics);
    db.finishRun(claim.run_id, out.str());
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // SQLite's memory held as `query` and `export` hold it (SqliteHeapLimit; 512 MiB there, 256 MiB
  // here, under libFuzzer's 2 GB RSS limit with ASan's overhead), for the whole process: a statement
  // that builds a huge value (`SELECT zeroblob(1e9)`) is then SQLite's out-of-memory error, not the
  // fuzzer's.
  static const SqliteHeapLimit heap_limit(size_t{256} << 20);
  const std::string path = fuzz::scratchDir() + "/results.db";
  try {
    makeDatabase(path);
    g_db = std::make_unique<ResultsDatabase>(ResultsDatabase::openReadOnly(path));
  } catch (const std::exception& e) {
    fuzz::contractBroken("cannot make the database", e.what());
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string sql = fuzz::bytesOf(data, size);
  fuzz::expectOnly<ResultsDatabaseError>([&] { (void)g_db->query(sql, QueryScope::kReadOnly, kTimeoutS); });
  QueryResult result;
  if (!fuzz::expectOnly<ResultsDatabaseError>([&] { result = g_db->query(sql, QueryScope::kResultsView, kTimeoutS); }))
    return 0;
  if (lower(sql).find(lower(kCanary)) != std::string::npos) return 0;
  const auto leaks = [](const std::string& text) { return lower(text).find(lower(kCanary)) != std::string::npos; };
  for (const auto& column : result.columns)
    if (leaks(column)) fuzz::contractBroken("results-view scope read outside the view", sql);
  for (const auto& row : result.rows)
    for (const auto& cell : row)
      if (leaks(cell.text)) fuzz::contractBroken("results-view scope read outside the view", sql);
  return 0;
}
