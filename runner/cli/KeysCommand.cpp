#include "runner/cli/KeysCommand.h"
#include "runner/cli/Command.h"
#include "runner/common/DataRoot.h"

#include <fnmatch.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "runner/common/ExitCode.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/sweep/SweepSpec.h"
#include "runner/tune/TuneSpec.h"

namespace stairlab {
namespace {

struct KeyRow {
  std::string key, type, unit, domain, default_value, doc;
};

template <class Config>
void addRows(Config& defaults, const std::string& prefix, std::vector<KeyRow>& rows) {
  visitLeaves(defaults, prefix, [&](const std::string& key, const auto& value, const FieldInfo& info) {
    using T = std::decay_t<decltype(value)>;
    std::string domain = describeDomain(info.domain);
    if constexpr (NamedEnum<T>) domain = yaml_detail::expectedForm<T>().substr(std::string("one of ").size());
    std::string shown = fieldText(value);
    // Paths default to stairlab's own assets: show them relative to the data root.
    if (const std::string root = dataRoot() + "/"; shown.rfind(root, 0) == 0)
      shown = shown.substr(root.size());
    rows.push_back({key, fieldTypeName<T>(), info.unit, domain, shown, info.doc});
  });
}

// The parameters of a run, then the sections of `stairlab sweep` and `stairlab tune`.
std::vector<KeyRow> keyRows() {
  std::vector<KeyRow> rows;
  ExperimentConfig experiment;
  addRows(experiment, "", rows);
  SweepSection sweep;
  addRows(sweep, "sweep", rows);
  TuneSection tune;
  addRows(tune, "tune", rows);
  return rows;
}

std::string section(const std::string& key) { return key.substr(0, key.find('.')); }

// A Markdown table cell: '|' escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (char ch : text) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

bool keyMatches(const std::string& key, const std::string& pattern) {
  if (pattern.find_first_of("*?[") == std::string::npos) return key.find(pattern) != std::string::npos;
  return fnmatch(pattern.c_str(), key.c_str(), 0) == 0;
}

}  // namespace

int runKeysCommand(bool markdown, const std::string& pattern) {
  std::vector<KeyRow> rows = keyRows();
  if (!pattern.empty()) {
    std::erase_if(rows, [&](const KeyRow& r) { return !keyMatches(r.key, pattern); });
    if (rows.empty()) {
      std::fprintf(stderr, "stairlab: keys: no key matches '%s' (a text the key contains, or a glob such as 'gait.*_s')\n",
                   pattern.c_str());
      return kExitBadInput;
    }
  }
  if (!markdown) {
    for (const auto& r : rows)
      std::printf("%-48s %-7s %-12s %-28s %-14s %s\n", r.key.c_str(), r.type.c_str(), r.unit.c_str(),
                  r.domain.c_str(), r.default_value.c_str(), r.doc.c_str());
    return 0;
  }
  std::string current;
  for (const auto& r : rows) {
    if (section(r.key) != current) {
      current = section(r.key);
      std::printf("%s## `%s.*`\n\n| key | type | unit | domain | default | meaning |\n|---|---|---|---|---|---|\n",
                  r.key == rows.front().key ? "" : "\n", current.c_str());
    }
    std::printf("| `%s` | %s | %s | %s | `%s` | %s |\n", r.key.substr(current.size() + 1).c_str(), r.type.c_str(),
                cell(r.unit).c_str(), cell(r.domain).c_str(), cell(r.default_value).c_str(), cell(r.doc).c_str());
  }
  return 0;
}

Command registerKeysCommand(CLI::App& app) {
  CLI::App* keys = app.add_subcommand("keys", "Print every experiment key: type, unit, domain, default, meaning");
  struct Options {
    bool markdown = false;
    std::string pattern;
  };
  auto o = std::make_shared<Options>();
  keys->add_flag("--markdown", o->markdown, "print Markdown tables (docs/keys.md's)");
  keys->add_option("pattern", o->pattern,
                   "only the keys that contain this text, or match it as a glob (* and ?), e.g. admittance or 'gait.*_s'");
  return {keys, [o] { return runKeysCommand(o->markdown, o->pattern); }};
}

}  // namespace stairlab
