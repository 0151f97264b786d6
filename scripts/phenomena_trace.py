#!/usr/bin/env python3
"""Trace measures for the phenomena of issue 9 §3 (README "Does the simulation behave like HRP-4?").

Reads `stairlab run --trace` CSV files and prints one line per file:
  osc  TRACE...  DCM error over the walking part (first single support to the last cycle):
                 rms, rms of its part above 2 Hz (error minus its 0.5 s centred moving average),
                 sign changes per second of that part (x), and the peak of its spectrum (1-25 Hz).
  push TRACE...  DCM error e_x = dcm_x - dcm_ref_x (minus its pre-push mean) after a push
                 starting at --push-time-s: peak within 1 s of it, overshoot (largest opposite-sign excursion after the peak / peak), sign
                 changes after the peak, settling time (from the push's end until |e_x| stays
                 below 10 % of the peak, at least 2 mm).
  tilt TRACE...  per single support: largest root-link tilt from vertical (base_tilt_rad, truth)
                 and its largest excess over the IK's commanded tilt, and the most heel-ward measured ZMP relative to the pattern ZMP (min zmp_x - zmp_ref_x);
                 then the heel tilt of the stance sole (L or R: the foot the wrench QP loads),
                 from its truth pitch (<side>_sole_pitch_rad, > 0 toe down): its largest heel-down
                 pitch (max of -pitch, the toe lifting), in rad, and the time it spends more than
                 0.01 rad heel-down, in s.
"""
import argparse
import cmath
import csv
import math


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {k: [] for k in rows[0]} if rows else {}
    for row in rows:
        for k, v in row.items():
            try:
                cols[k].append(float(v))
            except ValueError:
                cols[k].append(v)
    return cols


def moving_average(x, half_width):
    prefix = [0.0]
    for v in x:
        prefix.append(prefix[-1] + v)
    out = []
    for i in range(len(x)):
        lo, hi = max(0, i - half_width), min(len(x), i + half_width + 1)
        out.append((prefix[hi] - prefix[lo]) / (hi - lo))
    return out


def sign_changes(x):
    signs = [v > 0 for v in x if v != 0.0]
    return sum(1 for a, b in zip(signs, signs[1:]) if a != b)


def spectrum_peak(x, dt, f_lo=1.0, f_hi=25.0):
    n = len(x)
    mean = sum(x) / n
    best = (0.0, 0.0)
    df = 1.0 / (n * dt)
    k = max(1, int(f_lo / df))
    while k * df <= f_hi and k < n // 2:
        w = cmath.exp(-2j * math.pi * k / n)
        acc, z = 0j, 1 + 0j
        for v in x:
            acc += (v - mean) * z
            z *= w
        amp = 2.0 * abs(acc) / n
        if amp > best[1]:
            best = (k * df, amp)
        k += 1
    return best


def rms(x):
    return math.sqrt(sum(v * v for v in x) / len(x)) if x else float("nan")


def osc(path):
    c = load(path)
    t = c["time_s"]
    start = next(i for i, p in enumerate(c["phase"]) if p == "single_support")
    dt = t[1] - t[0]
    ex = [r - m for r, m in zip(c["dcm_ref_x"][start:], c["dcm_x"][start:])]
    ey = [r - m for r, m in zip(c["dcm_ref_y"][start:], c["dcm_y"][start:])]
    half = int(round(0.25 / dt))
    hx = [a - b for a, b in zip(ex, moving_average(ex, half))]
    hy = [a - b for a, b in zip(ey, moving_average(ey, half))]
    duration = t[-1] - t[start]
    fx, ax = spectrum_peak(ex, dt)
    fy, ay = spectrum_peak(ey, dt)
    print(f"{path}: walk {duration:.2f} s  dcm_rms {rms([math.hypot(a, b) for a, b in zip(ex, ey)]):.4f} m  "
          f"hf_rms x {rms(hx):.4f} y {rms(hy):.4f} m  hf_sign_changes_x {sign_changes(hx) / duration:.1f}/s  "
          f"peak x {fx:.2f} Hz {ax:.4f} m  y {fy:.2f} Hz {ay:.4f} m")


def push(path, push_time_s, push_duration_s):
    c = load(path)
    t = c["time_s"]
    e = [m - r for r, m in zip(c["dcm_ref_x"], c["dcm_x"])]
    i0 = next(i for i, v in enumerate(t) if v >= push_time_s)
    base = sum(e[:i0]) / i0 if i0 else 0.0
    e = [v - base for v in e]
    i1 = next((i for i, v in enumerate(t) if v >= push_time_s + 1.0), len(t) - 1)
    ipk = max(range(i0, i1 + 1), key=lambda i: abs(e[i]))
    peak = e[ipk]
    overshoot = max((-math.copysign(1.0, peak) * v for v in e[ipk:]), default=0.0)
    band = max(0.1 * abs(peak), 0.002)
    last_out = max((i for i in range(ipk, len(e)) if abs(e[i]) > band), default=ipk)
    settle = t[last_out] - (push_time_s + push_duration_s)
    tail = "never within the run" if last_out == len(e) - 1 else f"{settle:.3f} s"
    print(f"{path}: pre-push mean {base:.4f} m  peak {peak:.4f} m at {t[ipk]:.3f} s  "
          f"overshoot {overshoot:.4f} m ({100 * overshoot / abs(peak):.0f} %)  "
          f"sign changes after peak {sign_changes(e[ipk:])}  settling (10 %, >= 2 mm) {tail}")


HEEL_TILT_RAD = 0.01


def tilt(path):
    c = load(path)
    out = []
    spans = {}
    for i, (p, s) in enumerate(zip(c["phase"], c["step"])):
        if p == "single_support":
            spans.setdefault(int(s), []).append(i)
    for s, idx in sorted(spans.items()):
        tilt_max = max(c["base_tilt_rad"][i] for i in idx)
        heel = min(c["zmp_x"][i] - c["zmp_ref_x"][i] for i in idx if c["zmp_valid"][i] > 0.5)
        excess = max(c["base_tilt_rad"][i] - c["commanded_base_tilt_rad"][i] for i in idx)
        left = sum(c["left_fz_target_n"][i] - c["right_fz_target_n"][i] for i in idx) > 0
        pitch = c["left_sole_pitch_rad" if left else "right_sole_pitch_rad"]
        heel_down = max(-pitch[i] for i in idx)
        tilted_s = sum(1 for i in idx if -pitch[i] > HEEL_TILT_RAD) * (c["time_s"][1] - c["time_s"][0])
        out.append(f"SS{s}: tilt_max {tilt_max:.4f} rad (over commanded {excess:.4f}), "
                   f"min(zmp_x - zmp_ref_x) {heel:.4f} m, {'L' if left else 'R'} sole heel-down max "
                   f"{heel_down:.4f} rad, {tilted_s:.3f} s beyond {HEEL_TILT_RAD} rad")
    print(f"{path}: " + "; ".join(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("measure", choices=["osc", "push", "tilt"])
    ap.add_argument("traces", nargs="+")
    ap.add_argument("--push-time-s", type=float, default=2.0)
    ap.add_argument("--push-duration-s", type=float, default=0.1)
    a = ap.parse_args()
    for path in a.traces:
        if a.measure == "osc":
            osc(path)
        elif a.measure == "push":
            push(path, a.push_time_s, a.push_duration_s)
        else:
            tilt(path)


if __name__ == "__main__":
    main()
