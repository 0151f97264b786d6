// The largest push impulse a gait survives, by bisection over [0, max] (issue 22 §3). A run ends
// at a fall, so the bisection cannot live inside one run: each probe is a run of its own, and this
// class only decides the next impulse from the outcomes so far (the simulation-free part, tested
// with a plain survival function). `stairlab push-limit` and the push objective of `stairlab tune`
// run many bisections side by side, one probe of each per round.
#pragma once

#include <functional>
#include <limits>

namespace stairlab {

// Assumes survival is monotone in the impulse and that impulse 0 is survived (the caller checks
// the run without the push). Probes max_ns first: survived, the limit is at least max_ns and the
// bisection ends; else it probes the midpoint of [survived, fell] (6 significant digits) until the
// two are within tolerance_ns. A non-monotone outcome is not detected: the result is then one
// boundary between a survived and a fallen probe.
class ImpulseBisection {
 public:
  // Throws std::invalid_argument unless 0 < tolerance_ns <= max_ns (both finite).
  ImpulseBisection(double max_ns, double tolerance_ns);

  bool done() const { return done_; }
  // The impulse to run next [N·s]; only while !done().
  double next() const { return next_; }
  // The outcome of the run at next().
  void record(bool survived);

  double survivedNs() const { return survived_ns_; }  // largest probe survived (0: none yet)
  double fellNs() const { return fell_ns_; }          // smallest probe fallen (+inf: none)
  int probes() const { return probes_; }
  // Probes a bisection on [0, max_ns] to tolerance_ns takes at most.
  static int maxProbes(double max_ns, double tolerance_ns);

 private:
  double tolerance_ns_;
  double survived_ns_ = 0.0;
  double fell_ns_ = std::numeric_limits<double>::infinity();
  double next_;
  int probes_ = 0;
  bool done_ = false;
};

struct ImpulseLimit {
  double survived_ns = 0.0;
  double fell_ns = std::numeric_limits<double>::infinity();
  int probes = 0;
};

// One bisection run to its end with `survives(impulse_ns)` as the outcome of each probe.
ImpulseLimit bisectImpulse(double max_ns, double tolerance_ns, const std::function<bool(double impulse_ns)>& survives);

}  // namespace stairlab
