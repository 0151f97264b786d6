// `stairlab keys`: every experiment key with its type, unit, domain, default and doc, read from the
// config field lists, then the keys of the `sweep:` and `tune:` sections (SweepSection, TuneSection)
// (docs/keys.md's tables are its --markdown output).
#pragma once

#include <string>

namespace stairlab {

// Prints one row per key (plain columns, or a Markdown table per section with `markdown`); 0.
// A non-empty `pattern` keeps the keys containing it, or matching it as a glob when it has * or ?;
// none matching is bad input (one line, exit 2).
int runKeysCommand(bool markdown, const std::string& pattern = "");

}  // namespace stairlab
