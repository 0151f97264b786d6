#include "runner/store/CompareCommand.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/config/ClosedLoopMetrics.h"
#include "runner/store/ResultsDatabase.h"

namespace stairlab {
namespace {

struct Side {
  std::string label;
  int done = 0;
  // config hash -> run id (the first done run of that config)
  std::map<std::string, int64_t> runs;
};

Side readSide(ResultsDatabase& db, const std::string& label, const std::string& experiment) {
  Side side;
  side.label = label;
  std::string where = "r.status = 'done'";
  if (!experiment.empty()) {
    if (db.query("SELECT 1 FROM experiments WHERE name = " + sqlStringLiteral(experiment)).rows.empty())
      throw std::invalid_argument(db.path() + ": experiment '" + experiment + "': no such experiment (see stairlab runs)");
    where += " AND e.name = " + sqlStringLiteral(experiment);
  }
  const QueryResult r = db.query("SELECT r.config_hash, r.id FROM runs r JOIN experiments e ON e.id = r.experiment_id WHERE " +
                                 where + " ORDER BY r.id");
  for (const auto& row : r.rows) {
    ++side.done;
    side.runs.emplace(row[0].text, std::stoll(row[1].text));
  }
  return side;
}

using Values = std::map<std::string, std::string>;  // name -> text (numbers round-trip)

Values metricsOf(ResultsDatabase& db, int64_t run) {
  Values v;
  for (const auto& row : db.query("SELECT name, value_real, value_text FROM metrics WHERE run_id = " + std::to_string(run)).rows)
    v[row[0].text] = row[1].type != QueryCell::Type::kNull ? row[1].text : row[2].text;
  return v;
}

Values parametersOf(ResultsDatabase& db, int64_t run) {
  Values v;
  for (const auto& row : db.query("SELECT key, value_text FROM parameters WHERE run_id = " + std::to_string(run)).rows)
    v[row[0].text] = row[1].text;
  return v;
}

bool numeric(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0';
}

struct MetricSummary {
  int differing = 0;
  double max_abs = 0.0;
  double sum = 0.0;  // of B - A over the common configs with both numeric
  int numeric = 0;
};

}  // namespace

int runCompareCommand(const CompareOptions& o) {
  try {
    const bool one_db = o.db_b.empty();
    if (one_db && (o.experiment_a.empty() || o.experiment_b.empty()))
      throw std::invalid_argument("command line: compare: expected DB_A DB_B, or DB --experiments A B");
    ResultsDatabase a = ResultsDatabase::openReadOnly(o.db_a);
    ResultsDatabase b_own = one_db ? ResultsDatabase::openReadOnly(o.db_a) : ResultsDatabase::openReadOnly(o.db_b);
    ResultsDatabase& b = b_own;
    const Side side_a = readSide(a, one_db ? o.experiment_a : o.db_a, one_db ? o.experiment_a : "");
    const Side side_b = readSide(b, one_db ? o.experiment_b : o.db_b, one_db ? o.experiment_b : "");
    std::vector<std::pair<int64_t, int64_t>> common;
    for (const auto& [hash, run] : side_a.runs)
      if (auto found = side_b.runs.find(hash); found != side_b.runs.end()) common.emplace_back(run, found->second);
    std::sort(common.begin(), common.end());
    std::printf("A: %s (%zu configs done)\nB: %s (%zu configs done)\n%zu common configs, %zu only in A, %zu only in B\n",
                side_a.label.c_str(), side_a.runs.size(), side_b.label.c_str(), side_b.runs.size(), common.size(),
                side_a.runs.size() - common.size(), side_b.runs.size() - common.size());
    if (common.empty()) return kExitDone;

    // The parameters that tell the common configs apart (their values differ among them).
    std::vector<Values> params;
    std::map<std::string, std::set<std::string>> distinct;
    for (const auto& [ra, rb] : common) {
      params.push_back(parametersOf(a, ra));
      for (const auto& [k, v] : params.back()) distinct[k].insert(v);
    }
    std::vector<std::string> varying;
    for (const auto& [k, values] : distinct)
      if (values.size() > 1) varying.push_back(k);

    std::map<std::string, MetricSummary> summary;
    std::vector<std::string> lines;
    int identical = 0;
    for (size_t i = 0; i < common.size(); ++i) {
      const Values ma = metricsOf(a, common[i].first), mb = metricsOf(b, common[i].second);
      std::set<std::string> names;
      for (const auto& [k, v] : ma) names.insert(k);
      for (const auto& [k, v] : mb) names.insert(k);
      bool same = true;
      std::string label;
      for (const std::string& k : varying) label += (label.empty() ? "" : " ") + k.substr(k.rfind('.') + 1) + "=" + params[i][k];
      for (const std::string& name : names) {
        if (isTimingMetric(name)) continue;
        const std::string va = ma.count(name) ? ma.at(name) : "absent", vb = mb.count(name) ? mb.at(name) : "absent";
        MetricSummary& s = summary[name];
        double xa = 0.0, xb = 0.0;
        const bool both = numeric(va, xa) && numeric(vb, xb);
        if (both) {
          s.sum += xb - xa;
          ++s.numeric;
        }
        if (va == vb) continue;
        same = false;
        ++s.differing;
        if (both) s.max_abs = std::max(s.max_abs, std::fabs(xb - xa));
        lines.push_back("A#" + std::to_string(common[i].first) + " B#" + std::to_string(common[i].second) +
                        (label.empty() ? "" : " (" + label + ")") + ": " + name + " " + va + " -> " + vb +
                        (both ? " (" + jsonNumber(xb - xa) + ")" : ""));
      }
      if (same) ++identical;
    }
    std::printf("%d of %zu common configs have identical metrics (timing metrics not compared)\n", identical, common.size());
    std::printf("\n%-28s %10s %14s %14s\n", "metric", "differing", "max |B - A|", "mean B - A");
    for (const auto& [name, s] : summary)
      std::printf("%-28s %10d %14.6g %14.6g\n", name.c_str(), s.differing, s.max_abs, s.numeric ? s.sum / s.numeric : 0.0);
    if (!lines.empty()) std::printf("\n");
    for (size_t i = 0; i < lines.size() && static_cast<int>(i) < o.max_lines; ++i) std::printf("%s\n", lines[i].c_str());
    if (static_cast<int>(lines.size()) > o.max_lines) std::printf("... and %zu more differences\n", lines.size() - o.max_lines);
    return kExitDone;
  } catch (const std::bad_alloc&) {
    return exitOutOfMemory();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace stairlab
