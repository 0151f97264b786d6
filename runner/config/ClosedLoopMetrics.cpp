#include "runner/config/ClosedLoopMetrics.h"

#include <algorithm>

#include "runner/common/OutputFields.h"

namespace stairlab {

JsonObject ClosedLoopMetrics::toJson() const { return fieldsJson(*this); }

const std::vector<std::string>& timingMetrics() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    const ClosedLoopMetrics metrics;
    visitFields(metrics, [&](const char* name, const auto&, const FieldInfo& info) {
      if (info.wall_clock) out.emplace_back(name);
    });
    return out;
  }();
  return names;
}

bool isTimingMetric(const std::string& key) {
  const std::vector<std::string>& names = timingMetrics();
  return std::find(names.begin(), names.end(), key) != names.end();
}

}  // namespace stairlab
