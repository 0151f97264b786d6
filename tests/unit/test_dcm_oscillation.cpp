// DcmOscillation: the high-frequency part of the horizontal DCM error (minus its 0.5 s centred
// moving average), its RMS and its spectrum's peak in 1-25 Hz, on synthetic tones whose answers
// are known in closed form: the discrete average of N = 2h + 1 samples passes a tone of frequency
// f with gain G(f) = sin(π f N dt) / (N sin(π f dt)), so away from the ends of the stretch the
// high-frequency part of a tone of amplitude A is a tone of amplitude (1 − G(f)) A.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "stabilizer/DcmOscillation.h"

namespace stairlab {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt_s = 0.005;        // the paper's control period
constexpr double kDuration_s = 10.0;   // a walking part of a few steps
constexpr int kHalf = 50;              // round(0.25 s / 5 ms)
constexpr int kWindow = 2 * kHalf + 1;

struct Tone {
  double hz, amplitude_x_m, amplitude_y_m, phase_rad = 0.0;
};

std::vector<Eigen::Vector2d> signal(const std::vector<Tone>& tones, double duration_s = kDuration_s) {
  const int n = static_cast<int>(std::lround(duration_s / kDt_s));
  std::vector<Eigen::Vector2d> e(n, Eigen::Vector2d::Zero());
  for (int i = 0; i < n; ++i)
    for (const Tone& t : tones) {
      const double s = std::sin(2.0 * kPi * t.hz * i * kDt_s + t.phase_rad);
      e[i] += Eigen::Vector2d(t.amplitude_x_m, t.amplitude_y_m) * s;
    }
  return e;
}

// The moving average's gain at f (the closed form above).
double averageGain(double hz) { return std::sin(kPi * hz * kWindow * kDt_s) / (kWindow * std::sin(kPi * hz * kDt_s)); }

// The RMS of the 2-D high-frequency part far from the ends: each tone's residual (1 − G) A, whose
// mean square is half its squared amplitude per axis (tones of distinct frequencies are
// orthogonal over whole periods).
double interiorHfRms(const std::vector<Tone>& tones) {
  double ms = 0.0;
  for (const Tone& t : tones) {
    const double g = 1.0 - averageGain(t.hz);
    ms += 0.5 * g * g * (t.amplitude_x_m * t.amplitude_x_m + t.amplitude_y_m * t.amplitude_y_m);
  }
  return std::sqrt(ms);
}

// Half a grid step: where the grid can put a lone tone's peak.
constexpr double kGridTolerance_hz = 0.5 * kOscillationGridStep_hz + 1e-9;

TEST(DcmOscillation, MovingAverageResidualMatchesTheClosedFormInTheInterior) {
  const std::vector<Tone> tones = {{4.0, 0.002, 0.001, 0.3}, {0.25, 0.01, 0.008, 1.0}};
  const std::vector<Eigen::Vector2d> e = signal(tones);
  const std::vector<Eigen::Vector2d> h = highFrequencyPart(e, kDt_s);
  ASSERT_EQ(h.size(), e.size());
  // At a sample whose window fits, h is exactly the sum of the tones' residuals: e − average,
  // with the average of each tone its gain times the tone (the window is centred, so no phase).
  for (int i : {kHalf, 400, 1000, static_cast<int>(e.size()) - 1 - kHalf}) {
    Eigen::Vector2d expected = Eigen::Vector2d::Zero();
    for (const Tone& t : tones)
      expected += (1.0 - averageGain(t.hz)) * Eigen::Vector2d(t.amplitude_x_m, t.amplitude_y_m) *
                  std::sin(2.0 * kPi * t.hz * i * kDt_s + t.phase_rad);
    EXPECT_NEAR((h[i] - expected).norm(), 0.0, 1e-12) << i;  // rounding of 100-term sums of mm
  }
  // At the first sample the window is cut to its second half: h_0 = e_0 − mean(e_0..e_h).
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 0; i <= kHalf; ++i) mean += e[i] / (kHalf + 1.0);
  EXPECT_NEAR((h[0] - (e[0] - mean)).norm(), 0.0, 1e-15);
}

// A 4 Hz tone of amplitude A on a slow 0.25 Hz component five times larger: the 0.5 s average
// nearly cancels at 4 Hz, so the RMS is A/√2 up to three small terms, together within 3 %: −1 %
// from the average's gain at 4 Hz (1 − G = 0.990 for the 0.505 s of 101 samples), +0.7 % from
// the slow part's residual (1 − G(0.25 Hz) = 0.026 of 10 and 8 mm) and about +1 % from the ends,
// where 2h of N = 2000 samples (5 %) see a shortened average.
TEST(DcmOscillation, HfRmsOfAToneOnASlowComponentIsItsRms) {
  constexpr double kA_m = 0.002;
  const std::vector<Tone> tones = {{4.0, kA_m, 0.0, 0.3}, {0.25, 5 * kA_m, 4 * kA_m, 1.0}};
  const DcmOscillation osc = dcmOscillation(signal(tones), kDt_s);
  constexpr double kGainResidualAndEnds = 0.03;
  EXPECT_NEAR(osc.hf_rms_m, kA_m / std::sqrt(2.0), kGainResidualAndEnds * kA_m / std::sqrt(2.0));
  // The closed-form interior value leaves only the ends: 5 % of the samples, where the shortened
  // average of the slow part lags its slope by up to 2π 0.25 Hz 12.8 mm × 0.125 s = 2.5 mm (first
  // and last samples), falling to 0 within 0.25 s; that adds under 2 % to the RMS.
  constexpr double kEnds = 0.02;
  EXPECT_NEAR(osc.hf_rms_m, interiorHfRms(tones), kEnds * interiorHfRms(tones));
  EXPECT_NEAR(osc.peak_hz, 4.0, kGridTolerance_hz);
}

// Off the grid: a 6.37 Hz tone, in y this time, is found within half a grid step (at 6.35 Hz).
TEST(DcmOscillation, PeakOfAnOffGridToneWithinHalfAGridStep) {
  const DcmOscillation osc = dcmOscillation(signal({{6.37, 0.0, 0.001}, {0.25, 0.005, 0.005, 0.5}}), kDt_s);
  EXPECT_NEAR(osc.peak_hz, 6.37, kGridTolerance_hz);
}

// A slow signal alone (0.25 Hz, 1 cm in x, 6 mm in y) leaves a high-frequency part under 5 % of
// its RMS: the residual 1 − G(0.25 Hz) = 0.026 in the interior, and more at the ends, where the
// shortened average lags the slope by up to 2π 0.25 Hz 1 cm × 0.125 s = 2 mm (first and last
// samples), falling to 0 over 0.25 s: on 5 % of the samples, up to 1.7 times the interior RMS.
TEST(DcmOscillation, SlowSignalAloneGivesASmallHfRms) {
  const std::vector<Tone> slow = {{0.25, 0.01, 0.006, 0.2}};
  const double rms = std::sqrt(0.5 * (0.01 * 0.01 + 0.006 * 0.006));
  const DcmOscillation osc = dcmOscillation(signal(slow), kDt_s);
  EXPECT_LT(osc.hf_rms_m, 0.05 * rms);
  EXPECT_GT(osc.hf_rms_m, interiorHfRms(slow));  // the ends only add
  EXPECT_LT(osc.hf_rms_m, 2.0 * interiorHfRms(slow));
}

// Two tones: the peak is the one with more power in the high-frequency part (amplitudes 1 and
// 2 mm at 3 and 7 Hz; the residual gains 1.21 and 1.09 keep the order), whichever is larger.
TEST(DcmOscillation, TwoTonesGiveTheLargerOnesFrequency) {
  EXPECT_NEAR(dcmOscillation(signal({{3.0, 0.001, 0.0}, {7.0, 0.002, 0.0}}), kDt_s).peak_hz, 7.0, kGridTolerance_hz);
  EXPECT_NEAR(dcmOscillation(signal({{3.0, 0.002, 0.0}, {7.0, 0.001, 0.0}}), kDt_s).peak_hz, 3.0, kGridTolerance_hz);
}

// Power is summed over x and y: a 5 Hz tone of 1.2 mm on both axes (2.88 mm² in all) beats a
// 9 Hz tone of 1.5 mm on x alone (2.25 mm²), though the 9 Hz one is larger on either axis.
TEST(DcmOscillation, PeakSumsThePowerOfBothAxes) {
  const DcmOscillation osc = dcmOscillation(signal({{5.0, 0.0012, 0.0012}, {9.0, 0.0015, 0.0}}), kDt_s);
  EXPECT_NEAR(osc.peak_hz, 5.0, kGridTolerance_hz);
}

// A 0.9 Hz sway of 1 cm leaves 30 % (1 − G(0.9 Hz)) in the high-frequency part, whose spectrum is
// still falling at the band's 1 Hz end: that slope is no peak, the small 6 Hz tone is.
TEST(DcmOscillation, SlopeAtTheBandEdgeIsNoPeak) {
  const DcmOscillation osc = dcmOscillation(signal({{0.9, 0.01, 0.0}, {6.0, 0.0005, 0.0}}), kDt_s);
  EXPECT_NEAR(osc.peak_hz, 6.0, kGridTolerance_hz);
}

// Too short a stretch (under kOscillationMinDuration_s = 1 s) gives 0 for both; 1 s gives both.
TEST(DcmOscillation, ShorterThanOneSecondGivesZero) {
  const DcmOscillation none = dcmOscillation({}, kDt_s);
  EXPECT_EQ(none.hf_rms_m, 0.0);
  EXPECT_EQ(none.peak_hz, 0.0);
  const DcmOscillation short_one = dcmOscillation(signal({{4.0, 0.002, 0.0}}, 0.995), kDt_s);
  EXPECT_EQ(short_one.hf_rms_m, 0.0);
  EXPECT_EQ(short_one.peak_hz, 0.0);
  const DcmOscillation one_second = dcmOscillation(signal({{4.0, 0.002, 0.0}}, 1.0), kDt_s);
  EXPECT_GT(one_second.hf_rms_m, 0.0);
  // One second: the Hann main lobe is ±2 Hz wide, so only the grid and the lobe's centre matter.
  EXPECT_NEAR(one_second.peak_hz, 4.0, 0.1);
}

// No error at all: no power, so no peak.
TEST(DcmOscillation, ZeroErrorHasNoPeak) {
  const DcmOscillation osc = dcmOscillation(std::vector<Eigen::Vector2d>(2000, Eigen::Vector2d::Zero()), kDt_s);
  EXPECT_EQ(osc.hf_rms_m, 0.0);
  EXPECT_EQ(osc.peak_hz, 0.0);
}

}  // namespace
}  // namespace stairlab
