// The precision of the text tables of `stairlab query` and `stairlab runs`: a column that holds a
// run metric (a results-view metric column, matched by name through result_columns, case as
// SQLite compares names) prints its reals with the decimals the metric's unit declares in
// ClosedLoopMetrics' field list, as a trace column does (runner/common/OutputFields.h
// unitDecimals: m 6, rad 5, s, N and N·m 3): dcm_error_rms_m 0.007418, not 0.007417799403456025.
// Other columns (parameters, aliases, expressions, metrics of undeclared units such as "1") and
// every value of --csv, --json and `export` keep the shortest text that round-trips.
#pragma once

#include <string>
#include <vector>

#include "runner/store/ResultsDatabase.h"

namespace stairlab {

// Per column of `columns`: the decimals of the metric it holds, or -1 (printed as stored).
std::vector<int> metricColumnDecimals(ResultsDatabase& db, const std::vector<std::string>& columns);

// A real cell with `decimals` >= 0 as fixed-point text ("%.*f"; nan and inf unchanged); any other
// cell as stored.
std::string cellText(const QueryCell& cell, int decimals);

// Rewrites the text of the result's real cells in metric columns at their declared decimals.
void roundMetricColumns(ResultsDatabase& db, QueryResult& result);

}  // namespace stairlab
