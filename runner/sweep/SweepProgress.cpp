#include "runner/sweep/SweepProgress.h"

#include <unistd.h>

#include <cstdio>

#include <yaml-cpp/yaml.h>

namespace stairlab {
namespace {

std::string formatDuration(double seconds) {
  if (!(seconds >= 0.0)) return "--:--";
  const long total = static_cast<long>(seconds + 0.5);
  char text[32];
  std::snprintf(text, sizeof text, "%02ld:%02ld", total / 60, total % 60);
  return text;
}

}  // namespace

SweepProgress::SweepProgress() : tty_(isatty(STDERR_FILENO) == 1) {}

void SweepProgress::update(const SweepSummary& s, int running, int waiting, const std::string& what, bool force) {
  if (!tty_ && what.empty()) return;
  const auto now = Clock::now();
  if (tty_ && what.empty() && !force && now - last_draw_ < std::chrono::milliseconds(250)) return;
  last_draw_ = now;
  const int finished = s.done + s.failed + s.interrupted;
  double eta = -1.0;
  if (runs_finished_ > 0 && started_)
    eta = std::chrono::duration<double>(now - first_start_).count() / runs_finished_ * (s.total - finished);
  char line[320];
  int n = std::snprintf(line, sizeof line, "[%d/%d] done %d (fell %d) failed %d interrupted %d skipped %d running %d",
                        finished, s.total, s.done, s.fell, s.failed, s.interrupted, s.skipped, running);
  if (waiting > 0 && n > 0 && n < static_cast<int>(sizeof line))
    n += std::snprintf(line + n, sizeof line - n, " waiting %d", waiting);
  if (n > 0 && n < static_cast<int>(sizeof line)) std::snprintf(line + n, sizeof line - n, " ETA %s", formatDuration(eta).c_str());
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", line);
  } else {
    std::fprintf(stderr, "%s  %s\n", line, what.c_str());
  }
  std::fflush(stderr);
  drawn_ = true;
}

void SweepProgress::failed(const SweepSummary& s, int running, int waiting, const std::string& description,
                           const std::string& reason) {
  if (tty_ && reasons_shown_.insert(reason).second) {
    std::fprintf(stderr, "\r\033[K%s: error: %s\n", description.c_str(), reason.c_str());
    drawn_ = false;
  }
  update(s, running, waiting, description + ": error: " + reason, true);
}

void SweepProgress::started() {
  if (!started_) first_start_ = Clock::now();
  started_ = true;
}

void SweepProgress::end(const SweepSummary& s) {
  if (!tty_ || !drawn_) return;
  update(s, 0, 0, "", true);
  std::fputc('\n', stderr);
}

std::string runOutcomeText(const std::string& out) {
  try {
    const YAML::Node metrics = YAML::Load(out)["metrics"];
    if (!metrics["fell"] || metrics["fell"].as<double>() < 0.5) return "done";
    char text[200];
    std::snprintf(text, sizeof text, "fell (%s at %.2f s)",
                  metrics["fall_reason"] ? metrics["fall_reason"].as<std::string>().c_str() : "?",
                  metrics["fall_time_s"] ? metrics["fall_time_s"].as<double>() : 0.0);
    return text;
  } catch (const YAML::Exception&) {
    return "done";
  }
}

}  // namespace stairlab
