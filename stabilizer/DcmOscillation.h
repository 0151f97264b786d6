// How much the horizontal DCM error e = (ξ_d − ξ_m).xy (pattern minus observer, W) oscillates
// over a stretch of a run sampled every control period: its high-frequency part (e minus its
// 0.5 s centred moving average), that part's RMS, and the frequency of the largest peak of its
// spectrum within 1–25 Hz. These define the run metrics dcm_error_hf_rms_m and
// dcm_error_peak_hz (runner/config/ClosedLoopMetrics.h); scripts/phenomena_trace.py `osc` builds the
// same high-frequency part from a trace.
//
// Why a 0.5 s moving average: it follows the gait (a step every 1.6 s, the lateral sway over two)
// and has zero gain near 2, 4, 6 ... Hz, so the part it leaves keeps what is above ~2 Hz: the
// discrete average of N = 2h + 1 samples passes a tone of frequency f with gain
// G(f) = sin(π f N dt) / (N sin(π f dt)) (zero at multiples of 1 / (N dt), 1.98 Hz for 101
// samples of 5 ms), so the high-frequency part keeps 1 − G(f) of it: 0.03 at 0.25 Hz, 0.14 at
// 0.6 Hz, 0.36 at 1 Hz, 0.99 at 4 Hz, 1.21 at 3 Hz (the average's first side lobe).
//
// Pure math, no allocation but the returned vectors; called once per run, when its metrics are
// finished (never in the control cycle).
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

namespace stairlab {

// The centred moving average spans 2 round(kOscillationAverageHalfWindow_s / dt) + 1 samples [s].
constexpr double kOscillationAverageHalfWindow_s = 0.25;
// The band searched for the spectrum's peak and the step of its frequency grid [Hz].
constexpr double kOscillationBandLow_hz = 1.0;
constexpr double kOscillationBandHigh_hz = 25.0;
constexpr double kOscillationGridStep_hz = 0.05;
// A stretch shorter than this (N dt, N samples) gives no measure: both are 0 [s]. One period of
// the band's lowest frequency, and twice the moving average's window.
constexpr double kOscillationMinDuration_s = 1.0;

struct DcmOscillation {
  double hf_rms_m = 0.0;  // sqrt(mean_i ‖h_i‖²), h the high-frequency part [m]
  double peak_hz = 0.0;   // spectrumPeak_hz(h) [Hz]
};

// h_i = e_i − mean(e_{i−k}, |k| ≤ half), half = round(kOscillationAverageHalfWindow_s / dt_s), per
// axis, the window cut at the ends of the stretch (its samples only, as phenomena_trace.py's
// moving_average). Same length as `e`; dt_s > 0.
std::vector<Eigen::Vector2d> highFrequencyPart(std::span<const Eigen::Vector2d> e, double dt_s);

// The frequency of the largest peak of the power spectrum of `x` in [kOscillationBandLow_hz,
// kOscillationBandHigh_hz] (clipped below the Nyquist frequency 1 / (2 dt_s)): each axis minus
// its mean, times a Hann window w_j = sin²(π j / (N − 1)), Fourier transformed (a direct DFT) on
// the grid f = 1, 1.05, ..., 25 Hz; power |X_x(f)|² + |X_y(f)|². A peak is a grid point whose power
// is at least its two neighbours' (the grid extended one step beyond the band to judge its
// ends), so that a slope leaking in at a band edge is not one. Resolution: the grid locates a
// lone tone to within half a step (0.025 Hz); two tones closer than about the Hann main lobe's
// half-width 2 / (N dt) (0.29 Hz for a 7 s stretch) merge into one peak. 0 when x has fewer than
// 2 samples or no peak with positive power in the band.
double spectrumPeak_hz(std::span<const Eigen::Vector2d> x, double dt_s);

// Both measures of the error `e` sampled every dt_s; {0, 0} when N dt < kOscillationMinDuration_s.
DcmOscillation dcmOscillation(std::span<const Eigen::Vector2d> e, double dt_s);

}  // namespace stairlab
