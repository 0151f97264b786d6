// `stairlab outputs [--markdown | --json]`: the field lists of everything stairlab writes (run
// metrics, trace columns, stand results, controller diagnostics) with units, ranges and meanings;
// docs/outputs.md's tables are this command's Markdown, pasted; the JSON is for programs (the
// report's Python reads the metrics' names and units from the same "metrics" array).
#pragma once

#include <string>

namespace stairlab {

// The README's tables: one "#### <title>" heading and Markdown table per record.
std::string outputsMarkdown();

// {"metrics": [...], "trace_format": 2, "trace": [...], "stand": [...], "diagnostics": [...]}, each
// array fieldsInfoJson's (runner/common/OutputFields.h): key, unit, values, doc, wall_clock.
std::string outputsJson();

// Prints outputsJson() with `json`, else outputsMarkdown() or the same lists as aligned text;
// returns the exit status.
int runOutputsCommand(bool markdown, bool json = false);

}  // namespace stairlab
