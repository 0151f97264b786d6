#include "runner/sim/TraceWriter.h"

#include <cstdio>
#include <type_traits>

#include "runner/common/OutputFields.h"
#include "runner/common/TraceFormat.h"

namespace stairlab {
namespace {

// unitDecimals (m 6, rad 5, s, N and N·m 3); 3 for a unit that declares none.
int decimalsFor(const char* unit) {
  const int decimals = unitDecimals(unit);
  return decimals < 0 ? 3 : decimals;
}

}  // namespace

TraceWriter::TraceWriter(const std::string& path, const std::vector<std::string>& joint_names)
    : out_(path, OutputOptions{.what = "trace"}) {
  out_.write(std::string(kTraceFormatLine) + "\n" + header(joint_names) + "\n");
}

std::string TraceWriter::header(const std::vector<std::string>& joint_names) {
  std::string text;
  TraceRow row;
  visitFields(row, [&](const char* key, const auto& value, const FieldInfo&) {
    if constexpr (std::is_same_v<std::decay_t<decltype(value)>, Eigen::VectorXd>) {
      for (const auto& joint : joint_names) text += (text.empty() ? "" : ",") + std::string(key) + joint;
    } else {
      text += (text.empty() ? "" : ",") + std::string(key);
    }
  });
  return text;
}

void TraceWriter::write(const TraceRow& row) {
  std::FILE* file = out_.stream();
  bool first = true;
  visitFields(row, [&](const char*, const auto& value, const FieldInfo& info) {
    using T = std::decay_t<decltype(value)>;
    const char* separator = first ? "" : ",";
    first = false;
    int written = 0;
    if constexpr (std::is_same_v<T, double>) {
      written = std::fprintf(file, "%s%.*f", separator, decimalsFor(info.unit), value);
    } else if constexpr (std::is_same_v<T, int>) {
      written = std::fprintf(file, "%s%d", separator, value);
    } else if constexpr (std::is_same_v<T, const char*>) {
      written = std::fprintf(file, "%s%s", separator, value);
    } else {
      for (int j = 0; j < value.size() && written >= 0; ++j)
        written = std::fprintf(file, ",%.*f", decimalsFor(info.unit), value[j]);
    }
    out_.check(written >= 0);
  });
  out_.check(std::fputc('\n', file) != EOF);
}

void TraceWriter::commit() { out_.commit(); }

}  // namespace stairlab
