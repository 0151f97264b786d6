#!/usr/bin/python3
"""Plots stairlab control traces (CSV from `stairlab run --trace`) like Figs. 4-6 of Caron et al.

For each trace writes <stem>-dcm.png (DCM reference vs measured, Fig. 5) and <stem>-zmp.png
(ZMP reference, distributed and measured, Fig. 6); with two or more traces also
compare-dcm-zmp.png (one block of DCM and ZMP panels per trace, stacked like Fig. 4).
Columns are looked up by name; extra columns are ignored; traces of both formats load (the format-1
names are renamed by trace_format.py beside this script). Output is byte-for-byte deterministic.

Usage: plot_traces.py TRACE.csv [TRACE2.csv ...] --out DIR [--labels A,B]
Exit status: 0 on success, 2 on bad input (missing file, missing column, unparsable value).
"""

import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import trace_format  # noqa: E402

PROG = "plot_traces.py"
DPI = 100

# Columns the plots read; `step` is optional (only labels the steps). `stairlab plot` has already
# checked the header against the trace field list (runner/sim/TraceRow.h); this check serves
# direct use of the script.
REQUIRED_COLUMNS = (
    "time_s", "phase",
    "dcm_ref_x_m", "dcm_ref_y_m", "dcm_x_m", "dcm_y_m",
    "zmp_ref_x_m", "zmp_ref_y_m", "zmp_qp_x_m", "zmp_qp_y_m", "zmp_x_m", "zmp_y_m", "zmp_valid",
)
NUMERIC_COLUMNS = tuple(c for c in REQUIRED_COLUMNS if c != "phase")

SINGLE_SUPPORT_COLOR = "#dbe9f6"
DOUBLE_SUPPORT_COLOR = "#ececec"
REFERENCE_STYLE = dict(color="black", linestyle="--", linewidth=1.4)
MEASURED_STYLE = dict(color="#d62728", linewidth=1.2)
DISTRIBUTED_STYLE = dict(color="#1f77b4", linewidth=1.4)
ZMP_MEASURED_STYLE = dict(color="#d62728", linewidth=0.9, alpha=0.85)


class InputError(Exception):
    """Bad input: reported as one line on stderr, exit status 2."""


def fail(message):
    print(f"{PROG}: error: {message}", file=sys.stderr)
    sys.exit(2)


try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    import numpy as np
except ImportError:
    fail("python3-matplotlib is not installed: run scripts/install-deps.sh")


def load_trace(path):
    """Returns {column: numpy array} for the numeric columns, plus 'phase' (list of str) and
    'step' (int array, or None when the column is absent)."""
    try:
        return read_trace(path)
    except (UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"{path}: not a trace CSV ({type(e).__name__})") from None


def read_trace(path):
    """load_trace's reading; raises InputError, UnicodeDecodeError or csv.Error."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file")
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            fmt, header = trace_format.read_header(reader)
        except trace_format.TraceFormatError as e:
            raise InputError(f"{path}: {e}") from None
        if header is None:
            raise InputError(f"{path}: empty file (no header row)")
        index = {name: i for i, name in enumerate(header)}
        missing = [c for c in REQUIRED_COLUMNS if c not in index]
        if missing:
            raise InputError(f"{path}: missing columns: {', '.join(missing)}")
        wanted = list(REQUIRED_COLUMNS) + (["step"] if "step" in index else [])
        columns = {c: [] for c in wanted}
        for line_no, row in enumerate(reader, start=2 if fmt < 2 else 3):
            if not row:
                continue
            if len(row) < len(header):
                raise InputError(f"{path}:{line_no}: {len(row)} fields, header has {len(header)}")
            for c in wanted:
                columns[c].append(row[index[c]].strip())
    if not columns["time_s"]:
        raise InputError(f"{path}: no data rows")
    trace = {"phase": columns["phase"]}
    for c in wanted:
        if c == "phase":
            continue
        try:
            trace[c] = np.array([float(v) for v in columns[c]])
        except ValueError as e:
            raise InputError(f"{path}: column {c}: {e}") from None
    trace["step"] = trace["step"].astype(int) if "step" in trace else None
    return trace


def support_intervals(trace):
    """[(t_begin, t_end, kind)] with kind 'single' or 'double', from the phase column."""
    t = trace["time_s"]
    phases = trace["phase"]
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    intervals = []
    begin = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or phases[i] != phases[begin]:
            name = phases[begin]
            kind = "single" if "single" in name else "double" if "double" in name else None
            if kind is not None:
                t_end = t[i] if i < len(t) else t[-1] + dt
                if intervals and intervals[-1][2] == kind and intervals[-1][1] == t[begin]:
                    intervals[-1] = (intervals[-1][0], t_end, kind)
                else:
                    intervals.append((t[begin], t_end, kind))
            begin = i
    return intervals


def shade_phases(ax, intervals):
    for t0, t1, kind in intervals:
        color = SINGLE_SUPPORT_COLOR if kind == "single" else DOUBLE_SUPPORT_COLOR
        ax.axvspan(t0, t1, color=color, linewidth=0, zorder=0)


def phase_legend_handles():
    return [Patch(facecolor=SINGLE_SUPPORT_COLOR, label="single support"),
            Patch(facecolor=DOUBLE_SUPPORT_COLOR, label="double support")]


def label_steps(ax, trace):
    """Writes each single-support step's number at the top of `ax`."""
    if trace["step"] is None:
        return
    t = trace["time_s"]
    single = np.array(["single" in p for p in trace["phase"]])
    transform = ax.get_xaxis_transform()
    for step in np.unique(trace["step"][single]):
        times = t[single & (trace["step"] == step)]
        ax.text(0.5 * (times[0] + times[-1]), 0.97, f"step {step}", transform=transform,
                ha="center", va="top", fontsize=8, color="#555555")


def measured_zmp(trace, axis):
    """Measured ZMP along `axis`, NaN where the measurement is invalid (feet unloaded)."""
    z = trace[f"zmp_{axis}_m"].copy()
    z[trace["zmp_valid"] < 0.5] = np.nan
    return z


def plot_dcm_axis(ax, trace, axis):
    t = trace["time_s"]
    ax.plot(t, trace[f"dcm_ref_{axis}_m"], label=r"reference $\xi_d$", **REFERENCE_STYLE)
    ax.plot(t, trace[f"dcm_{axis}_m"], label=r"measured $\xi_m$", **MEASURED_STYLE)
    ax.set_ylabel(f"DCM {axis} [m]")


def plot_zmp_axis(ax, trace, axis):
    t = trace["time_s"]
    ax.plot(t, trace[f"zmp_ref_{axis}_m"], label=r"reference $z_d$", **REFERENCE_STYLE)
    ax.plot(t, trace[f"zmp_qp_{axis}_m"], label=r"distributed $z_{qp}$", **DISTRIBUTED_STYLE)
    ax.plot(t, measured_zmp(trace, axis), label=r"measured $z_m$", **ZMP_MEASURED_STYLE)
    ax.set_ylabel(f"ZMP {axis} [m]")


def finish_time_axes(axes, trace):
    t = trace["time_s"]
    for ax in axes:
        ax.set_xlim(t[0], t[-1])
        ax.grid(True, linewidth=0.4, alpha=0.6)
        ax.margins(y=0.08)
    axes[-1].set_xlabel("time [s]")


def top_legend(fig, axes):
    """One legend row under the title for all panels, so no legend hides data."""
    handles = unique_handles(axes) + phase_legend_handles()
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.955),
               ncol=len(handles), fontsize=9, frameon=False)


def unique_handles(axes):
    """Legend handles of `axes`, first one per label."""
    handles, seen = [], set()
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in seen:
                seen.add(label)
                handles.append(handle)
    return handles


def zoom_on_bulk(ax, values):
    """Limits `ax` to the bulk of `values` (touchdown spikes would flatten the rest) and says
    how far the clipped peaks go; the full peaks remain visible in the panels above."""
    v = np.abs(values[np.isfinite(values)])
    if not len(v):
        return
    limit = max(2.0 * float(np.percentile(v, 95.0)), 1e-3)
    peak = float(np.max(v))
    if peak > limit:
        ax.set_ylim(-limit, limit)
        ax.text(0.005, 0.96, f"clipped: peaks up to {peak:.3f} m (touchdown transients)",
                transform=ax.transAxes, ha="left", va="top", fontsize=8, color="#555555",
                bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.5))


def save(fig, path):
    # No 'Software' or creation-time entries: identical input gives identical bytes.
    fig.savefig(path, dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    print(path)


def rms(v):
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v * v))) if len(v) else float("nan")


def plot_dcm(trace, title, path):
    intervals = support_intervals(trace)
    fig, axes = plt.subplots(3, 1, figsize=(12, 8), sharex=True,
                             gridspec_kw=dict(height_ratios=[3, 3, 2]))
    for ax, axis in zip(axes[:2], "xy"):
        shade_phases(ax, intervals)
        plot_dcm_axis(ax, trace, axis)
    ex = trace["dcm_x_m"] - trace["dcm_ref_x_m"]
    ey = trace["dcm_y_m"] - trace["dcm_ref_y_m"]
    shade_phases(axes[2], intervals)
    axes[2].axhline(0.0, color="black", linewidth=0.6)
    axes[2].plot(trace["time_s"], ex, color="#9467bd", linewidth=1.1, label=r"$\xi_{m,x}-\xi_{d,x}$")
    axes[2].plot(trace["time_s"], ey, color="#2ca02c", linewidth=1.1, label=r"$\xi_{m,y}-\xi_{d,y}$")
    axes[2].set_ylabel("DCM error [m]")
    label_steps(axes[0], trace)
    finish_time_axes(axes, trace)
    norm = np.hypot(ex, ey)
    fig.suptitle(f"{title}: DCM tracking (error RMS {rms(norm):.4f} m, max {np.max(norm):.4f} m)")
    top_legend(fig, axes)
    save(fig, path)


def plot_zmp(trace, title, path):
    intervals = support_intervals(trace)
    fig, axes = plt.subplots(3, 1, figsize=(12, 8), sharex=True,
                             gridspec_kw=dict(height_ratios=[3, 3, 2]))
    for ax, axis in zip(axes[:2], "xy"):
        shade_phases(ax, intervals)
        plot_zmp_axis(ax, trace, axis)
    ex = measured_zmp(trace, "x") - trace["zmp_qp_x_m"]
    ey = measured_zmp(trace, "y") - trace["zmp_qp_y_m"]
    shade_phases(axes[2], intervals)
    axes[2].axhline(0.0, color="black", linewidth=0.6)
    axes[2].plot(trace["time_s"], ex, color="#9467bd", linewidth=0.9, label=r"$z_{m,x}-z_{qp,x}$")
    axes[2].plot(trace["time_s"], ey, color="#2ca02c", linewidth=0.9, label=r"$z_{m,y}-z_{qp,y}$")
    axes[2].set_ylabel("ZMP error [m]")
    label_steps(axes[0], trace)
    finish_time_axes(axes, trace)
    zoom_on_bulk(axes[2], np.concatenate([ex, ey]))
    norm = np.hypot(ex, ey)
    fig.suptitle(f"{title}: ZMP tracking (measured vs distributed: RMS {rms(norm):.4f} m)")
    top_legend(fig, axes)
    save(fig, path)


def plot_compare(traces, labels, path):
    """Fig. 4 layout: one block per trace (top = first), rows DCM and ZMP, columns x and y."""
    n = len(traces)
    fig = plt.figure(figsize=(14, 3.9 * n + 0.9), layout="constrained")
    blocks = fig.subfigures(n + 1, 1, height_ratios=[1.0] * n + [0.08], hspace=0.02)
    t_begin = min(trace["time_s"][0] for trace in traces)
    t_end = max(trace["time_s"][-1] for trace in traces)
    grid = []
    for k, (trace, label, block) in enumerate(zip(traces, labels, blocks)):
        block.set_facecolor("white" if k % 2 == 0 else "#f7f7f7")
        axes = block.subplots(2, 2, sharex=True)
        intervals = support_intervals(trace)
        for col, axis in enumerate("xy"):
            for ax in axes[:, col]:
                shade_phases(ax, intervals)
                ax.grid(True, linewidth=0.4, alpha=0.6)
                ax.set_xlim(t_begin, t_end)
            plot_dcm_axis(axes[0, col], trace, axis)
            plot_zmp_axis(axes[1, col], trace, axis)
            axes[1, col].set_xlabel("time [s]")
        dcm_err = np.hypot(trace["dcm_x_m"] - trace["dcm_ref_x_m"], trace["dcm_y_m"] - trace["dcm_ref_y_m"])
        zmp_err = np.hypot(measured_zmp(trace, "x") - trace["zmp_qp_x_m"],
                           measured_zmp(trace, "y") - trace["zmp_qp_y_m"])
        block.suptitle(f"{label}    (DCM error RMS {rms(dcm_err):.4f} m, max {np.max(dcm_err):.4f} m;"
                       f" ZMP measured vs distributed RMS {rms(zmp_err):.4f} m)",
                       fontsize=11, fontweight="bold")
        grid.append(axes)
    # Same y range for a quantity across traces, so the blocks compare at a glance.
    for row in (0, 1):
        for col in (0, 1):
            group = [axes[row, col] for axes in grid]
            low = min(ax.get_ylim()[0] for ax in group)
            high = max(ax.get_ylim()[1] for ax in group)
            for ax in group:
                ax.set_ylim(low, high)
    handles = unique_handles(grid[0][:, 0]) + phase_legend_handles()
    blocks[-1].legend(handles=handles, loc="center", ncol=len(handles), fontsize=10, frameon=False)
    save(fig, path)


def unique_stems(paths):
    """File stems, with -2, -3, ... appended where two traces share a stem."""
    stems, seen = [], {}
    for p in paths:
        stem = os.path.splitext(os.path.basename(p))[0]
        seen[stem] = seen.get(stem, 0) + 1
        stems.append(stem if seen[stem] == 1 else f"{stem}-{seen[stem]}")
    return stems


def main(argv):
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("traces", nargs="+", metavar="TRACE.csv")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    parser.add_argument("--labels", default="", help="comma-separated plot titles, one per trace")
    args = parser.parse_args(argv)
    stems = unique_stems(args.traces)
    labels = args.labels.split(",") if args.labels else stems
    try:
        if len(labels) != len(args.traces):
            raise InputError(f"--labels: {len(labels)} labels for {len(args.traces)} traces")
        traces = [load_trace(p) for p in args.traces]
        os.makedirs(args.out, exist_ok=True)
    except (InputError, OSError) as e:
        fail(str(e))
    plt.rcParams.update({"font.size": 10, "axes.titlesize": 11, "svg.hashsalt": "stairlab"})
    for trace, stem, label in zip(traces, stems, labels):
        plot_dcm(trace, label, os.path.join(args.out, f"{stem}-dcm.png"))
        plot_zmp(trace, label, os.path.join(args.out, f"{stem}-zmp.png"))
    if len(traces) >= 2:
        plot_compare(traces, labels, os.path.join(args.out, "compare-dcm-zmp.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
