#include "runner/tune/TuneDriver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <stdexcept>

#include <nlopt.hpp>

namespace stairlab {
namespace {

// Initial step of the local algorithms in the scaled [0, 1] space: a factor of 30^0.15 ≈ 1.7 on
// a gain bounded by [1, 30] on a log scale.
constexpr double kInitialStep = 0.15;
// Scaled-space tolerance below which a local algorithm has converged (below the 6-digit rounding).
constexpr double kScaledTolerance = 1e-5;

double toScaled(const TuneVariable& v, double x) {
  x = std::clamp(x, v.low, v.high);
  if (v.log) return (std::log(x) - std::log(v.low)) / (std::log(v.high) - std::log(v.low));
  return (x - v.low) / (v.high - v.low);
}

double fromScaled(const TuneVariable& v, double u) {
  u = std::clamp(u, 0.0, 1.0);
  if (v.log) return std::exp(std::log(v.low) + u * (std::log(v.high) - std::log(v.low)));
  return v.low + u * (v.high - v.low);
}

nlopt::algorithm algorithmOf(const std::string& name) {
  if (name == "LN_BOBYQA") return nlopt::LN_BOBYQA;
  if (name == "LN_SBPLX") return nlopt::LN_SBPLX;
  if (name == "LN_COBYLA") return nlopt::LN_COBYLA;
  if (name == "LN_NELDERMEAD") return nlopt::LN_NELDERMEAD;
  if (name == "GN_DIRECT_L") return nlopt::GN_DIRECT_L;
  if (name == "GN_CRS2_LM") return nlopt::GN_CRS2_LM;
  if (name == "G_MLSL_LDS") return nlopt::G_MLSL_LDS;
  throw std::invalid_argument("tune: algorithm '" + name + "': not supported");
}

std::string resultText(nlopt::result r) {
  switch (r) {
    case nlopt::MAXEVAL_REACHED: return "budget used";
    case nlopt::XTOL_REACHED: return "converged (step below tolerance)";
    case nlopt::FTOL_REACHED: return "converged (objective change below tolerance)";
    case nlopt::STOPVAL_REACHED: return "objective reached the stop value";
    case nlopt::SUCCESS: return "converged";
    default: return "ended (NLopt result " + std::to_string(static_cast<int>(r)) + ")";
  }
}

struct DriverState {
  const TuneSpec& spec;
  const TuneObjectiveFunction& objective;
  const TuneEvaluationSink& sink;
  TuneResult& result;
  nlopt::opt* opt = nullptr;
  std::map<std::vector<double>, TuneEvaluation> seen;  // points proposed twice are evaluated once
  std::exception_ptr error;
};

double evaluate(const std::vector<double>& u, std::vector<double>& /*grad: derivative-free*/, void* data) {
  DriverState& s = *static_cast<DriverState*>(data);
  TuneEvaluation e;
  for (size_t i = 0; i < u.size(); ++i) e.values.push_back(tuneValue(s.spec.variables[i], fromScaled(s.spec.variables[i], u[i])));
  try {
    if (auto found = s.seen.find(e.values); found != s.seen.end()) {
      e = found->second;
    } else {
      if (!s.objective(e.values, e)) {
        s.result.stopped = true;
        s.opt->force_stop();
        return HUGE_VAL;
      }
      s.seen.emplace(e.values, e);
    }
    s.result.evaluations.push_back(e);
    const int index = static_cast<int>(s.result.evaluations.size()) - 1;
    const auto rank = [](double objective) { return std::isfinite(objective) ? objective : HUGE_VAL; };
    if (s.result.best < 0 || rank(e.objective) < rank(s.result.evaluations[s.result.best].objective)) s.result.best = index;
    if (s.sink) s.sink(index, e);
  } catch (...) {
    s.error = std::current_exception();
    s.opt->force_stop();
    return HUGE_VAL;
  }
  return std::isfinite(e.objective) ? e.objective : HUGE_VAL;
}

}  // namespace

double tuneValue(const TuneVariable& v, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return std::clamp(std::strtod(text, nullptr), v.low, v.high);
}

TuneResult runTuneDriver(const TuneSpec& spec, const std::vector<double>& start, const TuneObjectiveFunction& objective,
                         const TuneEvaluationSink& sink) {
  const unsigned n = static_cast<unsigned>(spec.variables.size());
  if (n == 0 || start.size() != n) throw std::invalid_argument("tune: expected one start value per variable");
  TuneResult result;
  nlopt::srand(spec.seed);
  nlopt::opt opt(algorithmOf(spec.algorithm), n);
  DriverState state{spec, objective, sink, result, &opt, {}, nullptr};
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_min_objective(evaluate, &state);
  opt.set_maxeval(spec.budget);
  opt.set_xtol_abs(kScaledTolerance);
  std::vector<double> u(n);
  for (unsigned i = 0; i < n; ++i) u[i] = toScaled(spec.variables[i], start[i]);
  if (spec.algorithm.rfind("LN_", 0) == 0) opt.set_initial_step(kInitialStep);
  // MLSL's local searches: BOBYQA (Subplex for one variable), each to the same tolerance.
  nlopt::opt local(n >= 2 ? nlopt::LN_BOBYQA : nlopt::LN_SBPLX, n);
  if (spec.algorithm == "G_MLSL_LDS") {
    local.set_xtol_abs(kScaledTolerance);
    local.set_initial_step(kInitialStep);
    opt.set_local_optimizer(local);
  }
  double best = 0.0;
  try {
    result.stop_text = resultText(opt.optimize(u, best));
  } catch (const nlopt::forced_stop&) {
    result.stop_text = result.stopped ? "stopped" : "stopped by an error";
  } catch (const nlopt::roundoff_limited&) {
    result.stop_text = "converged (round-off limited)";
  } catch (const std::runtime_error& e) {
    if (state.error) std::rethrow_exception(state.error);
    result.stop_text = std::string("NLopt failed: ") + e.what();
  }
  if (state.error) std::rethrow_exception(state.error);
  return result;
}

}  // namespace stairlab
