// Output records (metrics, stand results) written from their field lists, so the JSON, the text
// printout and the tables of docs/outputs.md name the same fields in the same order with the same units.
// A record type R has `visitFields(R& r, v)` (also callable on const R) calling
// `v("key", r.field, FieldInfo{...})` once per field; fields are int, double, std::string or a
// fixed-size Eigen vector.
#pragma once

#include <cstdio>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "runner/common/Json.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

// The record's fields as one flat JSON object, in field-list order.
template <class R>
JsonObject fieldsJson(const R& record) {
  JsonObject j;
  visitFields(record, [&](const char* key, const auto& value, const FieldInfo&) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, int> || std::is_same_v<T, double> || std::is_same_v<T, std::string>)
      j.add(key, value);
    else
      j.add(key, Eigen::VectorXd(value));
  });
  return j;
}

// One value as the text printout shows it: integers exactly, reals with 6 significant digits,
// vectors space-separated, an empty text as "-".
template <class T>
std::string printedValue(const T& value) {
  char buffer[48];
  if constexpr (std::is_same_v<T, int>) {
    std::snprintf(buffer, sizeof buffer, "%d", value);
    return buffer;
  } else if constexpr (std::is_same_v<T, double>) {
    std::snprintf(buffer, sizeof buffer, "%.6g", value);
    return buffer;
  } else if constexpr (std::is_same_v<T, std::string>) {
    return value.empty() ? "-" : value;
  } else {
    std::string out;
    for (int i = 0; i < value.size(); ++i) {
      std::snprintf(buffer, sizeof buffer, "%.6g", value[i]);
      out += (i ? " " : "") + std::string(buffer);
    }
    return out;
  }
}

// The record as "  key  value unit" lines, one per field, in field-list order.
template <class R>
std::string fieldsText(const R& record) {
  std::string out;
  visitFields(record, [&](const char* key, const auto& value, const FieldInfo& info) {
    char line[160];
    const std::string unit = *info.unit && std::string(info.unit) != "1" ? std::string(" ") + info.unit : "";
    std::snprintf(line, sizeof line, "  %-26s %s%s\n", key, printedValue(value).c_str(), unit.c_str());
    out += line;
  });
  return out;
}

// The decimals a real of this unit is written with where a fixed precision is declared: m 6,
// rad 5, s, N and N·m 3 (trace columns, and the text tables of `query` and `runs`); -1 for a unit
// that declares none.
int unitDecimals(const std::string& unit);

// The interval a field's values lie in, as text ("[0, ∞)", "(0, 1]"); "" for Domain::Kind::Any.
std::string domainText(const Domain& domain);

// Calls f(key, info) for each field of the record type R, in field-list order. A per-joint field
// (an Eigen::VectorXd, one column per joint) shows as key + "<JOINT>".
template <class R>
void forEachFieldInfo(auto&& f) {
  R record{};
  visitFields(record, [&](const char* key, const auto& value, const FieldInfo& info) {
    const bool per_joint = std::is_same_v<std::decay_t<decltype(value)>, Eigen::VectorXd>;
    f(per_joint ? std::string(key) + "<JOINT>" : std::string(key), info);
  });
}

// The record type's fields as a JSON array, one object per field in field-list order:
// {"key": ..., "unit": ..., "values": domainText, "doc": ..., "wall_clock": bool}
// (`stairlab outputs --json`; the report reads the metrics' names and units from it).
template <class R>
std::string fieldsInfoJson() {
  std::string json = "[";
  forEachFieldInfo<R>([&](const std::string& key, const FieldInfo& info) {
    json += std::string(json.size() > 1 ? "," : "") + "\n  {\"key\": " + jsonString(key) + ", \"unit\": " +
            jsonString(info.unit) + ", \"values\": " + jsonString(domainText(info.domain)) + ", \"doc\": " +
            jsonString(info.doc) + ", \"wall_clock\": " + (info.wall_clock ? "true" : "false") + "}";
  });
  return json + "]";
}

// Appends one Markdown table row "| `key` | unit | values | doc |".
void appendMarkdownRow(std::string& table, const std::string& key, const FieldInfo& info);

// A Markdown table of the record type's fields: key, unit, values and meaning.
template <class R>
std::string fieldsMarkdown() {
  std::string table = "| field | unit | values | meaning |\n|---|---|---|---|\n";
  forEachFieldInfo<R>([&](const std::string& key, const FieldInfo& info) { appendMarkdownRow(table, key, info); });
  return table;
}

// The same as aligned text lines "  key  unit  doc".
template <class R>
std::string fieldsInfoText() {
  std::string out;
  forEachFieldInfo<R>([&](const std::string& key, const FieldInfo& info) {
    char line[64];
    std::snprintf(line, sizeof line, "  %-28s %-8s ", key.c_str(), *info.unit ? info.unit : "-");
    out += line + std::string(info.doc) + "\n";
  });
  return out;
}

}  // namespace stairlab
