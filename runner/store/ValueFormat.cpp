#include "runner/store/ValueFormat.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "runner/common/OutputFields.h"
#include "runner/config/ClosedLoopMetrics.h"

namespace stairlab {
namespace {

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

}  // namespace

std::vector<int> metricColumnDecimals(ResultsDatabase& db, const std::vector<std::string>& columns) {
  std::map<std::string, int> by_key;
  forEachFieldInfo<ClosedLoopMetrics>(
      [&](const std::string& key, const FieldInfo& info) { by_key[key] = unitDecimals(info.unit); });
  std::map<std::string, int> by_column;
  for (const auto& row : db.query("SELECT column_name, key FROM result_columns WHERE source = 'metric'").rows)
    if (const auto it = by_key.find(row[1].text); it != by_key.end()) by_column[lowercase(row[0].text)] = it->second;
  std::vector<int> decimals;
  for (const auto& column : columns) {
    const auto it = by_column.find(lowercase(column));
    decimals.push_back(it == by_column.end() ? -1 : it->second);
  }
  return decimals;
}

std::string cellText(const QueryCell& cell, int decimals) {
  if (cell.type != QueryCell::Type::kReal || decimals < 0) return cell.text;
  const double value = std::strtod(cell.text.c_str(), nullptr);
  if (!std::isfinite(value)) return cell.text;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

void roundMetricColumns(ResultsDatabase& db, QueryResult& result) {
  const std::vector<int> decimals = metricColumnDecimals(db, result.columns);
  if (std::all_of(decimals.begin(), decimals.end(), [](int d) { return d < 0; })) return;
  for (auto& row : result.rows)
    for (size_t j = 0; j < row.size() && j < decimals.size(); ++j) row[j].text = cellText(row[j], decimals[j]);
}

}  // namespace stairlab
