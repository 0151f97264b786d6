#include "runner/tune/ImpulseBisection.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace stairlab {
namespace {

double sixDigits(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return std::strtod(text, nullptr);
}

}  // namespace

ImpulseBisection::ImpulseBisection(double max_ns, double tolerance_ns) : tolerance_ns_(tolerance_ns), next_(max_ns) {
  if (!(std::isfinite(max_ns) && std::isfinite(tolerance_ns) && tolerance_ns > 0.0 && tolerance_ns <= max_ns))
    throw std::invalid_argument("ImpulseBisection: expected 0 < tolerance <= max impulse, got tolerance " +
                                std::to_string(tolerance_ns) + " N·s, max " + std::to_string(max_ns) + " N·s");
}

void ImpulseBisection::record(bool survived) {
  if (done_) throw std::logic_error("ImpulseBisection::record: the bisection is done");
  ++probes_;
  if (survived) survived_ns_ = next_;
  else fell_ns_ = next_;
  if (!std::isfinite(fell_ns_) || fell_ns_ - survived_ns_ <= tolerance_ns_) {
    done_ = true;
    return;
  }
  const double mid = sixDigits(0.5 * (survived_ns_ + fell_ns_));
  if (!(mid > survived_ns_ && mid < fell_ns_)) {  // 6 digits cannot split it further
    done_ = true;
    return;
  }
  next_ = mid;
}

int ImpulseBisection::maxProbes(double max_ns, double tolerance_ns) {
  return 1 + std::max(0, static_cast<int>(std::ceil(std::log2(max_ns / tolerance_ns) - 1e-9)));
}

ImpulseLimit bisectImpulse(double max_ns, double tolerance_ns, const std::function<bool(double)>& survives) {
  ImpulseBisection b(max_ns, tolerance_ns);
  while (!b.done()) b.record(survives(b.next()));
  return {b.survivedNs(), b.fellNs(), b.probes()};
}

}  // namespace stairlab
