#include "stabilizer/DcmOscillation.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <numbers>

namespace stairlab {

std::vector<Eigen::Vector2d> highFrequencyPart(std::span<const Eigen::Vector2d> e, double dt_s) {
  assert(dt_s > 0.0);
  const auto n = static_cast<long>(e.size());
  const long half = std::lround(kOscillationAverageHalfWindow_s / dt_s);
  std::vector<Eigen::Vector2d> prefix(e.size() + 1, Eigen::Vector2d::Zero());
  for (long i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + e[i];
  std::vector<Eigen::Vector2d> h(e.size());
  for (long i = 0; i < n; ++i) {
    const long lo = std::max(0L, i - half), hi = std::min(n, i + half + 1);
    h[i] = e[i] - (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
  }
  return h;
}

double spectrumPeak_hz(std::span<const Eigen::Vector2d> x, double dt_s) {
  assert(dt_s > 0.0);
  const size_t n = x.size();
  if (n < 2) return 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& v : x) mean += v;
  mean /= static_cast<double>(n);
  std::vector<Eigen::Vector2d> windowed(n);
  for (size_t j = 0; j < n; ++j) {
    const double s = std::sin(std::numbers::pi * static_cast<double>(j) / static_cast<double>(n - 1));
    windowed[j] = s * s * (x[j] - mean);
  }
  const double nyquist_hz = 0.5 / dt_s;
  // Grid points k = 0 .. last: f_k = low + (k − 1) step, so k = 0 and k = last are the neighbours
  // one step outside the band.
  const int inside = static_cast<int>(std::floor((kOscillationBandHigh_hz - kOscillationBandLow_hz) / kOscillationGridStep_hz + 1e-9)) + 1;
  std::vector<double> power(inside + 2, 0.0);
  auto frequency = [](int k) { return kOscillationBandLow_hz + (k - 1) * kOscillationGridStep_hz; };
  for (int k = 0; k < inside + 2; ++k) {
    const double f = frequency(k);
    if (f >= nyquist_hz) break;
    const std::complex<double> turn = std::polar(1.0, -2.0 * std::numbers::pi * f * dt_s);
    std::complex<double> z = 1.0, sum_x = 0.0, sum_y = 0.0;
    for (const auto& v : windowed) {
      sum_x += v.x() * z;
      sum_y += v.y() * z;
      z *= turn;
    }
    power[k] = std::norm(sum_x) + std::norm(sum_y);
  }
  double best_power = 0.0, best_hz = 0.0;
  for (int k = 1; k <= inside; ++k) {
    if (frequency(k) >= nyquist_hz) break;
    const bool peak = power[k] >= power[k - 1] && power[k] >= power[k + 1];
    if (peak && power[k] > best_power) {
      best_power = power[k];
      best_hz = frequency(k);
    }
  }
  return best_hz;
}

DcmOscillation dcmOscillation(std::span<const Eigen::Vector2d> e, double dt_s) {
  assert(dt_s > 0.0);
  if (static_cast<double>(e.size()) * dt_s < kOscillationMinDuration_s) return {};
  const std::vector<Eigen::Vector2d> h = highFrequencyPart(e, dt_s);
  double squares = 0.0;
  for (const auto& v : h) squares += v.squaredNorm();
  return {std::sqrt(squares / static_cast<double>(h.size())), spectrumPeak_hz(h, dt_s)};
}

}  // namespace stairlab
