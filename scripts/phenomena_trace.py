#!/usr/bin/env python3
"""Trace measures for the phenomena of issue 9 §3 (docs/findings.md, "Does the simulation behave like HRP-4?").

Reads `stairlab run --trace` CSV files and prints one line per file:
  osc  TRACE...  DCM error over the walking part (first single support to the last cycle):
                 rms, rms of its part above 2 Hz (error minus its 0.5 s centred moving average),
                 sign changes per second of that part (x), and the peak of its spectrum (1-25 Hz).
  push TRACE...  DCM error e_x = dcm_x_m - dcm_ref_x_m (minus its pre-push mean) after a push
                 starting at --push-time-s: peak within 1 s of it, overshoot (largest opposite-sign excursion after the peak / peak), sign
                 changes after the peak, settling time (from the push's end until |e_x| stays
                 below 10 % of the peak, at least 2 mm).
  tilt TRACE...  per single support: largest root-link tilt from vertical (base_tilt_rad, truth)
                 and its largest excess over the IK's commanded tilt, and the most heel-ward measured ZMP relative to the pattern ZMP (min zmp_x_m - zmp_ref_x_m);
                 then the heel tilt of the stance sole (L or R: the foot the wrench QP loads),
                 from its truth pitch (<side>_sole_pitch_rad, > 0 toe down): its largest heel-down
                 pitch (max of -pitch, the toe lifting), in rad, and the time it spends more than
                 0.01 rad heel-down, in s.
osc_measures, push_measures and tilt_measures return the same figures as dicts (SI units) for
scripts/findings.py, which reads them from the traces of `stairlab rerun`.
"""
import argparse
import cmath
import csv
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "runner", "plot"))
import trace_format  # noqa: E402


def load(path):
    """{column: [values]} of a trace of either format, under the current column names."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        _, header = trace_format.read_header(reader)
        rows = [row for row in reader if row]
    cols = {k: [] for k in header or []}
    for row in rows:
        for k, v in zip(header, row):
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


def osc_measures(c):
    """The `osc` measures of one loaded trace, as a dict (SI units; see the module's header)."""
    t = c["time_s"]
    start = next(i for i, p in enumerate(c["phase"]) if p == "single_support")
    dt = t[1] - t[0]
    ex = [r - m for r, m in zip(c["dcm_ref_x_m"][start:], c["dcm_x_m"][start:])]
    ey = [r - m for r, m in zip(c["dcm_ref_y_m"][start:], c["dcm_y_m"][start:])]
    half = int(round(0.25 / dt))
    hx = [a - b for a, b in zip(ex, moving_average(ex, half))]
    hy = [a - b for a, b in zip(ey, moving_average(ey, half))]
    duration = t[-1] - t[start]
    fx, ax = spectrum_peak(ex, dt)
    fy, ay = spectrum_peak(ey, dt)
    return {"walk_s": duration, "dcm_rms_m": rms([math.hypot(a, b) for a, b in zip(ex, ey)]),
            "hf_rms_x_m": rms(hx), "hf_rms_y_m": rms(hy), "hf_rms_m": rms([math.hypot(a, b) for a, b in zip(hx, hy)]),
            "hf_sign_changes_x_per_s": sign_changes(hx) / duration,
            "peak_x_hz": fx, "peak_x_m": ax, "peak_y_hz": fy, "peak_y_m": ay,
            "peak_hz": fx if ax >= ay else fy}


def osc(path):
    m = osc_measures(load(path))
    print(f"{path}: walk {m['walk_s']:.2f} s  dcm_rms {m['dcm_rms_m']:.4f} m  "
          f"hf_rms x {m['hf_rms_x_m']:.4f} y {m['hf_rms_y_m']:.4f} m  hf_sign_changes_x {m['hf_sign_changes_x_per_s']:.1f}/s  "
          f"peak x {m['peak_x_hz']:.2f} Hz {m['peak_x_m']:.4f} m  y {m['peak_y_hz']:.2f} Hz {m['peak_y_m']:.4f} m")


def push_measures(c, push_time_s, push_duration_s):
    """The `push` measures of one loaded trace, as a dict; settle_s is None when e_x never stays in its band."""
    t = c["time_s"]
    e = [m - r for r, m in zip(c["dcm_ref_x_m"], c["dcm_x_m"])]
    i0 = next(i for i, v in enumerate(t) if v >= push_time_s)
    base = sum(e[:i0]) / i0 if i0 else 0.0
    e = [v - base for v in e]
    i1 = next((i for i, v in enumerate(t) if v >= push_time_s + 1.0), len(t) - 1)
    ipk = max(range(i0, i1 + 1), key=lambda i: abs(e[i]))
    peak = e[ipk]
    overshoot = max((-math.copysign(1.0, peak) * v for v in e[ipk:]), default=0.0)
    band = max(0.1 * abs(peak), 0.002)
    last_out = max((i for i in range(ipk, len(e)) if abs(e[i]) > band), default=ipk)
    settle = None if last_out == len(e) - 1 else t[last_out] - (push_time_s + push_duration_s)
    return {"pre_push_mean_m": base, "peak_m": peak, "peak_time_s": t[ipk], "overshoot_m": overshoot,
            "overshoot_ratio": overshoot / abs(peak), "sign_changes": sign_changes(e[ipk:]), "settle_s": settle,
            "after_push_s": t[-1] - (push_time_s + push_duration_s)}


def push(path, push_time_s, push_duration_s):
    m = push_measures(load(path), push_time_s, push_duration_s)
    tail = "never within the run" if m["settle_s"] is None else f"{m['settle_s']:.3f} s"
    print(f"{path}: pre-push mean {m['pre_push_mean_m']:.4f} m  peak {m['peak_m']:.4f} m at {m['peak_time_s']:.3f} s  "
          f"overshoot {m['overshoot_m']:.4f} m ({100 * m['overshoot_ratio']:.0f} %)  "
          f"sign changes after peak {m['sign_changes']}  settling (10 %, >= 2 mm) {tail}")


HEEL_TILT_RAD = 0.01


def tilt_measures(c):
    """The `tilt` measures of one loaded trace: one dict per single support, in step order."""
    spans = {}
    for i, (p, s) in enumerate(zip(c["phase"], c["step"])):
        if p == "single_support":
            spans.setdefault(int(s), []).append(i)
    out = []
    for s, idx in sorted(spans.items()):
        left = sum(c["left_fz_target_n"][i] - c["right_fz_target_n"][i] for i in idx) > 0
        pitch = c["left_sole_pitch_rad" if left else "right_sole_pitch_rad"]
        out.append({
            "step": s, "side": "L" if left else "R",
            "tilt_max_rad": max(c["base_tilt_rad"][i] for i in idx),
            "tilt_excess_rad": max(c["base_tilt_rad"][i] - c["commanded_base_tilt_rad"][i] for i in idx),
            "heel_zmp_m": min(c["zmp_x_m"][i] - c["zmp_ref_x_m"][i] for i in idx if c["zmp_valid"][i] > 0.5),
            "heel_down_max_rad": max(-pitch[i] for i in idx),
            "heel_down_s": sum(1 for i in idx if -pitch[i] > HEEL_TILT_RAD) * (c["time_s"][1] - c["time_s"][0])})
    return out


def tilt(path):
    out = [f"SS{m['step']}: tilt_max {m['tilt_max_rad']:.4f} rad (over commanded {m['tilt_excess_rad']:.4f}), "
           f"min(zmp_x_m - zmp_ref_x_m) {m['heel_zmp_m']:.4f} m, {m['side']} sole heel-down max "
           f"{m['heel_down_max_rad']:.4f} rad, {m['heel_down_s']:.3f} s beyond {HEEL_TILT_RAD} rad"
           for m in tilt_measures(load(path))]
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
