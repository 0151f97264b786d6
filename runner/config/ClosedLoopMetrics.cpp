#include "runner/config/ClosedLoopMetrics.h"

#include "runner/common/OutputFields.h"

namespace stairlab {

JsonObject ClosedLoopMetrics::toJson() const { return fieldsJson(*this); }

bool isTimingMetric(const std::string& key) {
  bool timing = false;
  const ClosedLoopMetrics metrics;
  visitFields(metrics, [&](const char* name, const auto&, const FieldInfo& info) {
    if (info.wall_clock && key == name) timing = true;
  });
  return timing;
}

}  // namespace stairlab
